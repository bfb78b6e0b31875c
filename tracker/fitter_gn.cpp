// tracker/fitter_gn.cpp — FrameFitter::fit_gn: Levenberg–Marquardt over the pyramid on the held
// synthesis (see tracker/fitter.hpp), and the parameter motion that decides a new synthesis.
#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "tracker/fitter_internal.hpp"

namespace mother::tracker {

double FrameFitter::param_motion(const model::Params& dp) const {
  double m = 0;
  for (int k = 0; k < 6; ++k) m = std::max(m, std::abs(dp[k]) * param_reach_[size_t(k)]);
  return m;
}

FitStats FrameFitter::fit_gn(FitState* s, bool hold_shading) {
  FitStats st;
  hold_shading_ = hold_shading;
  const double stop_rot = options_.stop_rot_deg * M_PI / 180.0;
  // One synthesis serves every level (coarse levels take every 4^L-th of its samples), and the
  // next frames too while their starting state stays near it (what is visible and its colours
  // depend on the geometry only, not on the image); another once the state has moved far.
  const Held& h = *held_;
  // A new synthesis moves the basis' origin (Held::basis_mean): the gain at the new origin
  // keeps every sample's predicted illumination as it was.
  auto resynthesise = [&](FitState* x) {
    const std::array<Eigen::Vector3f, 2> before = h.basis_mean;
    const bool had = h.valid;
    synthesise(*x);
    ++st.syntheses;
    for (int v = 0; v < 2 && had; ++v) {
      const Eigen::Vector3f d = h.basis_mean[size_t(v)] - before[size_t(v)];
      for (int k = 0; k < 3; ++k) x->gain[v] += x->shade[v][k] * d[k];
    }
  };
  double moved_p = kInf, moved_rot = kInf, moved_mm = kInf;  // since the last synthesis
  if (h.valid) {
    moved_p = param_motion(s->params - h.at.params);
    moved_rot =
        Eigen::AngleAxisd(s->camera_from_head.linear() * h.at.camera_from_head.linear().transpose())
            .angle();
    moved_mm = (s->camera_from_head.translation() - h.at.camera_from_head.translation()).norm();
  }
  if (!(moved_p <= options_.reuse_param && moved_rot <= options_.reuse_rot_deg * M_PI / 180 &&
        moved_mm <= options_.reuse_trans_mm)) {
    resynthesise(s);
    moved_p = moved_rot = moved_mm = 0;
  }
  // Net distance from the synthesis' state (steps that come back do not count).
  auto far_from_synthesis = [&](const FitState& x) {
    const double dp = param_motion(x.params - h.at.params);
    const double dr =
        Eigen::AngleAxisd(x.camera_from_head.linear() * h.at.camera_from_head.linear().transpose())
            .angle();
    const double dt =
        (x.camera_from_head.translation() - h.at.camera_from_head.translation()).norm();
    return dp > kResynthParam || dr > kResynthRot || dt > kResynthMm;
  };
  bool have_finest = false;
  for (int level = levels() - 1; level >= 0; --level) {
    // The finest level also gathers the closed-form illumination's sums (for the report).
    const bool fine = level == 0 && options_.final_illumination;
    accumulate(level, *s, cur_.get(), true, fine);
    ++st.iterations;
    have_finest = level == 0;
    if (!std::isfinite(cur_->cost)) continue;
    double lambda = 1e-3;
    const int max_it = level == 0 ? options_.finest_iterations : options_.max_iterations;
    // Coarse levels: past max_it, on while each accepted step still lowers the cost by at least
    // extra_decrease (a frame still converging: fast articulations; see TrackOptions).
    const int cap = level == 0 ? max_it : max_it + options_.extra_iterations;
    for (int it = 0; it < cap; ++it) {
      Mat A = cur_->H;
      A.diagonal() += lambda * cur_->H.diagonal() + Vec::Constant(1e-9);
      const Vec delta = -A.ldlt().solve(cur_->b);
      if (!delta.allFinite()) break;
      FitState c = *s;
      c.params += delta.head<6>();
      c.camera_from_head = apply_twist(delta.segment<3>(kOmega), delta.segment<3>(kV),
                                       s->camera_from_head, s->camera_from_head * pivot_in_head_);
      for (int v = 0; v < 2; ++v) {
        const int gi = kGain + kIllum * v;
        c.gain[v] += delta[gi];
        c.offset[v] += delta[gi + 1];
        for (int k = 0; k < 3; ++k) c.shade[v][k] += delta[gi + 2 + k];
      }
      accumulate(level, c, cand_.get(), true, fine);
      ++st.iterations;
      if (cand_->cost < cur_->cost) {
        const double decrease = (cur_->cost - cand_->cost) / std::max(cur_->cost, 1e-12);
        *s = c;
        std::swap(cur_, cand_);
        lambda = std::max(lambda * 0.3, 1e-7);
        // Far from the last synthesis (a large step, or several), the held visibility and
        // colours go stale (the mouth opens, blending weights move): synthesise again here.
        if (far_from_synthesis(*s)) {
          resynthesise(s);
          accumulate(level, *s, cur_.get(), true, fine);
          ++st.iterations;
        }
        const bool small = delta.head<6>().cwiseAbs().maxCoeff() < options_.stop_param &&
                           delta.segment<3>(kOmega).norm() < stop_rot &&
                           delta.segment<3>(kV).norm() < options_.stop_trans_mm;
        if (small || decrease < options_.stop_cost_rel ||
            (it + 1 >= max_it && decrease < options_.extra_decrease)) {
          st.converged = level == 0;
          break;
        }
      } else {
        lambda *= 10;
        if (lambda > 1e4 || it + 1 >= max_it) {  // past max_it: a failed step ends the level
          st.converged = level == 0;
          break;
        }
      }
    }
  }
  // The reported error: the finest level's last accumulation, at the final state with the
  // held visibility and colours (no extra synthesis; within a frame's small final steps they
  // differ from a fresh synthesis' by a few hundredths of a grey level).
  // With final_illumination, the illumination is then solved for the plain (unweighted) RMS at
  // that geometry, as fit_seed and evaluate do at every evaluation: the step's illumination
  // minimised the rigid-led weighted cost, which leaves the moving samples' RMS a little higher.
  // Reported only: *s keeps the step's illumination (the next frame starts from it; written
  // into *s, the next frame's steps moved more and synthesised 1.0 instead of 0.8 times a frame).
  if (!have_finest) accumulate(0, *s, cur_.get(), false, options_.final_illumination);
  std::array<double, 2> sse{cur_->sums[0][5], cur_->sums[1][5]};
  if (options_.final_illumination)
    for (int v = 0; v < 2; ++v) sse[size_t(v)] = solve_illumination(*cur_, v, nullptr);
  hold_shading_ = false;
  fill_stats(cur_->n, sse, &st);
  return st;
}

}  // namespace mother::tracker
