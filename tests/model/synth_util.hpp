// tests/model/synth_util.hpp — a made-up, nonlinear 64-point face for model/ tests (not the
// simulator: model/ never links sim/). Hidden articulators (jaw rotation about a condyle plus
// advance, lip protrusion, spreading, closure, lower-lip raising, larynx) move the points through
// rotations and products, so no 6-parameter linear model explains them exactly.
#pragma once

#include <random>
#include <string>
#include <vector>

#include "model/build.hpp"
#include "model/points.hpp"

namespace mother::model::synth {

struct Hidden {
  double jaw_deg = 0, jaw_fwd = 0, protrusion = 0, spread = 0, closure = 0, lip_raise = 0,
         larynx = 0;
};

// The 64 points of one posture (head frame, mm).
PointSet face(const Hidden& h);

// n postures with random articulators (seeded), optional isotropic noise (mm).
std::vector<Posture> corpus(int n, uint64_t seed, double noise_mm = 0.05,
                            std::vector<Hidden>* hidden = nullptr);

// The true condyle of face() (x, z), mm.
inline constexpr double kCondyleX = -85, kCondyleZ = 25;

}  // namespace mother::model::synth
