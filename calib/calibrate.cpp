#include "calib/calibrate.hpp"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <ctime>
#include <map>
#include <opencv2/calib3d.hpp>
#include <set>
#include <sstream>

#include "calib/baseline.hpp"
#include "calib/camera_model.hpp"

namespace mother::calib {

using capture::Status;

bool CalibOptions::check(std::string* why) const {
  auto bad = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (min_tags_direct < 1 || min_tags_direct > 100) return bad("min_tags_direct must be in 1..100");
  if (min_tags_mirror < 1 || min_tags_mirror > 100) return bad("min_tags_mirror must be in 1..100");
  if (!(blur_ratio >= 0 && blur_ratio < 1)) return bad("blur_ratio must be in [0, 1)");
  if (!(huber_px > 0)) return bad("huber_px must be > 0");
  if (!(max_frame_rms_px > 0)) return bad("max_frame_rms_px must be > 0");
  if (!(outlier_factor > 1)) return bad("outlier_factor must be > 1");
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

namespace {

struct WorkFrame {
  int index = 0;
  std::vector<cv::Point3d> obj[2];  // [direct, mirror] target corners
  std::vector<cv::Point2d> px[2];   // full-frame pixels
  std::vector<int> ids[2];          // tag id per tag (not per corner)
  double sharpness = 0;
  double pose[6] = {0, 0, 0, 0, 0, 0};  // angle-axis, t (camera_from_target)
  double rms[2] = {0, 0}, rms_all = 0;
};

struct DirectCost {
  DirectCost(cv::Point2d px, cv::Point3d X, bool square)  // square: fy := fx
      : u(px.x), v(px.y), X{X.x, X.y, X.z}, sq(square) {}
  template <typename T>
  bool operator()(const T* intr_in, const T* dist, const T* pose, T* res) const {
    const T intr[4] = {intr_in[0], sq ? intr_in[0] : intr_in[1], intr_in[2], intr_in[3]};
    T Xt[3] = {T(X[0]), T(X[1]), T(X[2])}, xc[3], uv[2];
    ceres::AngleAxisRotatePoint(pose, Xt, xc);
    for (int i = 0; i < 3; ++i) xc[i] += pose[3 + i];
    project_pinhole(intr, dist, xc, uv);
    res[0] = uv[0] - T(u);
    res[1] = uv[1] - T(v);
    return true;
  }
  double u, v, X[3];
  bool sq;
};

struct MirrorCost {
  MirrorCost(cv::Point2d px, cv::Point3d X, bool square)
      : u(px.x), v(px.y), X{X.x, X.y, X.z}, sq(square) {}
  template <typename T>
  bool operator()(const T* intr_in, const T* dist, const T* n, const T* d, const T* pose,
                  T* res) const {
    const T intr[4] = {intr_in[0], sq ? intr_in[0] : intr_in[1], intr_in[2], intr_in[3]};
    T Xt[3] = {T(X[0]), T(X[1]), T(X[2])}, xc[3], xr[3], uv[2];
    ceres::AngleAxisRotatePoint(pose, Xt, xc);
    for (int i = 0; i < 3; ++i) xc[i] += pose[3 + i];
    reflect_point(n, d[0], xc, xr);
    project_pinhole(intr, dist, xr, uv);
    res[0] = uv[0] - T(u);
    res[1] = uv[1] - T(v);
    return true;
  }
  double u, v, X[3];
  bool sq;
};

struct Params {
  double intr[4];
  double dist[5];
  double n[3];
  double d;
};

// Reprojection of one corner with the current parameters.
cv::Point2d reproject(const Params& p, const double* pose, const cv::Point3d& X, bool mirror) {
  double Xt[3] = {X.x, X.y, X.z}, xc[3], xr[3], uv[2];
  ceres::AngleAxisRotatePoint(pose, Xt, xc);
  for (int i = 0; i < 3; ++i) xc[i] += pose[3 + i];
  if (mirror) {
    reflect_point(p.n, p.d, xc, xr);
    project_pinhole(p.intr, p.dist, xr, uv);
  } else {
    project_pinhole(p.intr, p.dist, xc, uv);
  }
  return {uv[0], uv[1]};
}

void frame_rms(const Params& p, WorkFrame* f) {
  double sum[2] = {0, 0};
  for (int v = 0; v < 2; ++v) {
    for (size_t i = 0; i < f->obj[v].size(); ++i) {
      cv::Point2d e = reproject(p, f->pose, f->obj[v][i], v == 1) - f->px[v][i];
      sum[v] += e.dot(e);
    }
    f->rms[v] = f->obj[v].empty() ? 0 : std::sqrt(sum[v] / (2.0 * f->obj[v].size()));
  }
  size_t n = f->obj[0].size() + f->obj[1].size();
  f->rms_all = n ? std::sqrt((sum[0] + sum[1]) / (2.0 * n)) : 0;
}

void solve(const CalibOptions& opt, bool fix_intrinsics, Params* p, std::vector<WorkFrame>* frames,
           std::string* summary) {
  const bool square = opt.square_pixels && !fix_intrinsics;
  if (square) p->intr[1] = p->intr[0];
  ceres::Problem problem;
  ceres::LossFunction* loss = new ceres::HuberLoss(opt.huber_px);
  ceres::Problem::Options po;
  for (WorkFrame& f : *frames) {
    for (size_t i = 0; i < f.obj[0].size(); ++i)
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<DirectCost, 2, 4, 5, 6>(
                                   new DirectCost(f.px[0][i], f.obj[0][i], square)),
                               loss, p->intr, p->dist, f.pose);
    for (size_t i = 0; i < f.obj[1].size(); ++i)
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<MirrorCost, 2, 4, 5, 3, 1, 6>(
                                   new MirrorCost(f.px[1][i], f.obj[1][i], square)),
                               loss, p->intr, p->dist, p->n, &p->d, f.pose);
  }
  // One loss shared by all blocks: the Problem owns it and deletes it once.
  problem.SetManifold(p->n, new ceres::SphereManifold<3>());
  if (fix_intrinsics) {
    problem.SetParameterBlockConstant(p->intr);
    problem.SetParameterBlockConstant(p->dist);
  } else {
    std::vector<int> fixed;
    if (!opt.estimate_tangential) fixed.insert(fixed.end(), {2, 3});
    if (!opt.estimate_k3) fixed.push_back(4);
    if (!fixed.empty()) problem.SetManifold(p->dist, new ceres::SubsetManifold(5, fixed));
    std::vector<int> fixed_k;
    if (opt.square_pixels) fixed_k.push_back(1);
    if (opt.fix_principal_point) fixed_k.insert(fixed_k.end(), {2, 3});
    if (!fixed_k.empty()) problem.SetManifold(p->intr, new ceres::SubsetManifold(4, fixed_k));
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_SCHUR;
  so.max_num_iterations = opt.max_iterations;
  so.num_threads = opt.threads;
  so.function_tolerance = 1e-12;
  so.parameter_tolerance = 1e-12;
  so.gradient_tolerance = 1e-12;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary s;
  ceres::Solve(so, &problem, &s);
  if (summary) *summary = s.BriefReport();
  if (square) p->intr[1] = p->intr[0];
  for (WorkFrame& f : *frames) frame_rms(*p, &f);
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

std::string fmt(double x, int prec = 3) {
  std::ostringstream s;
  s.precision(prec);
  s << std::fixed << x;
  return s.str();
}

// Intrinsics start: homographies of the largest coplanar tag group seen directly per frame.
bool init_intrinsics(const std::vector<WorkFrame>& frames, const TargetLayout& layout,
                     cv::Size size, Params* p, std::string* note) {
  std::vector<TagPlane> planes = layout.planes();
  std::map<int, int> plane_of;
  for (size_t i = 0; i < planes.size(); ++i)
    for (int id : planes[i].ids) plane_of[id] = int(i);
  for (int min_tags : {2, 1}) {
    std::vector<std::vector<cv::Point3f>> obj;
    std::vector<std::vector<cv::Point2f>> img;
    for (const WorkFrame& f : frames) {
      std::map<int, int> count;
      for (int id : f.ids[0]) count[plane_of[id]]++;
      int best = -1, best_n = 0;
      for (auto [pl, c] : count)
        if (c > best_n) best = pl, best_n = c;
      if (best < 0 || best_n < min_tags) continue;
      Eigen::Matrix4d plane_from_target = planes[best].target_from_plane.inverse();
      std::vector<cv::Point3f> o;
      std::vector<cv::Point2f> q;
      for (size_t t = 0; t < f.ids[0].size(); ++t) {
        if (plane_of[f.ids[0][t]] != best) continue;
        for (int k = 0; k < 4; ++k) {
          const cv::Point3d& X = f.obj[0][4 * t + k];
          Eigen::Vector4d Xp = plane_from_target * Eigen::Vector4d(X.x, X.y, X.z, 1);
          o.emplace_back(float(Xp.x()), float(Xp.y()), 0.f);
          q.emplace_back(float(f.px[0][4 * t + k].x), float(f.px[0][4 * t + k].y));
        }
      }
      obj.push_back(o);
      img.push_back(q);
    }
    if (obj.size() < 3) continue;
    try {
      cv::Mat K, dist;
      std::vector<cv::Mat> rv, tv;
      double rms = cv::calibrateCamera(obj, img, size, K, dist, rv, tv,
                                       cv::CALIB_FIX_K3 | cv::CALIB_ZERO_TANGENT_DIST);
      if (!(K.at<double>(0, 0) > 0) || !std::isfinite(rms)) continue;
      p->intr[0] = K.at<double>(0, 0);
      p->intr[1] = K.at<double>(1, 1);
      p->intr[2] = K.at<double>(0, 2);
      p->intr[3] = K.at<double>(1, 2);
      for (int i = 0; i < 5; ++i) p->dist[i] = i < int(dist.total()) ? dist.at<double>(i) : 0;
      p->dist[2] = p->dist[3] = p->dist[4] = 0;
      *note = "intrinsics start from " + std::to_string(obj.size()) + " planar tag groups: fx " +
              fmt(p->intr[0], 1) + " fy " + fmt(p->intr[1], 1) + " rms " + fmt(rms) + " px";
      return true;
    } catch (const cv::Exception&) {
      continue;
    }
  }
  return false;
}

bool pnp(const std::vector<cv::Point3d>& obj, const std::vector<cv::Point2d>& px, const Params& p,
         Eigen::Matrix4d* pose) {
  if (obj.size() < 4) return false;
  cv::Matx33d K(p.intr[0], 0, p.intr[2], 0, p.intr[1], p.intr[3], 0, 0, 1);
  cv::Vec<double, 5> dist(p.dist);
  cv::Vec3d rvec, tvec;
  try {
    if (!cv::solvePnP(obj, px, K, dist, rvec, tvec, false, cv::SOLVEPNP_SQPNP)) return false;
    cv::solvePnPRefineLM(obj, px, K, dist, rvec, tvec);
  } catch (const cv::Exception&) {
    return false;
  }
  if (!(tvec[2] > 0)) return false;
  *pose = pose_from_rvec_tvec(rvec, tvec);
  return true;
}

void pose_to_params(const Eigen::Matrix4d& T, double* pose) {
  Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  const double* Rd = R.data();
  ceres::RotationMatrixToAngleAxis(ceres::ColumnMajorAdapter3x3(Rd), pose);
  for (int i = 0; i < 3; ++i) pose[3 + i] = T(i, 3);
}

Eigen::Matrix4d params_to_pose(const double* pose) {
  Eigen::Matrix3d R;
  ceres::AngleAxisToRotationMatrix(pose, ceres::ColumnMajorAdapter3x3(R.data()));
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = R;
  T.block<3, 1>(0, 3) = Eigen::Vector3d(pose[3], pose[4], pose[5]);
  return T;
}

double coverage(const std::vector<WorkFrame>& frames, int view, const capture::PixelRect& r) {
  std::set<int> cells;
  for (const WorkFrame& f : frames)
    for (const cv::Point2d& q : f.px[view]) {
      int cx = int(std::floor((q.x - r.x + 0.5) * 10 / r.w));
      int cy = int(std::floor((q.y - r.y + 0.5) * 10 / r.h));
      if (cx >= 0 && cx < 10 && cy >= 0 && cy < 10) cells.insert(cy * 10 + cx);
    }
  return cells.size() / 100.0;
}

}  // namespace

Status calibrate(const std::vector<FrameTags>& input, const TargetLayout& layout,
                 cv::Size image_size, const capture::SplitGeometry& split, const CalibOptions& opt,
                 CalibResult* result, const Rig* intrinsics, const Progress& progress) {
  auto say = [&](const std::string& m) {
    if (progress) progress(m);
  };
  std::string why;
  if (!opt.check(&why)) return Status::Error(EINVAL, "calibration options: " + why);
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
      f.ids[v].push_back(t.id);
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
    const int nd = int(f.ids[0].size()), nm = int(f.ids[1].size());
    if (nd < opt.min_tags_direct || nm < opt.min_tags_mirror) {
      res.rejected.push_back({f.index, "too few tags: " + std::to_string(nd) + " direct (need " +
                                           std::to_string(opt.min_tags_direct) + "), " +
                                           std::to_string(nm) + " mirror (need " +
                                           std::to_string(opt.min_tags_mirror) + ")"});
      continue;
    }
    frames.push_back(std::move(f));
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
  if (any_mirror == 0)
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
    return Status::Error(Status::kBadInput, "no frame shows enough tags in both views (" +
                                                res.rejected.front().why + " in frame " +
                                                std::to_string(res.rejected.front().index) + ")");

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
  say(std::to_string(frames.size()) + " of " + n_in + " frames have enough tags in both views");

  // 3. Intrinsics start.
  Params p{};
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
    for (const WorkFrame& f : frames) Rs.push_back(params_to_pose(f.pose).topLeftCorner<3, 3>());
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
  {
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
    return r;
  };
  res.start = to_rig(p);

  // 7. Joint refinement; drop frames with large residuals and refine again.
  for (int round = 0; round < 4; ++round) {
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
    const bool changed = kept.size() != frames.size();
    frames = std::move(kept);
    if (!changed) break;
    if (frames.size() < 2)
      return Status::Error(Status::kBadInput, "too few frames left after rejecting outliers");
  }

  // 8. Results.
  res.rig = to_rig(p);
  double sum[2] = {0, 0};
  int n[2] = {0, 0};
  for (const WorkFrame& f : frames) {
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
    for (int v = 0; v < 2; ++v) {
      res.corners_px[v].insert(res.corners_px[v].end(), f.px[v].begin(), f.px[v].end());
      sum[v] += f.rms[v] * f.rms[v] * f.obj[v].size();
      n[v] += int(f.obj[v].size());
    }
  }
  res.corners_direct = n[0];
  res.corners_mirror = n[1];
  res.rig.rms_direct_px = n[0] ? std::sqrt(sum[0] / n[0]) : 0;
  res.rig.rms_mirror_px = n[1] ? std::sqrt(sum[1] / n[1]) : 0;
  res.rig.rms_all_px = std::sqrt((sum[0] + sum[1]) / std::max(1, n[0] + n[1]));
  res.rig.frames_used = int(frames.size());
  std::time_t now = std::time(nullptr);
  char date[32];
  std::strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  res.rig.date = date;
  res.coverage_direct = coverage(frames, 0, split.direct);
  res.coverage_mirror = coverage(frames, 1, split.mirror);
  std::sort(res.rejected.begin(), res.rejected.end(),
            [](const Rejection& a, const Rejection& b) { return a.index < b.index; });

  // 9. Baseline on the same detections.
  if (opt.baseline) {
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
    res.baseline = run_baseline(bf, image_size, split, res.start);
    say(res.baseline.ok ? "baseline (stereoCalibrate): RMS " + fmt(res.baseline.rms_px) +
                              " px on " + std::to_string(res.baseline.frames) + " frames"
                        : "baseline failed: " + res.baseline.why);
  }
  *result = std::move(res);
  return Status::Ok();
}

}  // namespace mother::calib
