#include "calib/rig.hpp"

#include <ceres/jet.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <opencv2/calib3d.hpp>
#include <stdexcept>
#include <utility>
#include <vector>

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

Rig Rig::make_monocular(cv::Size image_size, const cv::Matx33d& K, const cv::Vec<double, 5>& dist) {
  Rig r;
  r.image_size = image_size;
  r.K = K;
  r.dist = dist;
  r.monocular = true;
  r.split = capture::SplitGeometry::whole(image_size.width, image_size.height);
  return r;
}

Rig Rig::without_mirror() const {
  Rig r = make_monocular(image_size, K, dist);
  r.rms_direct_px = rms_direct_px;
  r.rms_all_px = rms_direct_px;  // the direct view's residual is all there is
  r.frames_used = frames_used;
  r.date = date;
  return r;
}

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
  if (monocular) return p;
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
  if (monocular) return t;  // one view: depth is not observable from two pixels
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
  const int W = image_size.width, H = image_size.height;
  if (W < 16 || H < 16 || W > 16384 || H > 16384)
    return bad("'image_width' x 'image_height' must be in 16..16384 (got " + std::to_string(W) +
               "x" + std::to_string(H) + ")");
  for (int i = 0; i < 9; ++i)
    if (!std::isfinite(K.val[i])) return bad("'K' must be finite numbers");
  if (K(1, 0) != 0 || K(2, 0) != 0 || K(2, 1) != 0 || K(2, 2) != 1)
    return bad("'K' must be [[fx, s, cx], [0, fy, cy], [0, 0, 1]]");
  // A focal length is a fraction of the width (a fisheye) up to a long telephoto; outside that
  // the file is damaged, and every projection would land far off the frame.
  for (double f : {K(0, 0), K(1, 1)})
    if (!(f >= kMinFocalPerWidth * W && f <= kMaxFocalPerWidth * W))
      return bad("'K' focal length " + std::to_string(f) + " px must be in " +
                 std::to_string(kMinFocalPerWidth * W) + ".." +
                 std::to_string(kMaxFocalPerWidth * W) + " for a " + std::to_string(W) +
                 " px wide image");
  if (!(K(0, 2) >= 0 && K(0, 2) <= W && K(1, 2) >= 0 && K(1, 2) <= H))
    return bad("'K' principal point (cx, cy) must lie inside the image");
  for (int i = 0; i < 5; ++i)
    if (!(std::abs(dist[i]) <= kMaxDistortion))
      return bad("'dist' must be 5 finite coefficients of magnitude <= " +
                 std::to_string(int(kMaxDistortion)) + " (entry " + std::to_string(i) + ")");
  if (monocular && intrinsics_only)
    return bad("'mirror: none' (a monocular rig) and 'intrinsics_only' exclude each other");
  if (!intrinsics_only && !monocular) {
    if (!(mirror_normal.allFinite() && std::abs(mirror_normal.norm() - 1) < 1e-3))
      return bad("'mirror_normal' must be a unit vector");
    if (!(mirror_distance_mm > 0 && mirror_distance_mm < 1e5))
      return bad("'mirror_distance_mm' must be in (0, 100000) mm");
  }
  for (double r : {rms_direct_px, rms_mirror_px, rms_all_px})
    if (!(r >= 0 && std::isfinite(r))) return bad("'rms_*_px' must be finite numbers >= 0");
  if (frames_used < 0) return bad("'frames_used' must be >= 0");
  if (monocular && split.mirror != capture::PixelRect{})
    return bad("'split_mirror' must be absent in a monocular rig ('mirror: none')");
  // In 64 bits: x + w of a damaged file may overflow an int.
  for (const auto& [rect, key] :
       {std::pair{&split.direct, "split_direct"}, std::pair{&split.mirror, "split_mirror"}}) {
    if (rect == &split.mirror && monocular) continue;
    if (!(rect->x >= 0 && rect->y >= 0 && rect->w > 0 && rect->h > 0 &&
          int64_t(rect->x) + rect->w <= W && int64_t(rect->y) + rect->h <= H))
      return bad(std::string("'") + key +
                 "' [x, y, w, h] must be a non-empty rectangle inside the " + std::to_string(W) +
                 "x" + std::to_string(H) + " image");
  }
  std::string w;
  if (!split.check(W, H, &w)) return bad(w);
  return true;
}

base::Status Rig::save(const std::string& path) const {
  try {
    cv::FileStorage fs(path, cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
    if (!fs.isOpened()) return base::Status::Errno(EACCES, path + ": cannot write");
    fs << "image_width" << image_size.width << "image_height" << image_size.height;
    fs << "K" << cv::Mat(K) << "dist" << cv::Mat(dist).reshape(1, 1);
    auto rect = [](const capture::PixelRect& r) { return std::vector<int>{r.x, r.y, r.w, r.h}; };
    if (monocular) {  // no mirror keys at all: nothing stale for a reader to trust
      fs << "split_direct" << rect(split.direct) << "mirror"
         << "none";
      fs << "rms_direct_px" << rms_direct_px << "rms_all_px" << rms_all_px;
      fs << "frames_used" << frames_used << "date" << date;
      return base::Status::Ok();
    }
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
    return base::Status::Error(EIO, path + ": " + e.what());
  }
  return base::Status::Ok();
}

namespace {

constexpr size_t kMaxRigFileBytes = 1 << 20;  // a rig.yaml is ~1 KB
constexpr int kMaxRigNesting = 4;             // [ ] inside a matrix's data at most

// Reads one key; a value OpenCV cannot convert (a matrix with missing data, a string for a
// number) throws inside FileStorage: the user gets the key and what was expected instead of
// OpenCV's assertion text.
template <typename T>
void read_key(const cv::FileStorage& fs, const char* key, const char* expected, T* out) {
  // An opencv-matrix node's sizes are checked before OpenCV allocates them: a damaged "rows"
  // once asked for 48 GB (found by fuzz/fuzz_rig).
  const cv::FileNode n = fs[key];
  if (n.isMap()) {
    const cv::FileNode rows = n["rows"], cols = n["cols"], data = n["data"];
    if (!rows.isInt() || !cols.isInt() || int(rows) < 1 || int(rows) > 16 || int(cols) < 1 ||
        int(cols) > 16 || !data.isSeq() || data.size() != size_t(int(rows) * int(cols)))
      throw std::runtime_error(std::string("'") + key + "' must be " + expected);
  }
  try {
    n >> *out;
  } catch (const cv::Exception&) {
    throw std::runtime_error(std::string("'") + key + "' must be " + expected);
  }
}

// OpenCV 4.6 puts a parse error's text, "PATH(LINE): what", in the exception's `func` (and the
// parser's function name in `err`): "line LINE: what" without the library's decoration.
std::string parse_error(const cv::Exception& e, const std::string& path) {
  const std::string& f = e.func;
  const size_t close = f.find("): ", path.size());
  if (f.rfind(path + "(", 0) != 0 || close == std::string::npos) return "syntax error";
  return "line " + f.substr(path.size() + 1, close - path.size() - 1) + ": " + f.substr(close + 3);
}

}  // namespace

base::Status Rig::load(const std::string& path, Rig* rig, bool allow_intrinsics_only,
                       bool allow_monocular) {
  using base::Status;
  auto refuse = [&](const std::string& m) {
    return Status::Error(Status::kBadInput, path + ": " + m);
  };
  // OpenCV's parser takes minutes over deeply nested brackets and allocates what any size says
  // (both found by fuzz/fuzz_rig): a rig file is small and flat, so look before it parses.
  {
    std::ifstream in(path, std::ios::binary);
    if (!in) return Status::Errno(ENOENT, path + ": cannot open");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (text.size() > kMaxRigFileBytes)
      return refuse("too large for a rig file (" + std::to_string(text.size()) + " bytes)");
    int depth = 0, line = 1;
    for (char c : text) {
      if (c == '\n') ++line;
      if (c == '\0') return refuse("line " + std::to_string(line) + ": a NUL byte (not text)");
      if (c == '[' || c == '{') ++depth;
      if (c == ']' || c == '}') --depth;
      if (depth > kMaxRigNesting)
        return refuse("line " + std::to_string(line) + ": brackets nested too deep");
    }
    // ... and it hangs on some syntax errors (an unclosed bracket: fuzz/fuzz_rig): yaml-cpp
    // checks the syntax first (OpenCV's "%YAML:1.0" header line commented out, lines kept).
    if (text.rfind("%YAML:", 0) == 0) text.insert(0, "#");
    try {
      (void)YAML::Load(text);
    } catch (const YAML::Exception& e) {
      return refuse("not a readable OpenCV YAML file (line " + std::to_string(e.mark.line + 1) +
                    ": " + e.msg + ")");
    }
  }
  Rig r;
  try {
    cv::FileStorage fs;
    try {
      fs.open(path, cv::FileStorage::READ);
    } catch (const cv::Exception& e) {
      return refuse("not a readable OpenCV YAML file (" + parse_error(e, path) + ")");
    } catch (const std::exception&) {  // OpenCV's parser throws length_error on some damage
      return refuse("not a readable OpenCV YAML file (syntax error)");
    }
    if (!fs.isOpened()) return refuse("cannot open as a rig file");
    // `mirror: none`: a monocular rig (no mirror keys); absent: the two-view rig of before.
    if (!fs["mirror"].empty()) {
      if (!fs["mirror"].isString() || std::string(fs["mirror"]) != "none")
        return refuse("'mirror' must be 'none' (a camera without a mirror) or absent");
      r.monocular = true;
      for (const char* k : {"split_mirror", "split_flip_mirror", "mirror_normal",
                            "mirror_distance_mm", "rms_mirror_px", "intrinsics_only"})
        if (!fs[k].empty())
          return refuse(std::string("'mirror: none' (no mirror) contradicts '") + k + "'");
    }
    std::vector<const char*> required{"image_width", "image_height", "K", "dist", "split_direct"};
    std::vector<const char*> numbers{"image_width", "image_height"};
    if (!r.monocular) {
      required.insert(required.end(), {"split_mirror", "mirror_normal", "mirror_distance_mm"});
      numbers.push_back("mirror_distance_mm");
    }
    for (const char* k : required)
      if (fs[k].empty()) return refuse(std::string("missing '") + k + "' (not a rig file?)");
    for (const char* k : numbers)
      if (!fs[k].isReal() && !fs[k].isInt())
        return refuse(std::string("'") + k + "' must be a number");
    read_key(fs, "image_width", "an integer", &r.image_size.width);
    read_key(fs, "image_height", "an integer", &r.image_size.height);
    cv::Mat K, dist;
    read_key(fs, "K", "3×3 (rows: 3, cols: 3, data: 9 numbers)", &K);
    if (fs["dist"].isSeq()) {  // a hand-written [k1, k2, p1, p2, k3]
      std::vector<double> d;
      read_key(fs, "dist", "a list of 5 numbers", &d);
      dist = cv::Mat(d, true);
    } else {
      read_key(fs, "dist", "an opencv-matrix of 5 numbers", &dist);
    }
    if (K.rows != 3 || K.cols != 3 || K.channels() != 1)
      return refuse("'K' must be 3×3 (got " + std::to_string(K.rows) + "×" +
                    std::to_string(K.cols) + ")");
    if (dist.total() * dist.channels() != 5)
      return refuse("'dist' must have 5 coefficients (got " +
                    std::to_string(dist.total() * dist.channels()) + ")");
    K.convertTo(K, CV_64F);
    dist.convertTo(dist, CV_64F);
    r.K = cv::Matx33d(K);
    for (int i = 0; i < 5; ++i) r.dist[i] = dist.at<double>(int(i));
    std::vector<int> a, b;
    read_key(fs, "split_direct", "[x, y, w, h]", &a);
    if (a.size() != 4) return refuse("'split_direct' must be [x, y, w, h]");
    r.split.direct = {a[0], a[1], a[2], a[3]};
    if (!r.monocular) {
      read_key(fs, "split_mirror", "[x, y, w, h]", &b);
      if (b.size() != 4) return refuse("'split_mirror' must be [x, y, w, h]");
      r.split.mirror = {b[0], b[1], b[2], b[3]};
      if (!fs["split_flip_mirror"].empty()) r.split.flip_mirror = int(fs["split_flip_mirror"]) != 0;
      std::vector<double> n;
      read_key(fs, "mirror_normal", "[nx, ny, nz]", &n);
      if (n.size() != 3) return refuse("'mirror_normal' needs 3 values");
      r.mirror_normal = Eigen::Vector3d(n[0], n[1], n[2]);
      read_key(fs, "mirror_distance_mm", "a number", &r.mirror_distance_mm);
    }
    if (!fs["rms_direct_px"].empty()) read_key(fs, "rms_direct_px", "a number", &r.rms_direct_px);
    if (!fs["rms_mirror_px"].empty()) read_key(fs, "rms_mirror_px", "a number", &r.rms_mirror_px);
    if (!fs["rms_all_px"].empty()) read_key(fs, "rms_all_px", "a number", &r.rms_all_px);
    if (!fs["frames_used"].empty()) read_key(fs, "frames_used", "an integer", &r.frames_used);
    if (!fs["date"].empty()) read_key(fs, "date", "a string", &r.date);
    if (!fs["intrinsics_only"].empty()) r.intrinsics_only = int(fs["intrinsics_only"]) != 0;
  } catch (const cv::Exception& e) {
    return refuse("not a valid rig file (" + parse_error(e, path) + ")");
  } catch (const std::runtime_error& e) {
    return refuse(e.what());
  } catch (const std::exception& e) {
    return refuse(std::string("not a valid rig file (") + e.what() + ")");
  }
  if (r.intrinsics_only && !allow_intrinsics_only)
    return refuse(
        "holds intrinsics only (a grid session, calibrate --intrinsics-only), no mirror: "
        "calibrate the rig with `mother calibrate REC --layout L --intrinsics " +
        path + "`, or track without a mirror (`mother track --no-mirror`)");
  std::string why;
  if (!r.check(&why)) return refuse(why);
  if (r.monocular && !allow_monocular)
    return refuse(
        "a camera without a mirror ('mirror: none'): this step needs the mirror's two views "
        "(a two-view rig from `mother calibrate`); only `mother track` takes a monocular rig");
  // Saved to 16 digits, a hand-edited file to fewer: unit again to the last bit.
  if (!r.intrinsics_only && !r.monocular) r.mirror_normal.normalize();
  *rig = r;
  return base::Status::Ok();
}

}  // namespace mother::calib
