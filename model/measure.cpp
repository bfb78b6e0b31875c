#include "model/measure.hpp"

#include <Eigen/Dense>
#include <Eigen/Geometry>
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

// Refines camera_from_target on the tag corners of *both* views (the mirror view is a second,
// reflected camera: a direct-view PnP alone leaves the depth ~1 mm uncertain at 0.5 m). Gauss–
// Newton on the pixel residuals with a numeric Jacobian over a rotation vector and translation.
Eigen::Matrix4d refine_target_pose(const calib::Rig& rig, const Eigen::Matrix4d& init,
                                   const std::vector<Eigen::Vector3d>& obj,
                                   const std::vector<cv::Point2d>& img,
                                   const std::vector<bool>& mirror) {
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
      const calib::Rig::Projection pr = rig.project(apply(T, obj[i]));
      const cv::Point2d q = mirror[i] ? pr.mirror : pr.direct;
      (*r)(2 * i) = q.x - img[i].x, (*r)(2 * i + 1) = q.y - img[i].y;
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

std::vector<Bead3> frame_beads(const cv::Mat& bgr, const calib::Rig& rig, const MeasureOptions& o) {
  return match_beads(detect_beads(bgr, rig.split.direct, o), detect_beads(bgr, rig.split.mirror, o),
                     rig, o);
}

// A posture is held over its segment's frames: each point of the central frame becomes the
// mean of its measurements over the segment (those within gate of their median: a mislabelled
// or badly matched bead in one frame does not drag the mean), which divides the pixel noise.
void average_segments(const Labels& labels, double gate, PointsFile* pf) {
  std::map<int, MeasuredFrame*> by_index;
  for (MeasuredFrame& f : pf->frames) by_index[f.index] = &f;
  for (const Segment& g : labels.segments) {
    auto c = by_index.find(g.central_frame());
    if (c == by_index.end()) continue;
    for (int p = 0; p < kPoints; ++p) {
      std::vector<Eigen::Vector3d> v;
      for (int i = g.first_frame; i <= g.last_frame; ++i) {
        auto f = by_index.find(i);
        if (f != by_index.end() && f->second->points.valid[p]) v.push_back(f->second->points.x[p]);
      }
      if (v.size() < 2) continue;
      Eigen::Vector3d med;
      for (int k = 0; k < 3; ++k) {
        std::vector<double> a;
        for (const auto& x : v) a.push_back(x(k));
        std::nth_element(a.begin(), a.begin() + a.size() / 2, a.end());
        med(k) = a[a.size() / 2];
      }
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      int n = 0;
      for (const auto& x : v)
        if ((x - med).norm() < gate) sum += x, ++n;
      if (n > 0) c->second->points.set(p, sum / n);
    }
  }
}

}  // namespace

bool MeasureOptions::check(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (!(min_excess > 0)) return fail("min_excess must be > 0");
  if (!(fine_sigma_px > 0 && broad_sigma_px > fine_sigma_px))
    return fail("need 0 < fine_sigma_px < broad_sigma_px");
  if (centroid_radius_px < 1 || centroid_radius_px > 4)
    return fail("centroid_radius_px must be in 1..4");
  if (!(centroid_floor >= 0 && centroid_floor < 1)) return fail("centroid_floor must be in [0, 1)");
  if (!(min_area_px > 0 && max_area_px >= min_area_px)) return fail("bad blob area range");
  if (!(max_residual_px > 0)) return fail("max_residual_px must be > 0");
  if (min_rigid < 3) return fail("min_rigid must be ≥ 3");
  if (!(label_gate_mm > 0 && label_ratio >= 1))
    return fail("need label_gate_mm > 0, label_ratio ≥ 1");
  if (!(cpd_beta_mm > 0 && cpd_lambda > 0)) return fail("need cpd_beta_mm, cpd_lambda > 0");
  if (!(cpd_outliers >= 0 && cpd_outliers <= 0.9)) return fail("cpd_outliers must be in 0..0.9");
  if (!(average_gate_mm > 0)) return fail("average_gate_mm must be > 0");
  return true;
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
    if (j.contains("chart_in_head")) {
      const auto& c = j.at("chart_in_head");
      if (c.size() != kPoints) return bad(path + ": chart_in_head needs 64 points");
      for (int q = 0; q < kPoints; ++q)
        if (c[q].is_array())
          h.chart.set(q, Eigen::Vector3d(c[q][0].get<double>(), c[q][1].get<double>(),
                                         c[q][2].get<double>()));
      h.has_chart = true;
    }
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
    std::vector<Eigen::Vector3d> all_obj;
    std::vector<cv::Point2d> all_img;
    std::vector<bool> all_mirror;
    for (const calib::TagDetection& t : det.detect_views(gray, split)) {
      const calib::TagGeometry* g = layout.find(t.id);
      if (!g || (t.view != calib::TagView::kDirect && t.view != calib::TagView::kMirror)) continue;
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector3d& c = g->corners_in_target[k];
        if (t.view == calib::TagView::kDirect)
          obj.push_back({c.x(), c.y(), c.z()}), img.push_back(t.corners[k]);
        all_obj.push_back(c), all_img.push_back(t.corners[k]);
        all_mirror.push_back(t.view == calib::TagView::kMirror);
      }
    }
    if (obj.size() < 8) continue;
    cv::Vec3d rv, tv;
    if (!cv::solvePnP(obj, img, cv::Mat(rig.K), cv::Mat(rig.dist), rv, tv, false,
                      cv::SOLVEPNP_SQPNP))
      continue;
    cv::solvePnPRefineLM(obj, img, cv::Mat(rig.K), cv::Mat(rig.dist), rv, tv);
    const Eigen::Matrix4d cft =  // camera_from_target
        refine_target_pose(rig, calib::pose_from_rvec_tvec(rv, tv), all_obj, all_img, all_mirror);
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
    if (c.n >= std::max(3, int(0.15 * used))) beads.push_back(c.mean());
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
    h.chart = tp, h.has_chart = true;
    // The moving beads' prior for labelling is the chart's posture, all of them (one posture:
    // a smooth drift maps it onto any other). The calibration session bites the target, a
    // posture of its own, and turns the head, so it sees some moving beads only: mixing its
    // positions with the chart's would make an incoherent prior. Rigid beads come from the
    // calibration (they give the head pose); the chart never stands in for a measurement.
    int charted = 0;
    for (int b = 0; b < kBeads; ++b)
      if (!h.rigid[b]) h.x[b] = tp.x[b], h.valid[b] = true, ++charted;
    if (log) *log += path + ": " + std::to_string(charted) + " moving beads named by the chart\n";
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
                         PointsFile* out, std::string* log, const LipOptions& lo,
                         const IncisorOptions& io) {
  std::string why;
  if (!o.check(&why)) return bad("measure options: " + why);
  if (!lo.check(&why)) return bad("lip options: " + why);
  if (!io.check(&why)) return bad("incisor options: " + why);
  LipChart lip_chart;
  JawChart jaw_chart;
  const bool lips_on = ref.has_chart && lip_chart_from(ref.chart, &lip_chart);
  const bool jaw_on = ref.has_chart && jaw_chart_from(ref.chart, ref.rigid, io, &jaw_chart);
  if (log && !lips_on) *log += path + ": no lip chart in the bead reference: lips not measured\n";
  if (log && !jaw_on) *log += path + ": no jaw chart in the bead reference: LT not measured\n";
  // LT: per measured frame its chin prediction, and the teeth measurement where they show.
  std::vector<std::optional<Eigen::Vector3d>> lt_pred;
  std::vector<Eigen::Vector3d> pairs_pred, pairs_meas;
  int lips_fitted = 0;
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
    const std::vector<Blob> bd = detect_beads(bgr, rig.split.direct, o),
                            bm = detect_beads(bgr, rig.split.mirror, o);
    std::vector<Bead3> beads = match_beads(bd, bm, rig, o);
    std::vector<Eigen::Vector3d> P;
    for (const Bead3& b : beads) P.push_back(b.x_in_camera);
    MeasuredFrame mf;
    std::optional<Eigen::Vector3d> lt_pred_here;
    std::array<cv::Point2d, kLipPoints> lip_px;
    bool have_lip_px = false;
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
      // The prior is always the reference posture, never the previous frame: a bead misnamed
      // once would otherwise carry its wrong name on; the drift absorbs the posture change.
      std::array<Eigen::Vector3d, kBeads> drifted;
      label_beads(q, ref.x, ref.valid, o, &drifted);
      for (int pass = 1; pass < o.label_passes; ++pass) {
        // Again from the beads the predictions re-paired (no cross-paired epipolar strays).
        std::vector<int> nm;
        const std::vector<Bead3> again =
            beads_at_predictions(bd, bm, rig, drifted, ref.valid, cfh, o, &nm);
        q.clear();
        for (const Bead3& b : again) q.push_back(apply(hfc, b.x_in_camera));
        label_beads(q, ref.x, ref.valid, o, &drifted);
      }
      // Second pass at the drifted prior's positions (which also re-pairs the views), then the
      // head pose again from the named rigid beads, a named least-squares fit.
      std::vector<int> names;
      beads = beads_at_predictions(bd, bm, rig, drifted, ref.valid, cfh, o, &names);
      std::vector<Eigen::Vector3d> ra, pa;
      for (size_t k = 0; k < names.size(); ++k)
        if (ref.rigid[names[k]]) ra.push_back(ref.x[names[k]]), pa.push_back(beads[k].x_in_camera);
      if (int(ra.size()) >= o.min_rigid) cfh = fit_rigid(ra, pa), mf.camera_from_head = cfh;
      const Eigen::Matrix4d hfc2 = inverse(cfh);
      for (size_t k = 0; k < names.size(); ++k) {
        const Eigen::Vector3d x = apply(hfc2, beads[k].x_in_camera);
        if ((x - drifted[names[k]]).norm() < o.predict_gate_mm) mf.points.set(names[k], x);
      }
      // UT is rigid with the skull and the head frame's origin is defined at its edge by the
      // bite plate (target_from_head), so in the head frame it is known exactly.
      mf.points.set(kUT, Eigen::Vector3d::Zero());
      LipMeasurement lm;
      // The lower lip rides on the jaw: the chart's lower lip is carried by the jaw's motion
      // (from the chin beads) before the fit, so its shape turns with the mandible.
      LipChart chart_here = lip_chart;
      Eigen::Matrix4d jaw;
      if (jaw_on && jaw_from_chin(jaw_chart, mf.points, &jaw))
        for (int i = 0; i < kLipPoints; ++i)
          if (lip_is_lower(i))
            chart_here[i] = jaw.topLeftCorner<3, 3>() * lip_chart[i] + jaw.topRightCorner<3, 1>();
      if (lips_on && fit_lips(bgr, rig, cfh, chart_here, lo, &lm)) {
        ++lips_fitted;
        for (int i = 0; i < kLipPoints; ++i) mf.points.set(kFirstLip + i, lm.x[i]);
        lip_px = lm.direct_px, have_lip_px = true;
        Eigen::Vector3d pred, seen;
        if (jaw_on && predict_lt_from_chin(jaw_chart, mf.points, &pred)) {
          lt_pred_here = pred;
          if (measure_lt(bgr, rig, cfh, lm, pred, io, &seen)) {
            mf.points.set(kLT, seen);
            pairs_pred.push_back(pred), pairs_meas.push_back(seen);
          }
        }
      } else if (jaw_on) {
        Eigen::Vector3d pred;
        if (predict_lt_from_chin(jaw_chart, mf.points, &pred)) lt_pred_here = pred;
      }
    }
    lt_pred.push_back(mf.points.valid[kLT] ? std::nullopt : lt_pred_here);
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
      if (have_lip_px)
        for (const cv::Point2d& p : lip_px)
          cv::circle(img, p, 1, cv::Scalar(0, 255, 255), cv::FILLED, cv::LINE_AA);
      char name[64];
      std::snprintf(name, sizeof name, "/frame_%05d.png", index);
      cv::imwrite(draw_dir + name, img);
    }
    pf.frames.push_back(std::move(mf));
  }
  if (!s.is_end()) return s;
  // LT where the teeth did not show: the chin prediction through the predictor learned where
  // they did (measured ≈ A·predicted + b).
  const LtCorrection corr = fit_lt_correction(pairs_pred, pairs_meas);
  int lt_predicted = 0;
  for (size_t k = 0; k < pf.frames.size(); ++k)
    if (lt_pred[k]) pf.frames[k].points.set(kLT, corr.apply(*lt_pred[k])), ++lt_predicted;
  if (log && (lips_on || jaw_on))
    *log += path + ": lips fitted in " + std::to_string(lips_fitted) + " frames; LT seen in " +
            std::to_string(pairs_meas.size()) + ", predicted in " + std::to_string(lt_predicted) +
            "\n";
  if (labels && o.average_segment) average_segments(*labels, o.average_gate_mm, &pf);
  if (log)
    *log += path + ": " + std::to_string(pf.frames.size()) + " frames measured, head pose in " +
            std::to_string(posed) + "\n";
  *out = std::move(pf);
  return Status::Ok();
}

}  // namespace mother::model
