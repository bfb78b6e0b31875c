// model/beads.cpp — bead blobs in one view (greenness difference of Gaussians, sub-pixel
// centroids), their direct/mirror matching through the rig, the head pose from the rigid beads
// and the bead reference file (declared in model/measure.hpp).
#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "model/beads_fit.hpp"
#include "model/measure.hpp"
#include "model/points_json.hpp"

namespace mother::model {
namespace {

using base::Status;
Status bad(const std::string& m) { return Status::Error(Status::kBadInput, m); }

}  // namespace

std::vector<Blob> detect_beads(const cv::Mat& bgr, const capture::PixelRect& roi,
                               const MeasureOptions& o, bool face_ring) {
  const cv::Rect r = cv::Rect(roi.x, roi.y, roi.w, roi.h) & cv::Rect(0, 0, bgr.cols, bgr.rows);
  if (r.empty()) return {};
  // Greenness g − max(r, b): positive on a bead, negative on skin (red > green) and on the blue
  // lips. In the mirror a bead is 2–3 px wide and MJPEG's 4:2:0 chroma smears its green over
  // 2×2 blocks, so a single-pixel test fails: the greenness is smoothed at the bead's scale and
  // compared with its smoothing at the neighbourhood's scale (a difference of Gaussians, which
  // also cancels the mirror's tint and the slow colour changes of the skin). Peaks of that
  // response above min_excess, whose own smoothed greenness clears an absolute floor, are beads.
  std::vector<cv::Mat> ch;
  cv::split(bgr(r), ch);
  cv::Mat g, rb, e, fine, broad;
  ch[1].convertTo(g, CV_32F);
  cv::max(ch[0], ch[2], rb);
  rb.convertTo(rb, CV_32F);
  e = g - rb;
  cv::GaussianBlur(e, fine, cv::Size(0, 0), o.fine_sigma_px);
  cv::GaussianBlur(e, broad, cv::Size(0, 0), o.broad_sigma_px);
  const cv::Mat s = fine - broad;
  const cv::Mat& cw = s;
  cv::Mat dil;
  cv::dilate(s, dil, cv::Mat::ones(5, 5, CV_8U));
  const int R = o.centroid_radius_px;
  std::vector<Blob> out;
  for (int y = 0; y < s.rows; ++y)
    for (int x = 0; x < s.cols; ++x) {
      const float v = s.at<float>(y, x);
      if (v < o.min_excess || v < dil.at<float>(y, x) || fine.at<float>(y, x) < o.min_greenness)
        continue;
      // Sub-pixel centre: centroid of the response above a fraction of the peak (so a bead's
      // anti-aliased rim counts and a neighbour's skirt does not), over a (2R+1)² window.
      float peak = 0;
      for (int yy = std::max(0, y - R); yy <= std::min(s.rows - 1, y + R); ++yy)
        for (int xx = std::max(0, x - R); xx <= std::min(s.cols - 1, x + R); ++xx)
          peak = std::max(peak, cw.at<float>(yy, xx));
      const float floor_v = o.centroid_floor * peak;
      double sw = 0, sx = 0, sy = 0;
      int area = 0;
      for (int yy = std::max(0, y - R); yy <= std::min(s.rows - 1, y + R); ++yy)
        for (int xx = std::max(0, x - R); xx <= std::min(s.cols - 1, x + R); ++xx) {
          const double w = cw.at<float>(yy, xx) - floor_v;
          if (w <= 0) continue;
          sw += w, sx += w * xx, sy += w * yy, ++area;
        }
      if (sw <= 0 || area < o.min_area_px || area > o.max_area_px) continue;
      const cv::Point2d c(sx / sw, sy / sw);  // ROI pixels until the end
      // A flat-topped peak gives equal maxima side by side: keep the first.
      bool dup = false;
      for (const Blob& b : out) dup = dup || std::hypot(b.px.x - c.x, b.px.y - c.y) < 2.0;
      if (!dup) out.push_back({c, double(area)});
    }
  if (o.disc_fit) {
    refine_blobs(bgr(r), o, &out);
    // Two peaks of one bead (a side peak of its DoG ring, a flat top) both fit onto it: one
    // blob, the larger, is kept, else the matcher sees two beads in one place.
    std::vector<Blob> kept;
    std::vector<size_t> order(out.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t a, size_t b) { return out[a].area > out[b].area; });
    for (size_t i : order) {
      bool dup = false;
      for (const Blob& k : kept) dup = dup || cv::norm(k.px - out[i].px) < o.disc_merge_px;
      if (!dup) kept.push_back(out[i]);
    }
    out = kept;
  }
  if (face_ring && o.min_skin_share > 0) {
    const cv::Mat roi = bgr(r);
    std::vector<Blob> kept;
    for (const Blob& b : out) {
      const double rb = b.radius_px > 0 ? b.radius_px : std::sqrt(b.area / M_PI) + 1;
      const double r0 = std::max(1.8 * rb, rb + 1.5), r1 = std::max(3.0 * rb, r0 + 2);
      int n = 0, face = 0;
      for (int y = int(b.px.y - r1); y <= int(b.px.y + r1) + 1; ++y)
        for (int x = int(b.px.x - r1); x <= int(b.px.x + r1) + 1; ++x) {
          const double d = std::hypot(x - b.px.x, y - b.px.y);
          if (d < r0 || d > r1 || x < 0 || y < 0 || x >= roi.cols || y >= roi.rows) continue;
          const cv::Vec3b& p = roi.at<cv::Vec3b>(y, x);
          const double B = p[0], G = p[1], R = p[2];
          const double Y = 0.299 * R + 0.587 * G + 0.114 * B;
          const double cr = 128 + 0.713 * (R - Y), cb = 128 + 0.564 * (B - Y);
          ++n;
          face += (cr >= 133 && cr <= 173 && cb >= 77 && cb <= 127) || B > std::max(R, G);
        }
      if (n == 0 || face >= o.min_skin_share * n) kept.push_back(b);
    }
    out = kept;
  }
  for (Blob& b : out) b.px += cv::Point2d(r.x, r.y);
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

Eigen::Vector3d triangulate_weighted(const calib::Rig& rig, cv::Point2d direct, cv::Point2d mirror,
                                     double mirror_weight, const Eigen::Vector3d& init) {
  // Gauss–Newton on the weighted pixel residuals (numeric Jacobian, 3 unknowns): the direct
  // residuals weigh 1, the mirror's mirror_weight (its variance ratio), so the one redundant
  // coordinate (the distance to the epipolar curve) is taken from the more precise view.
  const double sw = std::sqrt(mirror_weight);
  auto res = [&](const Eigen::Vector3d& x, Eigen::Vector4d* r) {
    const calib::Rig::Projection p = rig.project(x);
    *r << p.direct.x - direct.x, p.direct.y - direct.y, sw * (p.mirror.x - mirror.x),
        sw * (p.mirror.y - mirror.y);
  };
  Eigen::Vector3d x = init;
  Eigen::Vector4d r0, r1;
  for (int it = 0; it < 6; ++it) {
    res(x, &r0);
    Eigen::Matrix<double, 4, 3> J;
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d xk = x;
      xk(k) += 1e-3;
      res(xk, &r1);
      J.col(k) = (r1 - r0) / 1e-3;
    }
    const Eigen::Vector3d step = (J.transpose() * J).ldlt().solve(-J.transpose() * r0);
    if (!step.allFinite()) return init;
    x += step;
    if (step.norm() < 1e-5) break;
  }
  return x;
}

// Gauss–Newton on the pixel residuals with a numeric Jacobian over a rotation vector and
// translation (the mirror view is a second, reflected camera).
Eigen::Matrix4d pose_from_pixels(const calib::Rig& rig, const Eigen::Matrix4d& init,
                                 const std::vector<Eigen::Vector3d>& obj,
                                 const std::vector<cv::Point2d>& img,
                                 const std::vector<bool>& mirror, double mirror_weight) {
  const double sw = std::sqrt(mirror_weight);
  auto pose = [&](const Eigen::Matrix<double, 6, 1>& p) {
    Eigen::Matrix4d T = init;
    const double a = p.head<3>().norm();
    if (a > 0)
      T.topLeftCorner<3, 3>() = Eigen::AngleAxisd(a, p.head<3>() / a) * init.topLeftCorner<3, 3>();
    T.topRightCorner<3, 1>() += p.tail<3>();
    return T;
  };
  const int n = int(obj.size());
  auto residuals = [&](const Eigen::Matrix4d& T, Eigen::VectorXd* r) {
    r->resize(2 * n);
    for (int i = 0; i < n; ++i) {
      const calib::Rig::Projection pr = rig.project(apply_transform(T, obj[i]));
      const cv::Point2d q = mirror[i] ? pr.mirror : pr.direct;
      const double w = mirror[i] ? sw : 1.0;
      (*r)(2 * i) = w * (q.x - img[i].x), (*r)(2 * i + 1) = w * (q.y - img[i].y);
    }
  };
  Eigen::Matrix<double, 6, 1> p = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::VectorXd r0, r1;
  for (int it = 0; it < 8; ++it) {
    residuals(pose(p), &r0);
    Eigen::MatrixXd J(2 * n, 6);
    for (int k = 0; k < 6; ++k) {
      Eigen::Matrix<double, 6, 1> q = p;
      q(k) += k < 3 ? 1e-6 : 1e-4;
      residuals(pose(q), &r1);
      J.col(k) = (r1 - r0) / (k < 3 ? 1e-6 : 1e-4);
    }
    const Eigen::Matrix<double, 6, 1> step = (J.transpose() * J).ldlt().solve(-J.transpose() * r0);
    p += step;
    if (step.tail<3>().norm() < 1e-5 && step.head<3>().norm() < 1e-8) break;
  }
  return pose(p);
}

Eigen::Matrix4d head_pose_from_pixels(const calib::Rig& rig, const Eigen::Matrix4d& init,
                                      const std::vector<Eigen::Vector3d>& x_in_head,
                                      const std::vector<cv::Point2d>& direct,
                                      const std::vector<cv::Point2d>& mirror,
                                      double mirror_weight) {
  std::vector<Eigen::Vector3d> obj;
  std::vector<cv::Point2d> img;
  std::vector<bool> in_mirror;
  for (size_t i = 0; i < x_in_head.size(); ++i) {
    obj.push_back(x_in_head[i]), img.push_back(direct[i]), in_mirror.push_back(false);
    obj.push_back(x_in_head[i]), img.push_back(mirror[i]), in_mirror.push_back(true);
  }
  if (obj.size() < 6) return init;
  return pose_from_pixels(rig, init, obj, img, in_mirror, mirror_weight);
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
        const Eigen::Vector3d x = apply_transform(T, ref.x[r]);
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
  j["rigid_known"] = rigid_known;
  nlohmann::json pts = nlohmann::json::array();
  for (int b = 0; b < kBeads; ++b)
    pts.push_back(valid[b] ? nlohmann::json::array({x[b].x(), x[b].y(), x[b].z()})
                           : nlohmann::json(nullptr));
  j["beads_in_head"] = pts;
  if (mirror_offset_n > 0) {
    j["mirror_offset_px"] = {mirror_offset_px.x(), mirror_offset_px.y()};
    j["mirror_offset_n"] = mirror_offset_n;
  }
  if (!mirror_only.empty()) {
    nlohmann::json m = nlohmann::json::array();
    for (const Eigen::Vector3d& q : mirror_only) m.push_back({q.x(), q.y(), q.z()});
    j["mirror_only_in_head"] = m;
  }
  if (has_chart) {
    nlohmann::json c = nlohmann::json::array();
    for (int p = 0; p < kPoints; ++p)
      c.push_back(chart.valid[p]
                      ? nlohmann::json::array({chart.x[p].x(), chart.x[p].y(), chart.x[p].z()})
                      : nlohmann::json(nullptr));
    j["chart_in_head"] = c;
  }
  std::ofstream f(path);
  f << j.dump(1) << "\n";
  f.close();
  return f ? Status::Ok() : Status::Errno(EIO, path + ": cannot write");
}

Status HeadBeads::load(const std::string& path, HeadBeads* out) {
  nlohmann::json j;
  if (Status s = read_json(path, &j); !s.ok()) return s;
  HeadBeads h;
  try {
    if (!j.is_object()) return bad(path + ": 'beads_in_head' is missing (not a head-beads file)");
    if (j.contains("frames_used"))
      h.frames_used = j_int(j["frames_used"], "frames_used", 0, std::numeric_limits<int>::max());
    h.rigid = j_bools(j_at(j, "rigid", "rigid"), "rigid", kPoints);
    if (j.contains("rigid_known")) {
      if (!j["rigid_known"].is_boolean())
        return bad(path + ": 'rigid_known' must be true or false");
      h.rigid_known = j["rigid_known"].get<bool>();
    } else {
      h.rigid_known = true;
    }
    j_points3(
        j_at(j, "beads_in_head", "beads_in_head"), "beads_in_head", kBeads, true,
        [&](int b, const Eigen::Vector3d& x) { h.x[size_t(b)] = x, h.valid[size_t(b)] = true; });
    if (j.contains("mirror_offset_px")) {
      double v[2];
      j_numbers(j["mirror_offset_px"], "mirror_offset_px", 2, v);
      h.mirror_offset_px = Eigen::Vector2d(v[0], v[1]);
      h.mirror_offset_n =
          j.contains("mirror_offset_n")
              ? j_int(j["mirror_offset_n"], "mirror_offset_n", 1, std::numeric_limits<int>::max())
              : 1;
    }
    if (j.contains("mirror_only_in_head")) {
      const nlohmann::json& m = j_array(j["mirror_only_in_head"], "mirror_only_in_head", -1);
      j_points3(m, "mirror_only_in_head", int(m.size()), false,
                [&](int, const Eigen::Vector3d& x) { h.mirror_only.push_back(x); });
    }
    if (j.contains("chart_in_head")) {
      j_points3(j["chart_in_head"], "chart_in_head", kPoints, true,
                [&](int q, const Eigen::Vector3d& x) { h.chart.set(q, x); });
      h.has_chart = true;
    }
  } catch (const std::exception& e) {
    return bad(path + ": " + e.what());
  }
  *out = h;
  return Status::Ok();
}

}  // namespace mother::model
