#include "calib/calibrate.hpp"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <map>
#include <opencv2/calib3d.hpp>
#include <set>
#include <sstream>

#include "calib/baseline.hpp"
#include "calib/camera_model.hpp"
#include "calib/refine.hpp"

namespace mother::calib {

using base::Status;

bool CalibOptions::check(std::string* why) const {
  auto bad = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (min_tags_direct < 1 || min_tags_direct > 100) return bad("min_tags_direct must be in 1..100");
  if (min_tags_mirror < 0 || min_tags_mirror > 100) return bad("min_tags_mirror must be in 0..100");
  if (!(blur_ratio >= 0 && blur_ratio < 1)) return bad("blur_ratio must be in [0, 1)");
  if (!(huber_px > 0)) return bad("huber_px must be > 0");
  if (!(blur_weight_px == 0 || (blur_weight_px >= 0.05 && blur_weight_px <= 5)))
    return bad("blur_weight_px must be 0 or in 0.05..5");
  if (!(min_edge_bias_px >= 0 && min_edge_bias_px <= 0.2))
    return bad("min_edge_bias_px must be in 0..0.2");
  if (!(max_frame_rms_px > 0)) return bad("max_frame_rms_px must be > 0");
  if (!(outlier_factor > 1)) return bad("outlier_factor must be > 1");
  if (!(border_px >= 0 && border_px < 100)) return bad("border_px must be in [0, 100)");
  if (!(max_tag_rms_px > 0)) return bad("max_tag_rms_px must be > 0");
  if (!(tag_outlier_factor > 1)) return bad("tag_outlier_factor must be > 1");
  if (!(full_weight_side_px == 0 || (full_weight_side_px >= 4 && full_weight_side_px <= 200)))
    return bad("full_weight_side_px must be 0 or in 4..200");
  if (!(max_incidence_deg >= 30 && max_incidence_deg <= 90))
    return bad("max_incidence_deg must be in 30..90");
  if (!(min_rotation_spread_deg >= 0)) return bad("min_rotation_spread_deg must be >= 0");
  if (max_iterations < 1) return bad("max_iterations must be >= 1");
  if (threads < 1 || threads > 64) return bad("threads must be in 1..64");
  return true;
}

bool mirror_from_poses(const Eigen::Matrix4d& cft, const Eigen::Matrix4d& cfr, Eigen::Vector3d* n,
                       double* d) {
  const Eigen::Matrix3d S = Eigen::Vector3d(1, -1, 1).asDiagonal();
  const Eigen::Matrix3d M = cfr.topLeftCorner<3, 3>() * S * cft.topLeftCorner<3, 3>().transpose();
  // M ≈ I − 2nnᵀ: n is the eigenvector of (I − sym M)/2 with eigenvalue ≈ 1.
  Eigen::Matrix3d A = (Eigen::Matrix3d::Identity() - (M + M.transpose()) / 2) / 2;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(A);
  if (es.info() != Eigen::Success || es.eigenvalues()(2) < 0.5) return false;
  Eigen::Vector3d nn = es.eigenvectors().col(2).normalized();
  double dd = nn.dot(cft.block<3, 1>(0, 3) + cfr.block<3, 1>(0, 3)) / 2;
  if (dd < 0) {
    nn = -nn;
    dd = -dd;
  }
  *n = nn;
  *d = dd;
  return dd > 0;
}

using namespace detail;

namespace {

// Frames left with fewer tags than the minimum per view after dropping `what` go to *rejected.
void drop_thin_frames(const CalibOptions& opt, const std::string& what,
                      std::vector<WorkFrame>* frames, std::vector<Rejection>* rejected) {
  std::vector<WorkFrame> kept;
  for (WorkFrame& f : *frames) {
    const int nd = int(f.ids[0].size()), nm = int(f.ids[1].size());
    if (nd < opt.min_tags_direct || nm < opt.min_tags_mirror)
      rejected->push_back({f.index, "too few tags left after dropping " + what + ": " +
                                        std::to_string(nd) + " direct, " + std::to_string(nm) +
                                        " mirror"});
    else
      kept.push_back(std::move(f));
  }
  *frames = std::move(kept);
}

}  // namespace

Status calibrate(const std::vector<FrameTags>& input, const TargetLayout& layout,
                 cv::Size image_size, const capture::SplitGeometry& split,
                 const CalibOptions& options, CalibResult* result, const Rig* intrinsics,
                 const Progress& progress) {
  const auto t_start = std::chrono::steady_clock::now();
  auto say = [&](const std::string& m) {
    if (progress) progress(m);
  };
  std::string why;
  if (!options.check(&why)) return Status::Error(EINVAL, "calibration options: " + why);
  if (options.intrinsics_only && intrinsics)
    return Status::Error(EINVAL, "calibration options: intrinsics_only with fixed intrinsics");
  CalibOptions opt = options;
  const bool only_k = opt.intrinsics_only;  // grid session: the direct view, no mirror
  if (only_k) opt.min_tags_mirror = 0;
  if (!split.check(image_size.width, image_size.height, &why))
    return Status::Error(Status::kBadInput, why);
  CalibResult res;

  // 1. Keep the tags the layout knows; count what each view saw.
  std::map<int, int> unknown;  // id → frames
  int any_tags = 0, any_direct = 0, any_mirror = 0;
  std::vector<WorkFrame> frames;
  for (const FrameTags& in : input) {
    WorkFrame f;
    f.index = in.index;
    std::vector<double> sharp;
    bool has[2] = {false, false};
    for (const TagDetection& t : in.tags) {
      if (t.view == TagView::kWhole) continue;
      const int v = t.view == TagView::kMirror ? 1 : 0;
      has[v] = true;
      const TagGeometry* g = layout.find(t.id);
      if (!g) {
        unknown[t.id]++;
        continue;
      }
      const capture::PixelRect& r = v ? split.mirror : split.direct;
      bool inside = true;
      for (const cv::Point2d& q : t.corners)
        inside = inside && q.x >= r.x - 0.5 + opt.border_px &&
                 q.x <= r.x + r.w - 0.5 - opt.border_px && q.y >= r.y - 0.5 + opt.border_px &&
                 q.y <= r.y + r.h - 0.5 - opt.border_px;
      if (!inside) {
        ++res.tags_at_border;
        continue;
      }
      if (t.occluded) {  // partly hidden: its corners are tenths of a px off (detect.hpp)
        ++res.tags_occluded;
        continue;
      }
      f.ids[v].push_back(t.id);
      f.grid[v].push_back(t.grid_refined ? 1 : 0);
      f.width[v].push_back(t.edge_width_px);
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector3d& X = g->corners_in_target[k];
        f.obj[v].emplace_back(X.x(), X.y(), X.z());
        f.px[v].push_back(t.corners[k]);
      }
      sharp.push_back(t.sharpness);
    }
    any_tags += !in.tags.empty();
    any_direct += has[0];
    any_mirror += has[1];
    f.sharpness = median(sharp);
    // Intrinsics only: the mirror view's tags are the reflected target seen by the real camera
    // (its own proper pose; corners mirrored by S = diag(1, −1, 1) in the target frame), so they
    // constrain K and dist over the mirror half of the frame without any mirror unknowns.
    std::vector<WorkFrame> cand;
    if (only_k) {
      WorkFrame fm;
      fm.index = f.index;
      fm.reflected = true;
      fm.sharpness = f.sharpness;
      for (const cv::Point3d& X : f.obj[1]) fm.obj[0].emplace_back(X.x, -X.y, X.z);
      fm.px[0] = std::move(f.px[1]);
      fm.ids[0] = std::move(f.ids[1]);
      fm.grid[0] = std::move(f.grid[1]);
      fm.width[0] = std::move(f.width[1]);
      f.obj[1].clear(), f.px[1].clear(), f.ids[1].clear(), f.grid[1].clear(), f.width[1].clear();
      cand.push_back(std::move(f));
      if (!fm.ids[0].empty()) cand.push_back(std::move(fm));
    } else {
      cand.push_back(std::move(f));
    }
    for (WorkFrame& c : cand) {
      const int nd = int(c.ids[0].size()), nm = int(c.ids[1].size());
      if (nd < opt.min_tags_direct || nm < opt.min_tags_mirror) {
        res.rejected.push_back(
            {c.index, std::string(c.reflected ? "mirror view (as a reflected target): " : "") +
                          "too few tags: " + std::to_string(nd) + " direct (need " +
                          std::to_string(opt.min_tags_direct) + "), " + std::to_string(nm) +
                          " mirror (need " + std::to_string(opt.min_tags_mirror) + ")"});
        continue;
      }
      frames.push_back(std::move(c));
    }
  }
  const std::string n_in = std::to_string(input.size());
  if (input.empty()) return Status::Error(Status::kBadInput, "no frames to calibrate from");
  if (any_tags == 0)
    return Status::Error(Status::kBadInput, "no AprilTags (tag36h11) found in any of the " + n_in +
                                                " frames: is the target in view, lit and sharp?");
  if (!unknown.empty()) {
    std::string ids;
    for (auto [id, n] : unknown) ids += (ids.empty() ? "" : ", ") + std::to_string(id);
    res.warnings.push_back("tag ids not in the layout " + layout.source + " ignored: " + ids);
    say("warning: " + res.warnings.back());
  }
  if (any_mirror == 0 && !only_k)
    return Status::Error(
        Status::kBadInput,
        "tags were found only in the direct view, never in the mirror view "
        "(mirror rectangle [" +
            std::to_string(split.mirror.x) + ", " + std::to_string(split.mirror.y) + ", " +
            std::to_string(split.mirror.w) + ", " + std::to_string(split.mirror.h) +
            "]): the mirror view is empty or the split is wrong");
  if (any_direct == 0)
    return Status::Error(Status::kBadInput,
                         "tags were found only in the mirror view, never in the direct view: the "
                         "direct view is empty or the split is wrong");
  if (frames.empty() && !unknown.empty() && res.rejected.size() == input.size()) {
    bool none_known = true;
    for (const FrameTags& in : input)
      for (const TagDetection& t : in.tags) none_known = none_known && !layout.find(t.id);
    if (none_known)
      return Status::Error(Status::kBadInput, "none of the detected tag ids is in the layout " +
                                                  layout.source + " (" + res.warnings.back() +
                                                  "): wrong layout file?");
  }
  if (frames.empty())
    return Status::Error(
        Status::kBadInput,
        "no frame shows enough tags in both views (" + res.rejected.front().why + " in frame " +
            std::to_string(res.rejected.front().index) + ")" +
            (res.tags_occluded ? "; " + std::to_string(res.tags_occluded) +
                                     " tag sightings were flagged partly hidden (a white ring "
                                     "darkened or a border side covered: is there a white margin "
                                     "of one cell around every tag?)"
                               : std::string()));

  // 2. Blur: tags much less sharp than the typical frame.
  if (opt.blur_ratio > 0 && frames.size() >= 3) {
    std::vector<double> s;
    for (const WorkFrame& f : frames) s.push_back(f.sharpness);
    const double med = median(s);
    std::vector<WorkFrame> kept;
    for (WorkFrame& f : frames) {
      if (f.sharpness < opt.blur_ratio * med)
        res.rejected.push_back({f.index, "blurred: tag sharpness " + fmt(f.sharpness, 1) + " < " +
                                             fmt(opt.blur_ratio, 2) + " x median " + fmt(med, 1)});
      else
        kept.push_back(std::move(f));
    }
    frames = std::move(kept);
  }
  say(std::to_string(frames.size()) + " of " + n_in + " frames have enough tags in " +
      (only_k ? "the direct view" : "both views"));

  // 3. Intrinsics start.
  Params p{};
  // Blur: sightings whose sides are wider than the view's sharpest weigh less (blur_weight).
  for (int v = 0; v < 2; ++v) {
    std::vector<double> w;
    for (const WorkFrame& f : frames)
      for (int s = 0; s < 2; ++s)
        if ((f.reflected ? 1 : s) == v)
          for (double x : f.width[s])
            if (x > 0) w.push_back(x);
    if (w.empty()) continue;
    std::nth_element(w.begin(), w.begin() + w.size() / 10, w.end());
    p.sharp_width[v] = w[w.size() / 10];
  }
  const bool fixed = intrinsics != nullptr;
  if (fixed) {
    p.intr[0] = intrinsics->K(0, 0);
    p.intr[1] = intrinsics->K(1, 1);
    p.intr[2] = intrinsics->K(0, 2);
    p.intr[3] = intrinsics->K(1, 2);
    for (int i = 0; i < 5; ++i) p.dist[i] = intrinsics->dist[i];
    say("intrinsics fixed: fx " + fmt(p.intr[0], 2) + " fy " + fmt(p.intr[1], 2));
  } else {
    std::string note;
    if (!init_intrinsics(frames, layout, image_size, &p, &note)) {
      // No usable planar groups: a typical webcam field of view, principal point at the centre.
      p.intr[0] = p.intr[1] = 1.0 * image_size.width;
      p.intr[2] = (image_size.width - 1) / 2.0;
      p.intr[3] = (image_size.height - 1) / 2.0;
      note = "no planar tag groups for a closed-form start: assuming fx = fy = image width";
    }
    say(note);
  }

  if (!fixed && opt.fix_principal_point) {
    p.intr[2] = (image_size.width - 1) / 2.0;
    p.intr[3] = (image_size.height - 1) / 2.0;
  }
  if (!fixed && opt.square_pixels) p.intr[0] = p.intr[1] = (p.intr[0] + p.intr[1]) / 2;

  // 4. Direct poses by PnP.
  {
    std::vector<WorkFrame> kept;
    for (WorkFrame& f : frames) {
      Eigen::Matrix4d T;
      if (!pnp(f.obj[0], f.px[0], p, &T)) {
        res.rejected.push_back({f.index, "no pose from the direct view (PnP failed)"});
        continue;
      }
      pose_to_params(T, f.pose);
      kept.push_back(std::move(f));
    }
    frames = std::move(kept);
  }
  if (frames.empty()) return Status::Error(Status::kBadInput, "no frame gave a target pose");

  // 5. Degeneracy: orientations must vary for intrinsics to be observable.
  double spread = 0;
  {
    std::vector<Eigen::Matrix3d> Rs;
    for (const WorkFrame& f : frames)
      if (!f.reflected) Rs.push_back(params_to_pose(f.pose).topLeftCorner<3, 3>());
    for (size_t i = 0; i < Rs.size(); ++i)
      for (size_t j = i + 1; j < Rs.size(); ++j)
        spread = std::max(spread, Eigen::AngleAxisd(Rs[i].transpose() * Rs[j]).angle());
  }
  spread *= 180 / M_PI;
  if (!fixed && (frames.size() < 3 || spread < opt.min_rotation_spread_deg))
    return Status::Error(
        Status::kBadInput,
        "degenerate input: " + std::to_string(frames.size()) + " usable frame(s) whose target " +
            "orientations differ by at most " + fmt(spread, 2) + " deg (need >= 3 frames and " +
            fmt(opt.min_rotation_spread_deg, 1) +
            " deg): focal length, principal point and "
            "distortion are not observable from one pose. Move the head between frames, or pass "
            "--intrinsics");

  // 6. Mirror start: direct pose vs the pose of the reflected target.
  if (only_k) {
    p.n[0] = 1, p.n[1] = p.n[2] = 0;  // not in the problem: no mirror sightings
    p.d = 1;
  } else {
    std::vector<double> ds, nx, ny, nz;
    for (const WorkFrame& f : frames) {
      std::vector<cv::Point3d> flipped;
      for (const cv::Point3d& X : f.obj[1]) flipped.emplace_back(X.x, -X.y, X.z);
      Eigen::Matrix4d Tm, T = params_to_pose(f.pose);
      Eigen::Vector3d n;
      double d;
      if (pnp(flipped, f.px[1], p, &Tm) && mirror_from_poses(T, Tm, &n, &d)) {
        ds.push_back(d);
        nx.push_back(n.x());
        ny.push_back(n.y());
        nz.push_back(n.z());
      }
    }
    if (ds.empty()) return Status::Error(Status::kBadInput, "no frame gave a mirror pose");
    Eigen::Vector3d n(median(nx), median(ny), median(nz));
    n.normalize();
    for (int i = 0; i < 3; ++i) p.n[i] = n[i];
    p.d = median(ds);
    say("mirror start from " + std::to_string(ds.size()) + " frames: n = (" + fmt(n.x(), 4) + ", " +
        fmt(n.y(), 4) + ", " + fmt(n.z(), 4) + "), d = " + fmt(p.d, 1) + " mm");
  }
  auto to_rig = [&](const Params& q) {
    Rig r;
    r.image_size = image_size;
    r.K = cv::Matx33d(q.intr[0], 0, q.intr[2], 0, q.intr[1], q.intr[3], 0, 0, 1);
    for (int i = 0; i < 5; ++i) r.dist[i] = q.dist[i];
    r.split = split;
    r.mirror_normal = Eigen::Vector3d(q.n[0], q.n[1], q.n[2]).normalized();
    r.mirror_distance_mm = q.d;
    r.intrinsics_only = only_k;
    return r;
  };
  res.start = to_rig(p);

  // 7. Oblique sightings out (start poses and mirror are good to a degree or so).
  if (opt.max_incidence_deg < 90) {
    res.tags_oblique = drop_oblique_tags(p, layout, opt.max_incidence_deg, &frames);
    if (res.tags_oblique)
      say(std::to_string(res.tags_oblique) + " tag sightings seen more obliquely than " +
          fmt(opt.max_incidence_deg, 0) + " deg left out");
    drop_thin_frames(opt, "oblique ones", &frames, &res.rejected);
    if (frames.size() < 2)
      return Status::Error(Status::kBadInput,
                           "too few frames left after dropping tags seen more obliquely than " +
                               fmt(opt.max_incidence_deg, 0) + " deg");
  }

  // 8. Joint refinement; drop frames with large residuals and refine again.
  for (int round = 0; round < 8; ++round) {
    std::string summary;
    solve(opt, fixed, &p, &frames, &summary);
    std::vector<double> rms;
    for (const WorkFrame& f : frames) rms.push_back(f.rms_all);
    const double med = median(rms),
                 limit = std::max(opt.max_frame_rms_px, opt.outlier_factor * med);
    say("refinement " + std::to_string(round + 1) + ": " + std::to_string(frames.size()) +
        " frames, median frame RMS " + fmt(med) + " px (" + summary + ")");
    std::vector<WorkFrame> kept;
    for (WorkFrame& f : frames) {
      if (f.rms_all > limit)
        res.rejected.push_back(
            {f.index, "large residual: RMS " + fmt(f.rms_all) + " px > " + fmt(limit) + " px"});
      else
        kept.push_back(std::move(f));
    }
    bool changed = kept.size() != frames.size();
    if (!changed) {
      // Whole frames are fine: look for single bad tags, and drop frames left too thin.
      const int dropped = drop_outlier_tags(p, opt, &kept);
      res.tags_rejected += dropped;
      changed = dropped > 0;
      if (dropped) say(std::to_string(dropped) + " tag sightings dropped as outliers");
      drop_thin_frames(opt, "outlier tags", &kept, &res.rejected);
    }
    frames = std::move(kept);
    if (frames.size() < 2)
      return Status::Error(Status::kBadInput, "too few frames left after rejecting outliers");
    if (!changed) break;
    if (round == 7) solve(opt, fixed, &p, &frames, &summary);  // the last cut still gets a solve
  }
  // Edge biases too small to matter cost more precision than they remove: held at 0 then.
  CalibOptions solved = opt;
  if (opt.fit_edge_bias) {
    double largest = 0;
    for (int v = 0; v < 2; ++v)
      for (int k = 0; k < 2; ++k) largest = std::max(largest, std::abs(p.bias[v][k]));
    if (largest < opt.min_edge_bias_px) {
      solved.fit_edge_bias = false;
      for (int v = 0; v < 2; ++v) p.bias[v][0] = p.bias[v][1] = 0;
      std::string summary;
      solve(solved, fixed, &p, &frames, &summary);
      say("edge bias below " + fmt(opt.min_edge_bias_px, 3) + " px (largest " + fmt(largest, 3) +
          "): held at 0");
    }
  }
  if (res.tags_at_border)
    say(std::to_string(res.tags_at_border) + " tag sightings within " + fmt(opt.border_px, 1) +
        " px of a view's edge ignored");
  if (res.tags_occluded)
    say(std::to_string(res.tags_occluded) + " tag sightings partly hidden (detector) ignored");

  // 9. Results.
  res.rig = to_rig(p);
  for (int v = 0; v < 2; ++v)
    for (int k = 0; k < 2; ++k) res.edge_bias_px[v][k] = p.bias[v][k];
  if (solved.fit_edge_bias)
    say("edge bias (tag squares seen bigger by, per side; border fit / grid fit): direct " +
        fmt(p.bias[0][0], 3) + " / " + fmt(p.bias[0][1], 3) + " px, mirror " +
        fmt(p.bias[1][0], 3) + " / " + fmt(p.bias[1][1], 3) + " px");
  const auto seconds_since = [](std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
  };
  res.time_s.emplace_back("solve", seconds_since(t_start));
  const auto t_precision = std::chrono::steady_clock::now();
  if (opt.precision && estimate_uncertainty(solved, fixed, p, frames, &res.uncertainty)) {
    const Uncertainty& u = res.uncertainty;
    say("precision (1 sigma): " +
        (fixed ? std::string()
               : "focal " + fmt(u.intr_std[0], 2) + " px, principal point " +
                     fmt(u.principal_point_px(), 2) + " px, ") +
        (only_k ? std::string("no mirror (intrinsics only)")
                : "mirror normal " + fmt(u.mirror_normal_std_deg, 4) + " deg, distance " +
                      fmt(u.mirror_distance_std_mm, 3) + " mm"));
  }
  if (opt.precision) res.time_s.emplace_back("precision", seconds_since(t_precision));
  double sum[2] = {0, 0};
  int n[2] = {0, 0};
  std::set<int> used;
  for (const WorkFrame& f : frames) {
    used.insert(f.index);
    for (int v = 0; v < 2; ++v) {
      const int view = f.reflected ? 1 : v;  // a reflected target's corners are mirror pixels
      res.corners_px[view].insert(res.corners_px[view].end(), f.px[v].begin(), f.px[v].end());
      sum[view] += f.rms[v] * f.rms[v] * f.obj[v].size();
      n[view] += int(f.obj[v].size());
    }
    if (f.reflected) continue;  // its pose is the reflected target's: not a head pose
    FrameResult fr;
    fr.index = f.index;
    fr.camera_from_target = params_to_pose(f.pose);
    fr.camera_from_head = fr.camera_from_target * layout.target_from_head;
    fr.rms_direct_px = f.rms[0];
    fr.rms_mirror_px = f.rms[1];
    fr.rms_px = f.rms_all;
    fr.tags_direct = int(f.ids[0].size());
    fr.tags_mirror = int(f.ids[1].size());
    res.frames.push_back(fr);
  }
  res.corners_direct = n[0];
  res.corners_mirror = n[1];
  res.rig.rms_direct_px = n[0] ? std::sqrt(sum[0] / n[0]) : 0;
  res.rig.rms_mirror_px = n[1] ? std::sqrt(sum[1] / n[1]) : 0;
  res.rig.rms_all_px = std::sqrt((sum[0] + sum[1]) / std::max(1, n[0] + n[1]));
  res.rig.frames_used = int(used.size());
  std::time_t now = std::time(nullptr);
  char date[32];
  std::strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  res.rig.date = date;
  res.coverage_direct = coverage(frames, 0, split.direct);
  res.coverage_mirror = coverage(frames, only_k ? 0 : 1, split.mirror);
  // (A grid session's mirror sightings are a bonus: only its direct coverage is judged.)
  if (!fixed && (res.coverage_direct < kLowCoverage[0] ||
                 (!only_k && res.coverage_mirror < kLowCoverage[1]))) {
    res.warnings.push_back(
        "the tags' corners cover only " + fmt(100 * res.coverage_direct, 0) +
        " % of the direct "
        "view and " +
        fmt(100 * res.coverage_mirror, 0) +
        " % of the mirror view: focal length, "
        "principal point and distortion are poorly observed. Record again moving the target "
        "across the whole view, near and far, turning and tilting it by 30-40 degrees, or pass "
        "--intrinsics from a grid session (mother target --grid)");
    say("warning: " + res.warnings.back());
  }
  std::sort(res.rejected.begin(), res.rejected.end(),
            [](const Rejection& a, const Rejection& b) { return a.index < b.index; });

  // 9. Baseline on the same detections.
  if (opt.baseline) {
    const auto t_baseline = std::chrono::steady_clock::now();
    std::vector<BaselineFrame> bf;
    for (const WorkFrame& f : frames) {
      BaselineFrame b;
      b.index = f.index;
      for (int v = 0; v < 2; ++v) {
        b.obj[v] = f.obj[v];
        b.px[v] = f.px[v];
        b.ids[v] = f.ids[v];
      }
      bf.push_back(std::move(b));
    }
    res.baseline = run_baseline(bf, image_size, split, res.start, fixed, &res.rig);
    say(res.baseline.ok ? "baseline (stereoCalibrate): RMS " + fmt(res.baseline.rms_px) +
                              " px on " + std::to_string(res.baseline.frames) + " frames"
                        : "baseline failed: " + res.baseline.why);
    res.time_s.emplace_back("baseline", seconds_since(t_baseline));
  }
  *result = std::move(res);
  return Status::Ok();
}

}  // namespace mother::calib
