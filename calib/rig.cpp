#include "calib/rig.hpp"

#include <ceres/jet.h>

#include <Eigen/Dense>
#include <cmath>
#include <opencv2/calib3d.hpp>

#include "calib/camera_model.hpp"

namespace mother::calib {

namespace {

void intr_of(const cv::Matx33d& K, double out[4]) {
  out[0] = K(0, 0);
  out[1] = K(1, 1);
  out[2] = K(0, 2);
  out[3] = K(1, 2);
}

}  // namespace

Eigen::Vector3d Rig::reflect(const Eigen::Vector3d& x) const {
  Eigen::Vector3d out;
  reflect_point(mirror_normal.data(), mirror_distance_mm, x.data(), out.data());
  return out;
}

Eigen::Matrix4d Rig::reflection() const {
  Eigen::Matrix4d D = Eigen::Matrix4d::Identity();
  D.topLeftCorner<3, 3>() -= 2 * mirror_normal * mirror_normal.transpose();
  D.topRightCorner<3, 1>() = 2 * mirror_distance_mm * mirror_normal;
  return D;
}

Rig::Projection Rig::project(const Eigen::Vector3d& x) const {
  Projection p;
  double intr[4], uv[2];
  intr_of(K, intr);
  if (x.z() > 1e-6) {
    project_pinhole(intr, dist.val, x.data(), uv);
    p.direct = {uv[0], uv[1]};
    p.direct_valid = split.direct.contains(uv[0], uv[1]);
  }
  Eigen::Vector3d xr = reflect(x);
  if (xr.z() > 1e-6 && mirror_normal.dot(x) < mirror_distance_mm) {
    project_pinhole(intr, dist.val, xr.data(), uv);
    p.mirror = {uv[0], uv[1]};
    p.mirror_valid = split.mirror.contains(uv[0], uv[1]);
  }
  return p;
}

cv::Point2d Rig::undistort(cv::Point2d px) const {
  std::vector<cv::Point2d> in{px}, out;
  cv::undistortPoints(in, out, K, dist, cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-14));
  return out[0];
}

Rig::Triangulation Rig::triangulate(cv::Point2d direct_px, cv::Point2d mirror_px) const {
  Triangulation t;
  const cv::Point2d a = undistort(direct_px), b = undistort(mirror_px);
  // Linear start: rows of x × (P X) = 0 for both cameras (normalised coordinates, so K drops).
  Eigen::Matrix<double, 3, 4> P = Eigen::Matrix<double, 3, 4>::Zero();
  P.leftCols<3>().setIdentity();
  const Eigen::Matrix<double, 3, 4> Pm = P * reflection();
  Eigen::Matrix4d A;
  A.row(0) = a.x * P.row(2) - P.row(0);
  A.row(1) = a.y * P.row(2) - P.row(1);
  A.row(2) = b.x * Pm.row(2) - Pm.row(0);
  A.row(3) = b.y * Pm.row(2) - Pm.row(1);
  Eigen::JacobiSVD<Eigen::Matrix4d> svd(A, Eigen::ComputeFullV);
  Eigen::Vector4d X = svd.matrixV().col(3);
  if (std::abs(X(3)) < 1e-12) return t;
  Eigen::Vector3d x = X.head<3>() / X(3);
  if (!(x.z() > 1e-6) || !(reflect(x).z() > 1e-6)) return t;

  // Gauss–Newton on the 4 pixel residuals; Jacobians by forward-mode autodiff.
  using J = ceres::Jet<double, 3>;
  J intr[4], dst[5], n[3], d(mirror_distance_mm);
  double ii[4];
  intr_of(K, ii);
  for (int i = 0; i < 4; ++i) intr[i] = J(ii[i]);
  for (int i = 0; i < 5; ++i) dst[i] = J(dist[i]);
  for (int i = 0; i < 3; ++i) n[i] = J(mirror_normal[i]);
  const double obs[4] = {direct_px.x, direct_px.y, mirror_px.x, mirror_px.y};
  auto evaluate = [&](const Eigen::Vector3d& p, Eigen::Vector4d* r,
                      Eigen::Matrix<double, 4, 3>* jac) {
    J xp[3] = {J(p[0], 0), J(p[1], 1), J(p[2], 2)}, xr[3], uv[4];
    project_pinhole(intr, dst, xp, uv);
    reflect_point(n, d, xp, xr);
    project_pinhole(intr, dst, xr, uv + 2);
    for (int i = 0; i < 4; ++i) {
      (*r)[i] = uv[i].a - obs[i];
      if (jac) jac->row(i) = uv[i].v.transpose();
    }
  };
  Eigen::Vector4d r;
  Eigen::Matrix<double, 4, 3> jac;
  for (int it = 0; it < 8; ++it) {
    evaluate(x, &r, &jac);
    Eigen::Vector3d step = (jac.transpose() * jac).ldlt().solve(-jac.transpose() * r);
    if (!step.allFinite()) break;
    x += step;
    if (step.norm() < 1e-9) break;
  }
  evaluate(x, &r, nullptr);
  t.x_in_camera = x;
  t.residual_px = std::sqrt(r.squaredNorm() / 4);
  t.ok = x.allFinite() && x.z() > 1e-6;
  return t;
}

bool Rig::check(std::string* why) const {
  auto bad = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (image_size.width < 16 || image_size.height < 16) return bad("rig: image size too small");
  if (!(K(0, 0) > 0 && K(1, 1) > 0)) return bad("rig: focal lengths must be positive");
  if (!intrinsics_only && !(std::abs(mirror_normal.norm() - 1) < 1e-6))
    return bad("rig: mirror normal is not unit");
  if (!intrinsics_only && !(mirror_distance_mm > 0)) return bad("rig: mirror distance must be > 0");
  std::string w;
  if (!split.check(image_size.width, image_size.height, &w)) return bad("rig: " + w);
  return true;
}

capture::Status Rig::save(const std::string& path) const {
  try {
    cv::FileStorage fs(path, cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
    if (!fs.isOpened()) return capture::Status::Errno(EACCES, path + ": cannot write");
    fs << "image_width" << image_size.width << "image_height" << image_size.height;
    fs << "K" << cv::Mat(K) << "dist" << cv::Mat(dist).reshape(1, 1);
    auto rect = [](const capture::PixelRect& r) { return std::vector<int>{r.x, r.y, r.w, r.h}; };
    fs << "split_direct" << rect(split.direct) << "split_mirror" << rect(split.mirror);
    fs << "split_flip_mirror" << int(split.flip_mirror);
    fs << "mirror_normal"
       << std::vector<double>{mirror_normal.x(), mirror_normal.y(), mirror_normal.z()};
    fs << "mirror_distance_mm" << mirror_distance_mm;
    fs << "rms_direct_px" << rms_direct_px << "rms_mirror_px" << rms_mirror_px << "rms_all_px"
       << rms_all_px;
    fs << "frames_used" << frames_used << "date" << date;
    fs << "intrinsics_only" << int(intrinsics_only);
  } catch (const cv::Exception& e) {
    return capture::Status::Error(EIO, path + ": " + e.what());
  }
  return capture::Status::Ok();
}

capture::Status Rig::load(const std::string& path, Rig* rig, bool allow_intrinsics_only) {
  Rig r;
  try {
    cv::FileStorage fs(path, cv::FileStorage::READ);
    if (!fs.isOpened())
      return capture::Status::Error(capture::Status::kBadInput,
                                    path + ": cannot open as a rig file");
    auto need = [&](const char* key) { return !fs[key].empty(); };
    for (const char* k : {"image_width", "image_height", "K", "dist", "split_direct",
                          "split_mirror", "mirror_normal", "mirror_distance_mm"})
      if (!need(k))
        return capture::Status::Error(capture::Status::kBadInput,
                                      path + ": missing '" + k + "' (not a rig file?)");
    fs["image_width"] >> r.image_size.width;
    fs["image_height"] >> r.image_size.height;
    cv::Mat K, dist;
    fs["K"] >> K;
    fs["dist"] >> dist;
    if (K.rows != 3 || K.cols != 3 || dist.total() != 5)
      return capture::Status::Error(capture::Status::kBadInput,
                                    path + ": K must be 3x3 and dist must have 5 coefficients");
    K.convertTo(K, CV_64F);
    dist.convertTo(dist, CV_64F);
    r.K = cv::Matx33d(K);
    for (int i = 0; i < 5; ++i) r.dist[i] = dist.at<double>(int(i));
    std::vector<int> a, b;
    fs["split_direct"] >> a;
    fs["split_mirror"] >> b;
    if (a.size() != 4 || b.size() != 4)
      return capture::Status::Error(capture::Status::kBadInput,
                                    path + ": split rectangles must be [x, y, w, h]");
    r.split.direct = {a[0], a[1], a[2], a[3]};
    r.split.mirror = {b[0], b[1], b[2], b[3]};
    if (!fs["split_flip_mirror"].empty()) r.split.flip_mirror = int(fs["split_flip_mirror"]) != 0;
    std::vector<double> n;
    fs["mirror_normal"] >> n;
    if (n.size() != 3)
      return capture::Status::Error(capture::Status::kBadInput,
                                    path + ": mirror_normal needs 3 values");
    r.mirror_normal = Eigen::Vector3d(n[0], n[1], n[2]);
    fs["mirror_distance_mm"] >> r.mirror_distance_mm;
    if (!fs["rms_direct_px"].empty()) fs["rms_direct_px"] >> r.rms_direct_px;
    if (!fs["rms_mirror_px"].empty()) fs["rms_mirror_px"] >> r.rms_mirror_px;
    if (!fs["rms_all_px"].empty()) fs["rms_all_px"] >> r.rms_all_px;
    if (!fs["frames_used"].empty()) fs["frames_used"] >> r.frames_used;
    if (!fs["date"].empty()) fs["date"] >> r.date;
    if (!fs["intrinsics_only"].empty()) r.intrinsics_only = int(fs["intrinsics_only"]) != 0;
  } catch (const cv::Exception& e) {
    return capture::Status::Error(capture::Status::kBadInput, path + ": " + e.what());
  }
  if (r.intrinsics_only && !allow_intrinsics_only)
    return capture::Status::Error(
        capture::Status::kBadInput,
        path +
            ": holds intrinsics only (a grid session, calibrate --intrinsics-only), no mirror: "
            "calibrate the rig with `mother calibrate REC --layout L --intrinsics " +
            path + "`");
  if (r.mirror_normal.norm() > 0) r.mirror_normal.normalize();
  std::string why;
  if (!r.check(&why)) return capture::Status::Error(capture::Status::kBadInput, path + ": " + why);
  *rig = r;
  return capture::Status::Ok();
}

}  // namespace mother::calib
