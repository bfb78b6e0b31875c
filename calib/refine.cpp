#include "calib/refine.hpp"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/calib3d.hpp>
#include <set>
#include <sstream>

#include "calib/camera_model.hpp"

namespace mother::calib::detail {

namespace {

struct DirectCost {
  DirectCost(cv::Point2d px, cv::Point3d X, bool square, double w,
             cv::Point2d m)  // square: fy := fx; m: corner_bias_direction
      : u(px.x), v(px.y), X{X.x, X.y, X.z}, sq(square), w(w), m{m.x, m.y} {}
  template <typename T>
  bool operator()(const T* intr_in, const T* dist, const T* pose, const T* bias, T* res) const {
    const T intr[4] = {intr_in[0], sq ? intr_in[0] : intr_in[1], intr_in[2], intr_in[3]};
    T Xt[3] = {T(X[0]), T(X[1]), T(X[2])}, xc[3], uv[2];
    ceres::AngleAxisRotatePoint(pose, Xt, xc);
    for (int i = 0; i < 3; ++i) xc[i] += pose[3 + i];
    project_pinhole(intr, dist, xc, uv);
    res[0] = (uv[0] + bias[0] * m[0] - T(u)) * w;
    res[1] = (uv[1] + bias[0] * m[1] - T(v)) * w;
    return true;
  }
  double u, v, X[3];
  bool sq;
  double w;     // 1 / relative corner σ of its tag (tag_weight)
  double m[2];  // the corner's shift per px of edge bias
};

struct MirrorCost {
  MirrorCost(cv::Point2d px, cv::Point3d X, bool square, double w, cv::Point2d m)
      : u(px.x), v(px.y), X{X.x, X.y, X.z}, sq(square), w(w), m{m.x, m.y} {}
  template <typename T>
  bool operator()(const T* intr_in, const T* dist, const T* n, const T* d, const T* pose,
                  const T* bias, T* res) const {
    const T intr[4] = {intr_in[0], sq ? intr_in[0] : intr_in[1], intr_in[2], intr_in[3]};
    T Xt[3] = {T(X[0]), T(X[1]), T(X[2])}, xc[3], xr[3], uv[2];
    ceres::AngleAxisRotatePoint(pose, Xt, xc);
    for (int i = 0; i < 3; ++i) xc[i] += pose[3 + i];
    reflect_point(n, d[0], xc, xr);
    project_pinhole(intr, dist, xr, uv);
    res[0] = (uv[0] + bias[0] * m[0] - T(u)) * w;
    res[1] = (uv[1] + bias[0] * m[1] - T(v)) * w;
    return true;
  }
  double u, v, X[3];
  bool sq;
  double w;     // 1 / relative corner σ of its tag (tag_weight)
  double m[2];  // the corner's shift per px of edge bias
};

}  // namespace

double tag_weight(const CalibOptions& opt, const cv::Point2d* c) {
  if (!(opt.full_weight_side_px > 0)) return 1;
  double side = 1e9;
  for (int k = 0; k < 4; ++k) side = std::min(side, cv::norm(c[(k + 1) % 4] - c[k]));
  const double r = side / opt.full_weight_side_px;
  return r >= 1 ? 1 : r * r;
}

double blur_weight(double width, double sharp_width, double scale) {
  if (!(scale > 0) || !(width > 0)) return 1;
  const double r = std::max(0.0, width - sharp_width) / scale;
  return 1 / (1 + r * r);
}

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

cv::Point2d corner_bias_direction(const cv::Point2d* c, int k) {
  const cv::Point2d centre = (c[0] + c[1] + c[2] + c[3]) / 4;
  auto outward = [&](int a, int b) {  // unit normal of side a→b, away from the centre
    const cv::Point2d t = c[b] - c[a];
    cv::Point2d nrm(t.y, -t.x);
    nrm /= std::max(1e-9, cv::norm(nrm));
    return nrm.dot(c[a] - centre) < 0 ? -nrm : nrm;
  };
  const cv::Point2d na = outward((k + 3) % 4, k), nb = outward(k, (k + 1) % 4);
  const double det = na.x * nb.y - na.y * nb.x;  // m·na = m·nb = 1
  if (std::abs(det) < 1e-6) return na;
  return {(nb.y - na.y) / det, (na.x - nb.x) / det};
}

cv::Point2d predict_corner(const Params& p, const WorkFrame& f, int view, size_t i) {
  const double b = bias_of(p, f, view, i / 4);
  return reproject(p, f.pose, f.obj[view][i], view == 1) +
         b * corner_bias_direction(&f.px[view][i / 4 * 4], int(i % 4));
}

void frame_rms(const Params& p, WorkFrame* f) {
  double sum[2] = {0, 0};
  for (int v = 0; v < 2; ++v) {
    for (size_t i = 0; i < f->obj[v].size(); ++i) {
      cv::Point2d e = predict_corner(p, *f, v, i) - f->px[v][i];
      sum[v] += e.dot(e);
    }
    f->rms[v] = f->obj[v].empty() ? 0 : std::sqrt(sum[v] / (2.0 * f->obj[v].size()));
  }
  size_t n = f->obj[0].size() + f->obj[1].size();
  f->rms_all = n ? std::sqrt((sum[0] + sum[1]) / (2.0 * n)) : 0;
}

namespace {

// The joint problem's residual blocks and manifolds (shared by solve and estimate_uncertainty).
// `loss` may be null (plain least squares); the Problem owns it.
void build_problem(const CalibOptions& opt, bool fix_intrinsics, ceres::LossFunction* loss,
                   Params* p, std::vector<WorkFrame>* frames, ceres::Problem* problem) {
  const bool square = opt.square_pixels && !fix_intrinsics;
  for (WorkFrame& f : *frames) {
    for (size_t i = 0; i < f.obj[0].size(); ++i) {
      const cv::Point2d* q = &f.px[0][i / 4 * 4];
      problem->AddResidualBlock(
          new ceres::AutoDiffCostFunction<DirectCost, 2, 4, 5, 6, 1>(
              new DirectCost(f.px[0][i], f.obj[0][i], square,
                             tag_weight(opt, q) * blur_weight(f.width[0][i / 4],
                                                              p->sharp_width[f.reflected ? 1 : 0],
                                                              opt.blur_weight_px),
                             corner_bias_direction(q, int(i % 4)))),
          loss, p->intr, p->dist, f.pose, bias_of(p, f, 0, i / 4));
    }
    for (size_t i = 0; i < f.obj[1].size(); ++i) {
      const cv::Point2d* q = &f.px[1][i / 4 * 4];
      problem->AddResidualBlock(
          new ceres::AutoDiffCostFunction<MirrorCost, 2, 4, 5, 3, 1, 6, 1>(new MirrorCost(
              f.px[1][i], f.obj[1][i], square,
              tag_weight(opt, q) *
                  blur_weight(f.width[1][i / 4], p->sharp_width[1], opt.blur_weight_px),
              corner_bias_direction(q, int(i % 4)))),
          loss, p->intr, p->dist, p->n, &p->d, f.pose, bias_of(p, f, 1, i / 4));
    }
  }
  if (problem->HasParameterBlock(p->n)) problem->SetManifold(p->n, new ceres::SphereManifold<3>());
  // The edge biases (Params::bias) are fitted with everything else, unless turned off.
  for (double* b : {&p->bias[0][0], &p->bias[0][1], &p->bias[1][0], &p->bias[1][1]})
    if (problem->HasParameterBlock(b) && !opt.fit_edge_bias) problem->SetParameterBlockConstant(b);
  if (fix_intrinsics) {
    problem->SetParameterBlockConstant(p->intr);
    problem->SetParameterBlockConstant(p->dist);
  } else {
    std::vector<int> fixed;
    if (!opt.estimate_tangential) fixed.insert(fixed.end(), {2, 3});
    if (!opt.estimate_k3) fixed.push_back(4);
    if (!fixed.empty()) problem->SetManifold(p->dist, new ceres::SubsetManifold(5, fixed));
    std::vector<int> fixed_k;
    if (opt.square_pixels) fixed_k.push_back(1);
    if (opt.fix_principal_point) fixed_k.insert(fixed_k.end(), {2, 3});
    if (!fixed_k.empty()) problem->SetManifold(p->intr, new ceres::SubsetManifold(4, fixed_k));
  }
}

}  // namespace

void solve(const CalibOptions& opt, bool fix_intrinsics, Params* p, std::vector<WorkFrame>* frames,
           std::string* summary) {
  const bool square = opt.square_pixels && !fix_intrinsics;
  if (square) p->intr[1] = p->intr[0];
  ceres::Problem problem;
  // One loss shared by all blocks: the Problem owns it and deletes it once.
  build_problem(opt, fix_intrinsics, new ceres::HuberLoss(opt.huber_px), p, frames, &problem);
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

bool estimate_uncertainty(const CalibOptions& opt, bool fix_intrinsics, Params p,
                          std::vector<WorkFrame> frames, Uncertainty* u) {
  *u = Uncertainty{};
  ceres::Problem problem;
  build_problem(opt, fix_intrinsics, nullptr, &p, &frames, &problem);
  // σ̂² from the weighted residuals at the solution, over the degrees of freedom left.
  double cost = 0;
  problem.Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, nullptr, nullptr);
  const int m = problem.NumResiduals();
  int k = 0;  // free unknowns: tangent sizes (the unit normal has 2) of non-constant blocks
  std::vector<double*> all;
  problem.GetParameterBlocks(&all);
  for (double* b : all)
    if (!problem.IsParameterBlockConstant(b)) k += problem.ParameterBlockTangentSize(b);
  if (m <= k) return false;
  const bool mirror = problem.HasParameterBlock(p.n);
  u->sigma_px = std::sqrt(2 * cost / (m - k));
  ceres::Covariance::Options co;
  // Sparse QR: the Jacobian is block-sparse (6 pose unknowns per frame); a dense SVD of it costs
  // seconds at 100 frames and minutes at 500. Rank deficiency (none with the manifolds above)
  // makes Compute() fail: then no precision is reported.
  co.algorithm_type = ceres::SPARSE_QR;
  co.num_threads = opt.threads;
  ceres::Covariance cov(co);
  std::vector<std::pair<const double*, const double*>> blocks;
  if (mirror) blocks.insert(blocks.end(), {{p.n, p.n}, {&p.d, &p.d}});
  if (!fix_intrinsics) blocks.insert(blocks.end(), {{p.intr, p.intr}, {p.dist, p.dist}});
  if (blocks.empty() || !cov.Compute(blocks, &problem)) return false;
  const double s2 = u->sigma_px * u->sigma_px;
  double cn[9], cd, ci[16], cdist[25];
  if (mirror) {
    cov.GetCovarianceBlock(p.n, p.n, cn);
    cov.GetCovarianceBlock(&p.d, &p.d, &cd);
    // n is a unit vector: its 3×3 covariance has rank 2; its trace is the angle variance (rad²).
    u->mirror_normal_std_deg = std::sqrt(s2 * (cn[0] + cn[4] + cn[8])) * 180 / M_PI;
    u->mirror_distance_std_mm = std::sqrt(s2 * cd);
  } else {
    u->mirror_normal_std_deg = u->mirror_distance_std_mm = std::nan("");
  }
  if (!fix_intrinsics) {
    cov.GetCovarianceBlock(p.intr, p.intr, ci);
    cov.GetCovarianceBlock(p.dist, p.dist, cdist);
    for (int i = 0; i < 4; ++i) u->intr_std[i] = std::sqrt(s2 * ci[5 * i]);
    for (int i = 0; i < 5; ++i) u->dist_std[i] = std::sqrt(s2 * cdist[6 * i]);
  }
  u->ok = true;
  return true;
}

// Drops single tags (4 corners) whose reprojection RMS is far above the typical tag's: a
// grazing view, a tag cut by the mirror's frame or crowded by a neighbour. Returns how many.
int drop_outlier_tags(const Params& p, const CalibOptions& opt, std::vector<WorkFrame>* frames) {
  std::vector<double> all;
  std::vector<std::vector<double>> rms[2];
  for (int v = 0; v < 2; ++v) rms[v].resize(frames->size());
  for (size_t i = 0; i < frames->size(); ++i)
    for (int v = 0; v < 2; ++v) {
      const WorkFrame& f = (*frames)[i];
      for (size_t t = 0; t < f.ids[v].size(); ++t) {
        double s = 0;
        for (int k = 0; k < 4; ++k) {
          const cv::Point2d e = predict_corner(p, f, v, 4 * t + k) - f.px[v][4 * t + k];
          s += e.dot(e);
        }
        rms[v][i].push_back(std::sqrt(s / 8));
        all.push_back(rms[v][i].back());
      }
    }
  const double limit = std::max(opt.max_tag_rms_px, opt.tag_outlier_factor * median(all));
  int dropped = 0;
  for (size_t i = 0; i < frames->size(); ++i)
    for (int v = 0; v < 2; ++v) {
      WorkFrame& f = (*frames)[i];
      for (int t = int(f.ids[v].size()) - 1; t >= 0; --t) {
        if (rms[v][i][t] <= limit) continue;
        f.ids[v].erase(f.ids[v].begin() + t);
        f.grid[v].erase(f.grid[v].begin() + t);
        f.width[v].erase(f.width[v].begin() + t);
        f.obj[v].erase(f.obj[v].begin() + 4 * t, f.obj[v].begin() + 4 * t + 4);
        f.px[v].erase(f.px[v].begin() + 4 * t, f.px[v].begin() + 4 * t + 4);
        ++dropped;
      }
    }
  return dropped;
}

int drop_oblique_tags(const Params& p, const TargetLayout& layout, double max_deg,
                      std::vector<WorkFrame>* frames) {
  const double cos_max = std::cos(max_deg * M_PI / 180);
  int dropped = 0;
  for (WorkFrame& f : *frames) {
    const Eigen::Matrix4d T = params_to_pose(f.pose);
    for (int v = 0; v < 2; ++v)
      for (int t = int(f.ids[v].size()) - 1; t >= 0; --t) {
        if (!layout.find(f.ids[v][t])) continue;
        // Centre and normal from the frame's own corners: a reflected target's are mirrored.
        const cv::Point3d* q = &f.obj[v][4 * t];
        auto e = [](const cv::Point3d& a) { return Eigen::Vector3d(a.x, a.y, a.z); };
        const Eigen::Vector3d c = (e(q[0]) + e(q[1]) + e(q[2]) + e(q[3])) / 4;
        const Eigen::Vector3d nt = (e(q[1]) - e(q[0])).cross(e(q[3]) - e(q[0])).normalized();
        Eigen::Vector3d c_cam = T.topLeftCorner<3, 3>() * c + T.topRightCorner<3, 1>();
        Eigen::Vector3d n_cam = T.topLeftCorner<3, 3>() * nt;
        if (v == 1) {  // through the mirror: reflect the centre and the normal
          const Eigen::Vector3d m = Eigen::Vector3d(p.n[0], p.n[1], p.n[2]).normalized();
          c_cam -= 2 * (m.dot(c_cam) - p.d) * m;
          n_cam -= 2 * m.dot(n_cam) * m;
        }
        if (std::abs(n_cam.dot(c_cam.normalized())) >= cos_max) continue;
        f.ids[v].erase(f.ids[v].begin() + t);
        f.grid[v].erase(f.grid[v].begin() + t);
        f.width[v].erase(f.width[v].begin() + t);
        f.obj[v].erase(f.obj[v].begin() + 4 * t, f.obj[v].begin() + 4 * t + 4);
        f.px[v].erase(f.px[v].begin() + 4 * t, f.px[v].begin() + 4 * t + 4);
        ++dropped;
      }
  }
  return dropped;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

std::string fmt(double x, int prec) {
  std::ostringstream s;
  s.precision(prec);
  s << std::fixed << x;
  return s.str();
}

// Intrinsics start: homographies of the largest coplanar tag group seen directly per frame.
constexpr int kMaxStartGroups = 40;  // frames given to cv::calibrateCamera for the start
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
    // cv::calibrateCamera's dense Levenberg–Marquardt costs ~(6 × groups)³ per iteration (185
    // groups: 100 s, measured); a start needs only a spread of poses: keep evenly spaced ones.
    if (obj.size() > size_t(kMaxStartGroups)) {
      std::vector<std::vector<cv::Point3f>> o2;
      std::vector<std::vector<cv::Point2f>> i2;
      for (int k = 0; k < kMaxStartGroups; ++k) {
        const size_t j = size_t(k) * obj.size() / kMaxStartGroups;
        o2.push_back(std::move(obj[j]));
        i2.push_back(std::move(img[j]));
      }
      obj = std::move(o2);
      img = std::move(i2);
    }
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

}  // namespace mother::calib::detail
