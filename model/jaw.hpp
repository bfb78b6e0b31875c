// model/jaw.hpp — jaw kinematics for attaching 3D jaw and teeth models (paper §3.3, Fig. 4):
// a rotation about the condyle axis (parallel to the head frame's y axis) plus a translation
// along the occlusal plane (+x), both linear in the jaw parameters.
//
//   model::JawKinematics jaw;
//   std::string why;
//   model::fit_jaw(lt_in_head, params, &jaw, &why);       // LT per posture, params N × 6
//   Eigen::Matrix4d m = jaw.head_from_rest(p);            // moves mean-posture jaw points
//   // LT(p) ≈ m · LT(mean)
//
// Fit: θ_i = a·p_i (rotation, radians, about the condyle C = (cx, ·, cz)) and t_i = b·p_i
// (advance, mm along x), with a, b over the jaw-opening and jaw-advance parameters only, and
// C fitted to the *measured* LT trajectory (its curvature gives the radius; the linear model's
// LT would be straight). Levenberg–Marquardt on 6 unknowns; a weak prior (σ = 40 mm) pulls C
// toward a typical condyle position (90 mm behind, 20 mm above the incisors) because a short,
// almost straight trajectory leaves the radius poorly determined.
// Pitfalls: rotation sign follows the right-hand rule about +y: opening (chin down and back)
// is a *positive* angle here (x' = c x + s z, z' = −s x + c z).
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace mother::model {

struct JawKinematics {
  Eigen::Vector3d condyle_in_head{-90, 0, 20};  // a point of the condyle axis, mm
  Eigen::Vector3d axis{0, 1, 0};                // unit, the rotation axis (head frame)
  Eigen::Vector3d advance_dir{1, 0, 0};         // unit, translation direction (occlusal plane)
  Eigen::Matrix<double, 6, 1> rad_per_param = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix<double, 6, 1> mm_per_param = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Vector3d lt_rest = Eigen::Vector3d::Zero();  // LT at the mean posture (p = 0)
  double rms_mm = 0;                                  // fit residual on LT

  double angle_rad(const Eigen::Matrix<double, 6, 1>& p) const { return rad_per_param.dot(p); }
  double advance_mm(const Eigen::Matrix<double, 6, 1>& p) const { return mm_per_param.dot(p); }
  // x_posed = C + R(θ)(x_rest − C) + t·advance_dir, as a 4×4.
  Eigen::Matrix4d head_from_rest(const Eigen::Matrix<double, 6, 1>& p) const;
};

// lt: LT per posture (head frame); params: N × 6. Needs ≥ 4 postures with distinct openings.
bool fit_jaw(const std::vector<Eigen::Vector3d>& lt, const Eigen::MatrixXd& params,
             JawKinematics* out, std::string* why);

}  // namespace mother::model
