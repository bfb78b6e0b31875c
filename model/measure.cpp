#include "model/measure.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "calib/calibrate.hpp"
#include "calib/detect.hpp"
#include "capture/decode.hpp"
#include "capture/recording.hpp"

namespace mother::model {
namespace {

using capture::Status;
Status bad(const std::string& m) { return Status::Error(Status::kBadInput, m); }

Eigen::Vector3d apply(const Eigen::Matrix4d& T, const Eigen::Vector3d& x) {
  return T.topLeftCorner<3, 3>() * x + T.topRightCorner<3, 1>();
}
Eigen::Matrix4d inverse(const Eigen::Matrix4d& T) {
  Eigen::Matrix4d I = Eigen::Matrix4d::Identity();
  I.topLeftCorner<3, 3>() = T.topLeftCorner<3, 3>().transpose();
  I.topRightCorner<3, 1>() = -I.topLeftCorner<3, 3>() * T.topRightCorner<3, 1>();
  return I;
}

std::vector<Bead3> frame_beads(const cv::Mat& bgr, const calib::Rig& rig, const MeasureOptions& o) {
  return match_beads(detect_beads(bgr, rig.split.direct, o), detect_beads(bgr, rig.split.mirror, o),
                     rig, o);
}

// Greedy one-to-one assignment of points q (head frame) to reference beads by distance to
// pred[b], in rounds; returns label per point (-1 none).
std::vector<int> label_points(const std::vector<Eigen::Vector3d>& q,
                              const std::array<Eigen::Vector3d, kBeads>& last,
                              const std::array<bool, kBeads>& valid, const std::vector<bool>& rigid,
                              const MeasureOptions& o) {
  std::vector<int> label(q.size(), -1);
  std::array<int, kBeads> owner;
  owner.fill(-1);
  std::array<Eigen::Vector3d, kBeads> pred = last;
  double gate = o.label_gate_mm;
  for (int round = 0; round < o.label_rounds; ++round) {
    struct Cand {
      double d;
      int j, b;
    };
    std::vector<Cand> c;
    for (int j = 0; j < int(q.size()); ++j) {
      if (label[j] >= 0) continue;
      for (int b = 0; b < kBeads; ++b)
        if (valid[b] && owner[b] < 0) {
          const double d = (q[j] - pred[b]).norm();
          if (d < gate) c.push_back({d, j, b});
        }
    }
    std::sort(c.begin(), c.end(), [](const Cand& a, const Cand& b) { return a.d < b.d; });
    for (const Cand& k : c)
      if (label[k.j] < 0 && owner[k.b] < 0) label[k.j] = k.b, owner[k.b] = k.j;
    // Predict the unassigned moving beads from their assigned moving neighbours.
    for (int b = 0; b < kBeads; ++b) {
      if (!valid[b] || owner[b] >= 0 || rigid[b]) continue;
      Eigen::Vector3d s = Eigen::Vector3d::Zero();
      double w = 0;
      for (int a = 0; a < kBeads; ++a) {
        if (owner[a] < 0 || rigid[a]) continue;
        const double wa = std::exp(-(last[a] - last[b]).squaredNorm() / (2 * 15.0 * 15.0));
        s += wa * (q[owner[a]] - last[a]);
        w += wa;
      }
      if (w > 1e-6) pred[b] = last[b] + s / w;
    }
    gate *= 1.5;
  }
  return label;
}

}  // namespace

bool MeasureOptions::check(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (!(min_excess > 0)) return fail("min_excess must be > 0");
  if (sat_min < 0 || sat_min > 255) return fail("sat_min must be in 0..255");
  if (!(min_area_px > 0 && max_area_px > min_area_px)) return fail("bad blob area range");
  if (!(max_residual_px > 0)) return fail("max_residual_px must be > 0");
  if (min_rigid < 3) return fail("min_rigid must be ≥ 3");
  if (label_rounds < 1 || label_rounds > 10) return fail("label_rounds must be in 1..10");
  return true;
}

std::vector<Blob> detect_beads(const cv::Mat& bgr, const capture::PixelRect& roi,
                               const MeasureOptions& o) {
  const cv::Rect r = cv::Rect(roi.x, roi.y, roi.w, roi.h) & cv::Rect(0, 0, bgr.cols, bgr.rows);
  // Greenness g − max(r, b): positive on the beads, negative on skin (red > green) and on the
  // blue lips. The mirror's tint and MJPEG's halved chroma leave a bead only a few levels above
  // its surroundings, so the test is local: greenness in excess of its 11×11 neighbourhood mean
  // (which a 2–4 px bead barely raises), plus a loose absolute floor.
  std::vector<cv::Mat> ch;
  cv::split(bgr(r), ch);
  cv::Mat g, rb, e, bg, w, mask;
  ch[1].convertTo(g, CV_32F);
  cv::max(ch[0], ch[2], rb);
  rb.convertTo(rb, CV_32F);
  e = g - rb;
  cv::blur(e, bg, cv::Size(11, 11));
  w = cv::max(e - bg, 0);
  mask = (w > o.min_excess) & (e > o.min_greenness);
  if (o.sat_min > 0) {  // optional saturation floor (0 = off): rejects grey noise in bright areas
    cv::Mat hsv, sat;
    cv::cvtColor(bgr(r), hsv, cv::COLOR_BGR2HSV);
    cv::extractChannel(hsv, sat, 1);
    mask &= sat >= o.sat_min;
  }
  cv::Mat labels, stats, cents;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, cents, 8, CV_32S);
  std::vector<Blob> out;
  for (int k = 1; k < n; ++k) {
    const double area = stats.at<int>(k, cv::CC_STAT_AREA);
    if (area < o.min_area_px || area > o.max_area_px) continue;
    const int x0 = stats.at<int>(k, cv::CC_STAT_LEFT), y0 = stats.at<int>(k, cv::CC_STAT_TOP);
    const int bw = stats.at<int>(k, cv::CC_STAT_WIDTH), bh = stats.at<int>(k, cv::CC_STAT_HEIGHT);
    // Centroid over the component grown by one pixel (the anti-aliased rim carries position).
    double sw = 0, sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
    for (int y = std::max(0, y0 - 1); y < std::min(mask.rows, y0 + bh + 1); ++y)
      for (int x = std::max(0, x0 - 1); x < std::min(mask.cols, x0 + bw + 1); ++x) {
        bool near = false;
        for (int dy = -1; dy <= 1 && !near; ++dy)
          for (int dx = -1; dx <= 1 && !near; ++dx) {
            const int yy = y + dy, xx = x + dx;
            near = yy >= 0 && xx >= 0 && yy < mask.rows && xx < mask.cols &&
                   labels.at<int>(yy, xx) == k;
          }
        if (!near) continue;
        const double wt = w.at<float>(y, x);
        sw += wt, sx += wt * x, sy += wt * y, sxx += wt * x * x, syy += wt * y * y,
            sxy += wt * x * y;
      }
    if (sw <= 0) continue;
    const double mx = sx / sw, my = sy / sw;
    const double cxx = sxx / sw - mx * mx, cyy = syy / sw - my * my, cxy = sxy / sw - mx * my;
    const double tr = cxx + cyy, det = cxx * cyy - cxy * cxy;
    const double disc = std::sqrt(std::max(0.0, tr * tr / 4 - det));
    const double l1 = tr / 2 + disc, l2 = std::max(tr / 2 - disc, 1e-6);
    if (std::sqrt(l1 / l2) > o.max_aspect) continue;
    out.push_back({{r.x + mx, r.y + my}, area});
  }
  return out;
}

std::vector<Bead3> match_beads(const std::vector<Blob>& d, const std::vector<Blob>& m,
                               const calib::Rig& rig, const MeasureOptions& o) {
  struct Cand {
    double res;
    int i, j;
    Eigen::Vector3d x;
  };
  std::vector<Cand> c;
  for (int i = 0; i < int(d.size()); ++i)
    for (int j = 0; j < int(m.size()); ++j) {
      // Cheap gate first: the mirror pair lies roughly on the same image row band.
      if (std::abs(d[i].px.y - m[j].px.y) > 0.5 * rig.image_size.height) continue;
      const calib::Rig::Triangulation t = rig.triangulate(d[i].px, m[j].px);
      if (t.ok && t.residual_px < o.max_residual_px)
        c.push_back({t.residual_px, i, j, t.x_in_camera});
    }
  std::sort(c.begin(), c.end(), [](const Cand& a, const Cand& b) { return a.res < b.res; });
  // Greedy by residual, refusing ambiguous pairs: when another still-free pair sharing a blob
  // fits almost as well (beads at the same height lie on nearly the same epipolar curve), the
  // bead is left missing rather than guessed.
  std::vector<bool> ud(d.size()), um(m.size());
  std::vector<Bead3> out;
  for (size_t a = 0; a < c.size(); ++a) {
    const Cand& k = c[a];
    if (ud[k.i] || um[k.j]) continue;
    bool ambiguous = false;
    for (size_t b = 0; b < c.size() && !ambiguous; ++b) {
      if (b == a || ud[c[b].i] || um[c[b].j]) continue;
      if ((c[b].i == k.i || c[b].j == k.j) && c[b].res < o.ambiguity_ratio * k.res + 0.05)
        ambiguous = true;
    }
    if (ambiguous) continue;
    ud[k.i] = um[k.j] = true;
    out.push_back({k.x, d[k.i].px, m[k.j].px, k.res});
  }
  return out;
}

Eigen::Matrix4d fit_rigid(const std::vector<Eigen::Vector3d>& a,
                          const std::vector<Eigen::Vector3d>& b) {
  const int n = int(a.size());
  Eigen::Vector3d ca = Eigen::Vector3d::Zero(), cb = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) ca += a[i], cb += b[i];
  ca /= n, cb /= n;
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (int i = 0; i < n; ++i) H += (a[i] - ca) * (b[i] - cb).transpose();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0) D(2, 2) = -1;
  const Eigen::Matrix3d R = svd.matrixV() * D * svd.matrixU().transpose();
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = R;
  T.topRightCorner<3, 1>() = cb - R * ca;
  return T;
}

bool find_head_pose(const HeadBeads& ref, const std::vector<Eigen::Vector3d>& P,
                    const Eigen::Matrix4d* guess, const MeasureOptions& o, Eigen::Matrix4d* out,
                    int* inliers_out) {
  std::vector<int> rig;
  for (int b = 0; b < kBeads; ++b)
    if (ref.valid[b] && ref.rigid[b]) rig.push_back(b);
  // Inliers of a pose, refined to convergence.
  auto refine = [&](Eigen::Matrix4d T, int* count) {
    for (int it = 0; it < 4; ++it) {
      std::vector<Eigen::Vector3d> a, b;
      std::vector<bool> used(P.size());
      for (int r : rig) {
        const Eigen::Vector3d x = apply(T, ref.x[r]);
        int best = -1;
        double bd = o.rigid_gate_mm;
        for (int j = 0; j < int(P.size()); ++j)
          if (!used[j] && (P[j] - x).norm() < bd) bd = (P[j] - x).norm(), best = j;
        if (best >= 0) used[best] = true, a.push_back(ref.x[r]), b.push_back(P[best]);
      }
      *count = int(a.size());
      if (*count < 3) return T;
      T = fit_rigid(a, b);
    }
    return T;
  };
  int best_n = 0;
  Eigen::Matrix4d best = Eigen::Matrix4d::Identity();
  if (guess) {
    int n = 0;
    Eigen::Matrix4d T = refine(*guess, &n);
    if (n >= std::max(o.min_rigid, int(rig.size()) - 2)) {
      *out = T;
      if (inliers_out) *inliers_out = n;
      return true;
    }
    if (n > best_n) best_n = n, best = T;
  }
  // Triplet search on distance invariants.
  const double tol = 1.5;
  const int np = int(P.size());
  std::vector<double> dist(np * np);
  for (int i = 0; i < np; ++i)
    for (int j = 0; j < np; ++j) dist[i * np + j] = (P[i] - P[j]).norm();
  const int nr = int(rig.size());
  for (int a = 0; a < nr; ++a)
    for (int b = a + 1; b < nr; ++b)
      for (int c = b + 1; c < nr; ++c) {
        const double dab = (ref.x[rig[a]] - ref.x[rig[b]]).norm(),
                     dac = (ref.x[rig[a]] - ref.x[rig[c]]).norm(),
                     dbc = (ref.x[rig[b]] - ref.x[rig[c]]).norm();
        for (int i = 0; i < np; ++i)
          for (int j = 0; j < np; ++j) {
            if (j == i || std::abs(dist[i * np + j] - dab) > tol) continue;
            for (int k = 0; k < np; ++k) {
              if (k == i || k == j || std::abs(dist[i * np + k] - dac) > tol ||
                  std::abs(dist[j * np + k] - dbc) > tol)
                continue;
              int n = 0;
              const std::vector<Eigen::Vector3d> ra = {ref.x[rig[a]], ref.x[rig[b]], ref.x[rig[c]]},
                                                 pa = {P[i], P[j], P[k]};
              const Eigen::Matrix4d T = refine(fit_rigid(ra, pa), &n);
              if (n > best_n) best_n = n, best = T;
              if (best_n == nr) goto done;
            }
          }
      }
done:
  if (inliers_out) *inliers_out = best_n;
  if (best_n < o.min_rigid) return false;
  *out = best;
  return true;
}

Status HeadBeads::save(const std::string& path) const {
  nlohmann::json j;
  j["format"] = "mother-head-beads-1";
  j["frames_used"] = frames_used;
  j["rigid"] = rigid;
  nlohmann::json pts = nlohmann::json::array();
  for (int b = 0; b < kBeads; ++b)
    pts.push_back(valid[b] ? nlohmann::json::array({x[b].x(), x[b].y(), x[b].z()})
                           : nlohmann::json(nullptr));
  j["beads_in_head"] = pts;
  std::ofstream f(path);
  f << j.dump(1) << "\n";
  f.close();
  return f ? Status::Ok() : Status::Errno(EIO, path + ": cannot write");
}

Status HeadBeads::load(const std::string& path, HeadBeads* out) {
  std::ifstream f(path);
  if (!f) return Status::Errno(ENOENT, path + ": cannot open");
  HeadBeads h;
  try {
    const nlohmann::json j = nlohmann::json::parse(f);
    h.frames_used = j.value("frames_used", 0);
    h.rigid = j.at("rigid").get<std::vector<bool>>();
    const auto& p = j.at("beads_in_head");
    if (h.rigid.size() != kPoints || p.size() != kBeads)
      return bad(path + ": need 64 rigid flags, 32 beads");
    for (int b = 0; b < kBeads; ++b)
      if (p[b].is_array())
        h.x[b] =
            Eigen::Vector3d(p[b][0].get<double>(), p[b][1].get<double>(), p[b][2].get<double>()),
        h.valid[b] = true;
  } catch (const std::exception& e) {
    return bad(path + ": not a head-beads file: " + e.what());
  }
  *out = h;
  return Status::Ok();
}

Status head_beads_from_calibration(const std::string& path, const calib::Rig& rig,
                                   const calib::TargetLayout& layout, const MeasureOptions& o,
                                   const Truth* names_from, HeadBeads* out, std::string* log) {
  capture::RecordingReader reader;
  Status s = reader.open(path);
  if (!s.ok()) return s;
  calib::TagDetector det;
  capture::MirrorSplit split(rig.split);
  capture::Decoder dec;
  capture::Frame f;
  cv::Mat bgr, gray;
  struct Cluster {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int n = 0;
    Eigen::Vector3d mean() const { return sum / n; }
  };
  std::vector<Cluster> cl;
  int frames = 0, used = 0;
  while ((s = reader.read(&f)).ok()) {
    ++frames;
    if (!dec.to_bgr(f, &bgr).ok()) continue;
    cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
    std::vector<cv::Point3d> obj;
    std::vector<cv::Point2d> img;
    for (const calib::TagDetection& t : det.detect_views(gray, split)) {
      if (t.view != calib::TagView::kDirect) continue;
      const calib::TagGeometry* g = layout.find(t.id);
      if (!g) continue;
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector3d& c = g->corners_in_target[k];
        obj.push_back({c.x(), c.y(), c.z()});
        img.push_back(t.corners[k]);
      }
    }
    if (obj.size() < 8) continue;
    cv::Vec3d rv, tv;
    if (!cv::solvePnP(obj, img, cv::Mat(rig.K), cv::Mat(rig.dist), rv, tv, false,
                      cv::SOLVEPNP_SQPNP))
      continue;
    cv::solvePnPRefineLM(obj, img, cv::Mat(rig.K), cv::Mat(rig.dist), rv, tv);
    const Eigen::Matrix4d cft = calib::pose_from_rvec_tvec(rv, tv);  // camera_from_target
    const Eigen::Matrix4d head_from_camera = inverse(cft * layout.target_from_head);
    ++used;
    for (const Bead3& b : frame_beads(bgr, rig, o)) {
      const Eigen::Vector3d x = apply(head_from_camera, b.x_in_camera);
      int best = -1;
      double bd = o.cluster_gate_mm;
      for (int c = 0; c < int(cl.size()); ++c)
        if ((cl[c].mean() - x).norm() < bd) bd = (cl[c].mean() - x).norm(), best = c;
      if (best < 0) cl.push_back({}), best = int(cl.size()) - 1;
      cl[best].sum += x, cl[best].n++;
    }
  }
  if (!s.is_end()) return s;
  if (used < 3)
    return bad(path + ": target pose found in only " + std::to_string(used) + " frames");
  std::vector<Eigen::Vector3d> beads;
  for (const Cluster& c : cl)
    if (c.n >= std::max(2, int(0.3 * used))) beads.push_back(c.mean());
  HeadBeads h;
  h.frames_used = used;
  if (names_from && !names_from->frames.empty()) {
    const PointSet& tp = names_from->frames[0].points;
    struct Cand {
      double d;
      int j, b;
    };
    std::vector<Cand> c;
    for (int j = 0; j < int(beads.size()); ++j)
      for (int b = 0; b < kBeads; ++b) c.push_back({(beads[j] - tp.x[b]).norm(), j, b});
    std::sort(c.begin(), c.end(), [](const Cand& a, const Cand& b) { return a.d < b.d; });
    std::vector<bool> uj(beads.size());
    for (const Cand& k : c)
      if (!uj[k.j] && !h.valid[k.b] && k.d < 5)
        uj[k.j] = true, h.valid[k.b] = true, h.x[k.b] = beads[k.j];
    h.rigid = names_from->rigid;
  } else {
    std::sort(beads.begin(), beads.end(),
              [](const auto& a, const auto& b) { return a.z() > b.z(); });
    for (int b = 0; b < kBeads && b < int(beads.size()); ++b) {
      h.x[b] = beads[b], h.valid[b] = true;
      h.rigid[b] = beads[b].z() > o.rigid_above_z_mm;
    }
  }
  int nv = 0;
  for (bool v : h.valid) nv += v;
  if (log)
    *log += path + ": " + std::to_string(used) + "/" + std::to_string(frames) +
            " frames with a target pose, " + std::to_string(nv) +
            " beads located in the head frame\n";
  *out = h;
  return Status::Ok();
}

Status measure_recording(const std::string& path, const calib::Rig& rig, const HeadBeads& ref,
                         const Labels* labels, const MeasureOptions& o, const std::string& draw_dir,
                         PointsFile* out, std::string* log) {
  std::string why;
  if (!o.check(&why)) return bad("measure options: " + why);
  capture::RecordingReader reader;
  Status s = reader.open(path);
  if (!s.ok()) return s;
  std::map<int, std::string> wanted;
  if (labels)
    for (const Segment& g : labels->segments)
      for (int i = g.first_frame; i <= g.last_frame; ++i)
        wanted[i] = i == g.central_frame() ? g.name : "";
  if (!draw_dir.empty()) std::filesystem::create_directories(draw_dir);
  PointsFile pf;
  pf.rigid = ref.rigid;
  std::array<Eigen::Vector3d, kBeads> last = ref.x;
  std::optional<Eigen::Matrix4d> prev;
  capture::Decoder dec;
  capture::Frame f;
  cv::Mat bgr;
  int index = -1, posed = 0;
  while ((s = reader.read(&f)).ok()) {
    ++index;
    if (labels && !wanted.count(index)) continue;
    s = dec.to_bgr(f, &bgr);
    if (!s.ok()) return bad(path + ": frame " + std::to_string(index) + ": " + s.message);
    const std::vector<Bead3> beads = frame_beads(bgr, rig, o);
    std::vector<Eigen::Vector3d> P;
    for (const Bead3& b : beads) P.push_back(b.x_in_camera);
    MeasuredFrame mf;
    mf.index = index;
    if (labels) mf.label = wanted[index];
    Eigen::Matrix4d cfh;
    int inl = 0;
    if (find_head_pose(ref, P, prev ? &*prev : nullptr, o, &cfh, &inl)) {
      mf.camera_from_head = cfh;
      prev = cfh;
      ++posed;
      const Eigen::Matrix4d hfc = inverse(cfh);
      std::vector<Eigen::Vector3d> q;
      for (const auto& p : P) q.push_back(apply(hfc, p));
      const std::vector<int> lab = label_points(q, last, ref.valid, ref.rigid, o);
      for (int j = 0; j < int(q.size()); ++j)
        if (lab[j] >= 0) {
          mf.points.set(lab[j], q[j]);
          if (!ref.rigid[lab[j]]) last[lab[j]] = q[j];
        }
      // UT is rigid with the skull and the head frame's origin is defined at its edge by the
      // bite plate (target_from_head), so in the head frame it is known exactly.
      mf.points.set(kUT, Eigen::Vector3d::Zero());
    }
    if (!draw_dir.empty()) {
      cv::Mat img = bgr.clone();
      for (const Bead3& b : beads) {
        cv::circle(img, b.direct, 4, cv::Scalar(0, 0, 255), 1, cv::LINE_AA);
        cv::circle(img, b.mirror, 4, cv::Scalar(0, 0, 255), 1, cv::LINE_AA);
      }
      for (int k = 0; k < kBeads; ++k) {
        if (!mf.points.valid[k] || !mf.camera_from_head) continue;
        const auto pr = rig.project(apply(cfh, mf.points.x[k]));
        if (pr.direct_valid)
          cv::putText(img, point_names()[k], pr.direct + cv::Point2d(4, -4), cv::FONT_HERSHEY_PLAIN,
                      0.7, cv::Scalar(255, 255, 0));
        if (pr.mirror_valid)
          cv::putText(img, point_names()[k], pr.mirror + cv::Point2d(4, -4), cv::FONT_HERSHEY_PLAIN,
                      0.7, cv::Scalar(255, 255, 0));
      }
      char name[64];
      std::snprintf(name, sizeof name, "/frame_%05d.png", index);
      cv::imwrite(draw_dir + name, img);
    }
    pf.frames.push_back(std::move(mf));
  }
  if (!s.is_end()) return s;
  if (log)
    *log += path + ": " + std::to_string(pf.frames.size()) + " frames measured, head pose in " +
            std::to_string(posed) + "\n";
  *out = std::move(pf);
  return Status::Ok();
}

}  // namespace mother::model
