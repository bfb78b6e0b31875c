#include "tracker/options.hpp"

#include <cmath>

namespace mother::tracker {

const char* method_name(Method m) { return m == Method::kSeed ? "seed" : "gn"; }

bool parse_method(const std::string& s, Method* m) {
  if (s == "gn") return *m = Method::kGaussNewton, true;
  if (s == "seed") return *m = Method::kSeed, true;
  return false;
}

bool TrackOptions::check(std::string* why) const {
  auto bad = [&](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  if (textures < 1 || textures > 5) return bad("textures must be 1..5");
  if (levels < 1 || levels > 5) return bad("levels must be 1..5");
  if (!(sample_spacing_px >= 0.5 && sample_spacing_px <= 8))
    return bad("sample_spacing_px must be in [0.5, 8]");
  if (max_iterations < 1 || max_iterations > 100) return bad("max_iterations must be 1..100");
  if (finest_iterations < 1 || finest_iterations > 100)
    return bad("finest_iterations must be 1..100");
  if (!(stop_cost_rel >= 0 && stop_cost_rel < 1)) return bad("stop_cost_rel must be in [0, 1)");
  if (!(reuse_param >= 0 && reuse_rot_deg >= 0 && reuse_trans_mm >= 0))
    return bad("reuse thresholds must be >= 0");
  if (!(huber_delta > 0)) return bad("huber_delta must be > 0");
  if (!(param_prior >= 0)) return bad("param_prior must be >= 0");
  if (std::isnan(param_prior_finest)) return bad("param_prior_finest must be a number");
  if (!(articulated_weight > 0 && articulated_weight <= 1))
    return bad("articulated_weight must be in (0, 1]");
  if (!(facing_power >= 0 && facing_power <= 8)) return bad("facing_power must be in [0, 8]");
  if (!(stop_param > 0 && stop_rot_deg > 0 && stop_trans_mm > 0))
    return bad("stop thresholds must be > 0");
  if (!(seed_step_param > 0 && seed_step_rot_deg > 0 && seed_step_trans_mm > 0))
    return bad("seed steps must be > 0");
  if (seed_halvings < 1 || seed_halvings > 20) return bad("seed_halvings must be 1..20");
  if (extra_iterations < 0 || extra_iterations > 100) return bad("extra_iterations must be 0..100");
  if (!(extra_decrease > 0 && extra_decrease < 1)) return bad("extra_decrease must be in (0, 1)");
  if (seed_max_evaluations < 10) return bad("seed_max_evaluations must be >= 10");
  if (!(seed_restart_ratio == 0 || seed_restart_ratio > 1))
    return bad("seed_restart_ratio must be 0 (off) or > 1");
  if (!(gn_restart_ratio == 0 || gn_restart_ratio > 1))
    return bad("gn_restart_ratio must be 0 (off) or > 1");
  if (!(lost_rms > 0)) return bad("lost_rms must be > 0");
  if (lost_after < 1) return bad("lost_after must be >= 1");
  if (!(max_abs_param > 0)) return bad("max_abs_param must be > 0");
  if (min_samples < 1) return bad("min_samples must be >= 1");
  if (settle_passes < 1) return bad("settle_passes must be >= 1");
  if (!(smooth_alpha > 0 && smooth_alpha <= 1)) return bad("smooth_alpha must be in (0, 1]");
  return true;
}

}  // namespace mother::tracker
