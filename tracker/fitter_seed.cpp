// tracker/fitter_seed.cpp — the paper's baseline (§4.2): dichotomic gradient descent on the RMS
// between synthesis and frame, over the 12 geometric unknowns (6 parameters, 3 rotations, 3
// translations), the illumination per view (gain, offset, shading: TrackOptions::illumination)
// in closed form at every evaluation, its gain held within 0.6–1.8: a misaligned synthesis'
// least-squares gain collapses toward 0 and the RMS then fell by flattening the prediction —
// the descent followed it into a wrong minimum on free.yaml's [p] at frame 136 (gain 0.26,
// rotation 2° off, the track lost at 138; bounds at 0.3, or at 0.6–1.8 or 0.8–1.25 times the
// previous frame's gain, still lose it, measured). A frame re-initialised from a face detection
// (the first, a recovery) is far from aligned and its gain unknown: unbounded there (the bound
// held seed32's first frame 11° off for 16 frames).
//
// Every evaluation is a full synthesis (visibility, blending) at the candidate state, the plain
// RMS of both views jointly: no image gradients, no Jacobian. The gradient is by central
// differences in scaled coordinates z (θ_i = z_i · h_i, h = the seed_step_* options), the step
// along the descent direction is halved until the cost decreases (the dichotomy).
//
// Two step rules (TrackOptions::seed_scaled):
// - plain: a step of length α along −g/|g|, α halved on every failure and never grown again
//   within the frame. With the rotation and translation steps coupled and α only shrinking, a
//   frame whose head moved more than a few steps ends far from its optimum (the error builds up
//   from frame to frame on fast head motion).
// - scaled (default): each unknown's step is scaled by the cost's curvature along it, which the
//   same central differences give for free (c_i = (f₊ + f₋ − 2f)/ε²): d_i = −g_i / c_i — the
//   paper's descent with its parameter scaling measured instead of guessed — capped to
//   kMaxStep scaled units, then halved until the cost decreases. ε shrinks with the steps taken
//   (never below kMinEps: the synthesised cost is rough at small scales, its samples' visibility
//   flickers).
// Both keep the parameters within ±kParamBound · max_abs_param. A descent that ends well above
// the previous frame's RMS (a fast closure's local minimum) is run again by FrameTracker from
// the parameters halfway to neutral and from neutral (TrackOptions::seed_restart_ratio).
#include <algorithm>
#include <cmath>
#include <limits>

#include "tracker/fitter.hpp"

namespace mother::tracker {

namespace {
using Vec12 = Eigen::Matrix<double, 12, 1>;
constexpr double kMaxEps = 0.25;  // finite-difference half-width, scaled units (¼ initial step)
constexpr double kMinEps = 0.05;
constexpr double kMaxStep = 2.0;     // largest step per unknown, scaled units (2 initial steps)
constexpr double kMinStep = 0.01;    // a step below this (scaled units) has converged
constexpr double kParamBound = 0.9;  // parameters held within ±0.9 · max_abs_param (SDs)
}  // namespace

FitStats FrameFitter::fit_seed(FitState* s, bool hold_shading, bool free_gain) {
  hold_shading_ = hold_shading;  // the closed-form illumination without shading terms
  seed_free_gain_ = free_gain;
  // Scaled coordinates z (12): θ_i = z_i · h_i around the frame's starting state.
  Vec12 h;
  h.head<6>().setConstant(options_.seed_step_param);
  h.segment<3>(6).setConstant(options_.seed_step_rot_deg * M_PI / 180.0);
  h.segment<3>(9).setConstant(options_.seed_step_trans_mm);
  const FitState start = *s;
  const double bound = kParamBound * options_.max_abs_param;
  auto state_at = [&](const Vec12& z) {
    FitState x = start;
    const Vec12 th = z.cwiseProduct(h);
    // Within the plausible range (loss detection calls a parameter beyond max_abs_param
    // implausible): the plain RMS has no prior, and a direction the frame barely constrains
    // (jaw advance at rest) otherwise drifts there over a few frames and drops the track.
    x.params = (x.params + th.head<6>()).cwiseMax(-bound).cwiseMin(bound);
    x.camera_from_head = apply_twist(th.segment<3>(6), th.segment<3>(9), start.camera_from_head,
                                     start.camera_from_head * pivot_in_head_);
    return x;
  };
  int evals = 0;
  Vec12 z = Vec12::Zero(), g, curv;
  FitState best = start;
  double f = seed_cost(&best, &evals);
  const double target = seed_target_;
  auto reached = [&] { return target > 0 && f <= target; };
  const int budget = options_.seed_max_evaluations;
  bool converged = false;
  double alpha = 1;  // plain rule: the step length
  int halvings = 0;  // plain rule: halvings so far in this frame
  double eps = options_.seed_scaled ? kMaxEps : 0.5;
  while (evals + 25 <= budget && !reached()) {
    // Central differences; the probes' own costs are kept (one may beat the current state).
    if (!options_.seed_scaled) eps = 0.5 * alpha;
    Vec12 best_probe = z;
    double f_probe = f;
    FitState probe_state = best;
    for (int i = 0; i < 12; ++i) {
      Vec12 zp = z, zm = z;
      zp[i] += eps, zm[i] -= eps;
      FitState a = state_at(zp), b = state_at(zm);
      const double fp = seed_cost(&a, &evals), fm = seed_cost(&b, &evals);
      const bool ok = std::isfinite(fp) && std::isfinite(fm);
      g[i] = ok ? (fp - fm) / (2 * eps) : 0;
      curv[i] = ok ? (fp + fm - 2 * f) / (eps * eps) : 0;
      if (fp < f_probe) f_probe = fp, best_probe = zp, probe_state = a;
      if (fm < f_probe) f_probe = fm, best_probe = zm, probe_state = b;
    }
    if (target > 0 && f_probe <= target) {  // a probe reached the target: stop there
      z = best_probe, f = f_probe, best = probe_state;
      break;
    }
    const double gn = g.norm();
    if (!options_.seed_scaled && !(gn > 0)) {
      alpha *= 0.5;
      if (++halvings > options_.seed_halvings) {
        converged = true;
        break;
      }
      continue;
    }
    if (!(gn > 0)) {
      converged = true;
      break;
    }
    if (!options_.seed_scaled) {
      // Plain: length α along the normalised gradient, α halved until the cost decreases.
      bool moved = false;
      while (evals < budget) {
        const Vec12 zc = z - (alpha / gn) * g;
        FitState c = state_at(zc);
        const double fc = seed_cost(&c, &evals);
        if (fc < f) {
          z = zc, f = fc, best = c, moved = true;
          break;
        }
        alpha *= 0.5;
        if (++halvings > options_.seed_halvings) break;
      }
      if (halvings > options_.seed_halvings) {
        converged = true;
        break;
      }
      if (!moved && evals >= budget) break;
      continue;
    }
    // Scaled: a diagonal Newton step (downhill by ε where the curvature is not positive),
    // capped, halved until the cost decreases.
    Vec12 d;
    for (int i = 0; i < 12; ++i) {
      const double c = curv[i];
      d[i] = c > 1e-9 ? -g[i] / c : (g[i] > 0 ? -eps : g[i] < 0 ? eps : 0);
      d[i] = std::clamp(d[i], -kMaxStep, kMaxStep);
    }
    double t = 1;
    bool moved = false;
    for (int k = 0; k <= options_.seed_halvings && evals < budget; ++k, t *= 0.5) {
      const Vec12 zc = z + t * d;
      FitState c = state_at(zc);
      const double fc = seed_cost(&c, &evals);
      if (fc < f) {
        z = zc, f = fc, best = c, moved = true;
        break;
      }
    }
    const double step = moved ? t * d.cwiseAbs().maxCoeff() : 0;
    if (!moved) {
      if (f_probe < f) {  // the dichotomy failed but a probe went downhill: take it
        z = best_probe, f = f_probe, best = probe_state;
        eps = std::max(kMinEps, 0.5 * eps);
        continue;
      }
      converged = true;
      break;
    }
    if (step < kMinStep) {
      converged = true;
      break;
    }
    eps = std::clamp(0.5 * step, kMinEps, kMaxEps);
  }
  *s = best;
  hold_shading_ = false;
  FitStats st = evaluate(s, false);
  st.iterations = evals + 1;
  st.converged = converged || reached();
  return st;
}

}  // namespace mother::tracker
