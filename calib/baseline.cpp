#include "calib/baseline.hpp"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <opencv2/calib3d.hpp>

#include "calib/camera_model.hpp"

namespace mother::calib {

Eigen::Matrix4d pose_from_rvec_tvec(const cv::Vec3d& rvec, const cv::Vec3d& tvec) {
  cv::Matx33d R;
  cv::Rodrigues(rvec, R);
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) T(r, c) = R(r, c);
    T(r, 3) = tvec[r];
  }
  return T;
}

cv::Point2d BaselineResult::to_view2(cv::Point2d full) const {
  return {double(mirror_roi.x + mirror_roi.w - 1) - full.x, full.y - mirror_roi.y};
}

bool BaselineResult::triangulate(cv::Point2d direct_px, cv::Point2d mirror_full_px,
                                 Eigen::Vector3d* x) const {
  std::vector<cv::Point2d> a{direct_px}, b{to_view2(mirror_full_px)}, na, nb;
  const cv::TermCriteria tc(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-14);
  cv::undistortPoints(a, na, K1, dist1, cv::noArray(), cv::noArray(), tc);
  cv::undistortPoints(b, nb, K2, dist2, cv::noArray(), cv::noArray(), tc);
  Eigen::Matrix<double, 3, 4> P1 = Eigen::Matrix<double, 3, 4>::Zero(), P2;
  P1.leftCols<3>().setIdentity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) P2(r, c) = R(r, c);
    P2(r, 3) = T[r];
  }
  Eigen::Matrix4d A;
  A.row(0) = na[0].x * P1.row(2) - P1.row(0);
  A.row(1) = na[0].y * P1.row(2) - P1.row(1);
  A.row(2) = nb[0].x * P2.row(2) - P2.row(0);
  A.row(3) = nb[0].y * P2.row(2) - P2.row(1);
  Eigen::JacobiSVD<Eigen::Matrix4d> svd(A, Eigen::ComputeFullV);
  Eigen::Vector4d X = svd.matrixV().col(3);
  if (std::abs(X(3)) < 1e-12) return false;
  *x = X.head<3>() / X(3);
  return x->allFinite();
}

namespace {

// Reprojection in camera 1 or camera 2 of a target corner, for the per-frame pose refinement.
struct StereoPoseCost {
  StereoPoseCost(cv::Point2d px, cv::Point3d X, const double* intr, const double* dist,
                 const cv::Matx33d* R, const cv::Vec3d* T)
      : u(px.x), v(px.y), X{X.x, X.y, X.z}, R(R), T(T) {
    for (int i = 0; i < 4; ++i) this->intr[i] = intr[i];
    for (int i = 0; i < 5; ++i) this->dist[i] = dist[i];
  }
  template <typename Tp>
  bool operator()(const Tp* pose, Tp* res) const {
    Tp Xt[3] = {Tp(X[0]), Tp(X[1]), Tp(X[2])}, xc[3], uv[2];
    ceres::AngleAxisRotatePoint(pose, Xt, xc);
    for (int i = 0; i < 3; ++i) xc[i] += pose[3 + i];
    if (R) {
      Tp x2[3];
      for (int r = 0; r < 3; ++r)
        x2[r] =
            Tp((*R)(r, 0)) * xc[0] + Tp((*R)(r, 1)) * xc[1] + Tp((*R)(r, 2)) * xc[2] + Tp((*T)[r]);
      for (int r = 0; r < 3; ++r) xc[r] = x2[r];
    }
    Tp in[4], di[5];
    for (int i = 0; i < 4; ++i) in[i] = Tp(intr[i]);
    for (int i = 0; i < 5; ++i) di[i] = Tp(dist[i]);
    project_pinhole(in, di, xc, uv);
    res[0] = uv[0] - Tp(u);
    res[1] = uv[1] - Tp(v);
    return true;
  }
  double u, v, X[3], intr[4], dist[5];
  const cv::Matx33d* R;
  const cv::Vec3d* T;
};

void intr_of(const cv::Matx33d& K, double* out) {
  out[0] = K(0, 0);
  out[1] = K(1, 1);
  out[2] = K(0, 2);
  out[3] = K(1, 2);
}

// A corner seen by camera 1 (direct) or camera 2 (x₂ = R x₁ + T), all parameters free.
struct TwoCameraCost {
  TwoCameraCost(cv::Point2d px, cv::Point3d X) : u(px.x), v(px.y), X{X.x, X.y, X.z} {}
  template <typename Tp>
  bool operator()(const Tp* intr, const Tp* dist, const Tp* pose, Tp* res) const {
    Tp Xt[3] = {Tp(X[0]), Tp(X[1]), Tp(X[2])}, xc[3], uv[2];
    ceres::AngleAxisRotatePoint(pose, Xt, xc);
    for (int i = 0; i < 3; ++i) xc[i] += pose[3 + i];
    project_pinhole(intr, dist, xc, uv);
    res[0] = uv[0] - Tp(u);
    res[1] = uv[1] - Tp(v);
    return true;
  }
  double u, v, X[3];
};
struct SecondCameraCost {
  SecondCameraCost(cv::Point2d px, cv::Point3d X) : u(px.x), v(px.y), X{X.x, X.y, X.z} {}
  template <typename Tp>
  bool operator()(const Tp* intr, const Tp* dist, const Tp* extr, const Tp* pose, Tp* res) const {
    Tp Xt[3] = {Tp(X[0]), Tp(X[1]), Tp(X[2])}, x1[3], x2[3], uv[2];
    ceres::AngleAxisRotatePoint(pose, Xt, x1);
    for (int i = 0; i < 3; ++i) x1[i] += pose[3 + i];
    ceres::AngleAxisRotatePoint(extr, x1, x2);
    for (int i = 0; i < 3; ++i) x2[i] += extr[3 + i];
    project_pinhole(intr, dist, x2, uv);
    res[0] = uv[0] - Tp(u);
    res[1] = uv[1] - Tp(v);
    return true;
  }
  double u, v, X[3];
};

Eigen::Matrix4d to_pose(const double* p) {
  Eigen::Matrix3d R;
  ceres::AngleAxisToRotationMatrix(p, ceres::ColumnMajorAdapter3x3(R.data()));
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = R;
  T.block<3, 1>(0, 3) = Eigen::Vector3d(p[3], p[4], p[5]);
  return T;
}
void from_pose(const Eigen::Matrix4d& T, double* p) {
  Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  const double* Rd = R.data();
  ceres::RotationMatrixToAngleAxis(ceres::ColumnMajorAdapter3x3(Rd), p);
  for (int i = 0; i < 3; ++i) p[3 + i] = T(i, 3);
}

}  // namespace

BaselineResult run_baseline(const std::vector<BaselineFrame>& all_frames, cv::Size image_size,
                            const capture::SplitGeometry& split, const Rig& start,
                            bool fix_intrinsics, const Rig* also_from) {
  // Two free cameras are calibrated on the frames each one sees, paired frame by frame: a frame
  // seen in one view only (a session calibrated with min_tags_mirror = 0) is left out, or
  // calibrateCamera would get an empty view and the whole baseline fail. With no frame in both
  // views the direct view's frames make the single-camera baseline below.
  std::vector<BaselineFrame> frames;
  for (const BaselineFrame& f : all_frames)
    if (!f.obj[0].empty() && !f.obj[1].empty()) frames.push_back(f);
  if (frames.empty())
    for (const BaselineFrame& f : all_frames)
      if (!f.obj[0].empty()) frames.push_back(f);
  BaselineResult b;
  b.mirror_roi = split.mirror;
  const double c2 = split.mirror.x + split.mirror.w - 1;
  // Per-camera data: all tags of each view.
  std::vector<std::vector<cv::Point3f>> o1, o2, os;
  std::vector<std::vector<cv::Point2f>> i1, i2, s1, s2;
  std::vector<int> stereo_index;
  for (const BaselineFrame& f : frames) {
    std::vector<cv::Point3f> a, c;
    std::vector<cv::Point2f> pa, pc;
    for (size_t i = 0; i < f.obj[0].size(); ++i) {
      a.emplace_back(f.obj[0][i]);
      pa.emplace_back(f.px[0][i]);
    }
    for (size_t i = 0; i < f.obj[1].size(); ++i) {
      c.emplace_back(f.obj[1][i]);
      cv::Point2d q = b.to_view2(f.px[1][i]);
      pc.emplace_back(float(q.x), float(q.y));
    }
    o1.push_back(a);
    i1.push_back(pa);
    o2.push_back(c);
    i2.push_back(pc);
    // Common tags, same corner order in both images.
    std::map<int, size_t> in_mirror;
    for (size_t t = 0; t < f.ids[1].size(); ++t) in_mirror[f.ids[1][t]] = t;
    std::vector<cv::Point3f> so;
    std::vector<cv::Point2f> sa, sc;
    for (size_t t = 0; t < f.ids[0].size(); ++t) {
      auto it = in_mirror.find(f.ids[0][t]);
      if (it == in_mirror.end()) continue;
      for (int k = 0; k < 4; ++k) {
        so.emplace_back(f.obj[0][4 * t + k]);
        sa.emplace_back(f.px[0][4 * t + k]);
        sc.push_back(pc[4 * it->second + k]);
      }
    }
    if (!so.empty()) {
      os.push_back(so);
      s1.push_back(sa);
      s2.push_back(sc);
      stereo_index.push_back(f.index);
    }
  }
  try {
    cv::Mat K1(start.K), D1(start.dist), K2 = K1.clone(), D2 = D1.clone();
    K2.at<double>(0, 2) = c2 - start.K(0, 2);
    K2.at<double>(1, 2) = start.K(1, 2) - split.mirror.y;
    D2.at<double>(3) = -D2.at<double>(3);
    // Known intrinsics: every intrinsic fixed, calibrateCamera then only fits the poses.
    const int flags =
        cv::CALIB_USE_INTRINSIC_GUESS | cv::CALIB_FIX_K3 |
        (fix_intrinsics ? cv::CALIB_FIX_FOCAL_LENGTH | cv::CALIB_FIX_PRINCIPAL_POINT |
                              cv::CALIB_FIX_K1 | cv::CALIB_FIX_K2 | cv::CALIB_FIX_TANGENT_DIST
                        : 0);
    std::vector<cv::Mat> rv1, tv1, rv2, tv2;
    cv::calibrateCamera(o1, i1, image_size, K1, D1, rv1, tv1, flags);
    bool any_mirror = false;
    for (const auto& v : o2) any_mirror = any_mirror || !v.empty();
    if (!any_mirror) {
      // An intrinsics-only session: the baseline is the plain single-camera calibration.
      b.method = "cv::calibrateCamera on the direct view (no mirror sightings)";
      b.frames = int(o1.size());
      b.K1 = cv::Matx33d(K1);
      for (int i = 0; i < 5; ++i) b.dist1[i] = D1.at<double>(i);
      double e = 0;
      size_t n = 0;
      for (size_t f = 0; f < o1.size(); ++f) {
        std::vector<cv::Point2f> q;
        cv::projectPoints(o1[f], rv1[f], tv1[f], K1, D1, q);
        for (size_t i = 0; i < q.size(); ++i) e += std::pow(cv::norm(q[i] - i1[f][i]), 2);
        n += q.size();
        b.frame_index.push_back(frames[f].index);
        b.camera_from_target.push_back(pose_from_rvec_tvec(cv::Vec3d(rv1[f]), cv::Vec3d(tv1[f])));
      }
      b.rms_px = b.rms_direct_px = std::sqrt(e / (2.0 * std::max<size_t>(1, n)));
      b.implied_normal = Eigen::Vector3d::Constant(std::nan(""));
      b.implied_distance_mm = std::nan("");
      b.ok = true;
      return b;
    }
    // imageSize only seeds and sanity-checks the principal point: the flipped camera's sits near
    // the split line, at the edge of its own view, so give it the whole frame.
    cv::calibrateCamera(o2, i2, image_size, K2, D2, rv2, tv2, flags);
    // stereoCalibrate's model and objective — both cameras' intrinsics, a free 6-DOF
    // camera2_from_camera1 and every frame's pose, plain least squares — over all corners of
    // both views (cv::stereoCalibrate itself takes only points seen by both cameras: the tags
    // seen in both views, none or a few frames' worth on the bite-plane target).
    // Its minimiser has local minima, so it runs from up to three starts and keeps the lowest:
    // calibrateCamera per view with the median of the per-frame relative poses
    // (stereoCalibrate's own start); cv::stereoCalibrate on the common tags when 3 frames have
    // some; and `also_from` written as two cameras.
    struct Start {
      const char* name = "";
      double in1[4], d1[5], in2[4], d2[5], extr[6];
      std::vector<std::array<double, 6>> poses;
    };
    std::vector<Start> starts;
    {
      Start st{"calibrateCamera per view", {}, {}, {}, {}, {}, {}};
      std::vector<double> rel[6];
      st.poses.resize(frames.size());
      for (size_t f = 0; f < frames.size(); ++f) {
        Eigen::Matrix4d A = pose_from_rvec_tvec(cv::Vec3d(rv1[f]), cv::Vec3d(tv1[f]));
        Eigen::Matrix4d B = pose_from_rvec_tvec(cv::Vec3d(rv2[f]), cv::Vec3d(tv2[f]));
        double r[6];
        from_pose(B * A.inverse(), r);
        for (int i = 0; i < 6; ++i) rel[i].push_back(r[i]);
        from_pose(A, st.poses[f].data());
      }
      for (int i = 0; i < 6; ++i) {
        std::nth_element(rel[i].begin(), rel[i].begin() + rel[i].size() / 2, rel[i].end());
        st.extr[i] = rel[i][rel[i].size() / 2];
      }
      intr_of(cv::Matx33d(K1), st.in1);
      intr_of(cv::Matx33d(K2), st.in2);
      for (int i = 0; i < 5; ++i) st.d1[i] = D1.at<double>(i), st.d2[i] = D2.at<double>(i);
      starts.push_back(st);
    }
    if (os.size() >= 3) {
      Start st = starts[0];
      st.name = "cv::stereoCalibrate on the tags seen in both views";
      cv::Mat k1 = K1.clone(), e1 = D1.clone(), k2 = K2.clone(), e2 = D2.clone(), R, T, E, F;
      try {  // a start only: if OpenCV refuses these few frames, the other starts remain
        cv::stereoCalibrate(os, s1, s2, k1, e1, k2, e2, image_size, R, T, E, F,
                            fix_intrinsics ? cv::CALIB_FIX_INTRINSIC : flags);
        intr_of(cv::Matx33d(k1), st.in1);
        intr_of(cv::Matx33d(k2), st.in2);
        for (int i = 0; i < 5; ++i) st.d1[i] = e1.at<double>(i), st.d2[i] = e2.at<double>(i);
        Eigen::Matrix4d X = Eigen::Matrix4d::Identity();
        for (int r = 0; r < 3; ++r) {
          for (int c = 0; c < 3; ++c) X(r, c) = R.at<double>(r, c);
          X(r, 3) = T.at<double>(r);
        }
        from_pose(X, st.extr);
        starts.push_back(st);
      } catch (const cv::Exception&) {
      }
    }
    if (also_from) {
      // Camera 2 is the flipped reflection: x₂ = F (I − 2nnᵀ) x₁ + F 2dn, F = diag(−1, 1, 1);
      // its K the flipped K and p2 negated (as K2's start above); poses by PnP, direct view.
      Start st{"our calibration", {}, {}, {}, {}, {}, {}};
      intr_of(also_from->K, st.in1);
      st.in2[0] = st.in1[0], st.in2[1] = st.in1[1];
      st.in2[2] = c2 - st.in1[2], st.in2[3] = st.in1[3] - split.mirror.y;
      for (int i = 0; i < 5; ++i) st.d1[i] = st.d2[i] = also_from->dist[i];
      st.d2[3] = -st.d2[3];
      const Eigen::Matrix4d flip = Eigen::Vector4d(-1, 1, 1, 1).asDiagonal();
      from_pose(flip * also_from->reflection(), st.extr);
      st.poses.resize(frames.size());
      bool all = true;
      for (size_t f = 0; f < frames.size() && all; ++f) {
        cv::Vec3d rvec, tvec;
        all = o1[f].size() >= 4 && cv::solvePnP(o1[f], i1[f], also_from->K, also_from->dist, rvec,
                                                tvec, false, cv::SOLVEPNP_SQPNP);
        if (all) from_pose(pose_from_rvec_tvec(rvec, tvec), st.poses[f].data());
      }
      if (all) starts.push_back(st);
    }
    double best_cost = std::numeric_limits<double>::infinity();
    Start best;
    for (Start& st : starts) {
      ceres::Problem problem;
      for (size_t f = 0; f < frames.size(); ++f) {
        for (size_t i = 0; i < o1[f].size(); ++i)
          problem.AddResidualBlock(new ceres::AutoDiffCostFunction<TwoCameraCost, 2, 4, 5, 6>(
                                       new TwoCameraCost(i1[f][i], o1[f][i])),
                                   nullptr, st.in1, st.d1, st.poses[f].data());
        for (size_t i = 0; i < o2[f].size(); ++i)
          problem.AddResidualBlock(new ceres::AutoDiffCostFunction<SecondCameraCost, 2, 4, 5, 6, 6>(
                                       new SecondCameraCost(i2[f][i], o2[f][i])),
                                   nullptr, st.in2, st.d2, st.extr, st.poses[f].data());
      }
      if (fix_intrinsics) {
        for (double* blk : {st.in1, st.d1, st.in2, st.d2}) problem.SetParameterBlockConstant(blk);
      } else {
        problem.SetManifold(st.d1, new ceres::SubsetManifold(5, {4}));
        problem.SetManifold(st.d2, new ceres::SubsetManifold(5, {4}));
      }
      ceres::Solver::Options so;
      so.linear_solver_type = ceres::DENSE_SCHUR;
      so.max_num_iterations = 200;
      so.function_tolerance = so.parameter_tolerance = so.gradient_tolerance = 1e-12;
      so.logging_type = ceres::SILENT;
      so.num_threads = 2;
      ceres::Solver::Summary sum;
      ceres::Solve(so, &problem, &sum);
      if (sum.final_cost < best_cost) best_cost = sum.final_cost, best = st;
    }
    if (!std::isfinite(best_cost)) {
      b.why = "the two-camera least squares diverged from every start";
      return b;
    }
    b.method = std::string(
                   "two free cameras: stereoCalibrate's objective over all corners, "
                   "least squares from ") +
               std::to_string(starts.size()) + " starts, the lowest from " + best.name;
    b.frames = int(frames.size());
    K1 = (cv::Mat_<double>(3, 3) << best.in1[0], 0, best.in1[2], 0, best.in1[1], best.in1[3], 0, 0,
          1);
    K2 = (cv::Mat_<double>(3, 3) << best.in2[0], 0, best.in2[2], 0, best.in2[1], best.in2[3], 0, 0,
          1);
    for (int i = 0; i < 5; ++i) D1.at<double>(i) = best.d1[i], D2.at<double>(i) = best.d2[i];
    Eigen::Matrix4d E = to_pose(best.extr);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) b.R(r, c) = E(r, c);
      b.T[r] = E(r, 3);
    }
    double e[2] = {0, 0};
    size_t n[2] = {0, 0};
    for (size_t f = 0; f < frames.size(); ++f)
      for (int v = 0; v < 2; ++v) {
        const auto& obj = v == 0 ? o1[f] : o2[f];
        const auto& img = v == 0 ? i1[f] : i2[f];
        for (size_t i = 0; i < obj.size(); ++i) {
          double r[2];
          if (v == 0)
            TwoCameraCost(img[i], obj[i])(best.in1, best.d1, best.poses[f].data(), r);
          else
            SecondCameraCost(img[i], obj[i])(best.in2, best.d2, best.extr, best.poses[f].data(), r);
          e[v] += r[0] * r[0] + r[1] * r[1];
          n[v] += 1;
        }
      }
    b.rms_direct_px = std::sqrt(e[0] / (2.0 * std::max<size_t>(1, n[0])));
    b.rms_mirror_px = std::sqrt(e[1] / (2.0 * std::max<size_t>(1, n[1])));
    b.rms_px = std::sqrt((e[0] + e[1]) / (2.0 * std::max<size_t>(1, n[0] + n[1])));
    b.K1 = cv::Matx33d(K1);
    b.K2 = cv::Matx33d(K2);
    for (int i = 0; i < 5; ++i) {
      b.dist1[i] = D1.at<double>(i);
      b.dist2[i] = D2.at<double>(i);
    }
  } catch (const cv::Exception& e) {
    b.why = std::string("OpenCV: ") + e.what();
    return b;
  }
  // Implied mirror: camera 2 = F·reflection with F = diag(−1, 1, 1), so F R ≈ I − 2nnᵀ, F T ≈ 2dn.
  Eigen::Matrix3d FR;
  Eigen::Vector3d FT;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) FR(r, c) = (r == 0 ? -1 : 1) * b.R(r, c);
    FT(r) = (r == 0 ? -1 : 1) * b.T[r];
  }
  Eigen::Matrix3d A = (Eigen::Matrix3d::Identity() - (FR + FR.transpose()) / 2) / 2;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(A);
  Eigen::Vector3d nn = es.eigenvectors().col(2).normalized();
  double dd = nn.dot(FT) / 2;
  if (dd < 0) nn = -nn, dd = -dd;
  b.implied_normal = nn;
  b.implied_distance_mm = dd;

  // Per-frame target pose with the baseline's two cameras (PnP on camera 1, then both views).
  double in1[4], in2[4];
  intr_of(b.K1, in1);
  intr_of(b.K2, in2);
  for (size_t f = 0; f < frames.size(); ++f) {
    cv::Vec3d rvec, tvec;
    if (o1[f].size() < 4) continue;
    try {
      if (!cv::solvePnP(o1[f], i1[f], b.K1, b.dist1, rvec, tvec, false, cv::SOLVEPNP_SQPNP))
        continue;
    } catch (const cv::Exception&) {
      continue;
    }
    double pose[6] = {rvec[0], rvec[1], rvec[2], tvec[0], tvec[1], tvec[2]};
    ceres::Problem problem;
    for (size_t i = 0; i < o1[f].size(); ++i)
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<StereoPoseCost, 2, 6>(
              new StereoPoseCost(i1[f][i], o1[f][i], in1, b.dist1.val, nullptr, nullptr)),
          nullptr, pose);
    for (size_t i = 0; i < o2[f].size(); ++i)
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<StereoPoseCost, 2, 6>(
              new StereoPoseCost(i2[f][i], o2[f][i], in2, b.dist2.val, &b.R, &b.T)),
          nullptr, pose);
    ceres::Solver::Options so;
    so.logging_type = ceres::SILENT;
    so.max_num_iterations = 50;
    ceres::Solver::Summary s;
    ceres::Solve(so, &problem, &s);
    Eigen::Matrix3d Rm;
    ceres::AngleAxisToRotationMatrix(pose, ceres::ColumnMajorAdapter3x3(Rm.data()));
    Eigen::Matrix4d Tm = Eigen::Matrix4d::Identity();
    Tm.topLeftCorner<3, 3>() = Rm;
    Tm.block<3, 1>(0, 3) = Eigen::Vector3d(pose[3], pose[4], pose[5]);
    b.frame_index.push_back(frames[f].index);
    b.camera_from_target.push_back(Tm);
  }
  b.ok = true;
  return b;
}

}  // namespace mother::calib
