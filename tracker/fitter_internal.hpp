// tracker/fitter_internal.hpp — internal to the fitter's sources (fitter.cpp, fitter_gn.cpp,
// fitter_seed.cpp): the unknowns' layout, the private structures of FrameFitter (levels, normal
// equations, the held synthesis) and small helpers. Not part of the room's interface.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "render/synth.hpp"
#include "tracker/fitter.hpp"
#include "tracker/fitter_batch.hpp"

namespace mother::tracker {

namespace fitter_detail {

inline constexpr int kN = FrameFitter::kUnknowns;  // p(6) ω(3) v(3), per view g o c₀ c₁ c₂
inline constexpr int kIllum = 5;                   // illumination unknowns per view
inline constexpr int kOmega = 6, kV = 9, kGain = 12;
using Vec = Eigen::Matrix<double, kN, 1>;
using Mat = Eigen::Matrix<double, kN, kN>;
inline constexpr double kInf = std::numeric_limits<double>::infinity();
// Motion since the last synthesis beyond which fit_gn synthesises again (SDs as param_motion
// measures them, radians, mm): frame-to-frame tracking stays below them, a re-initialisation or
// a fast move does not.
inline constexpr double kResynthParam = 1.0, kResynthRot = 1.0 * M_PI / 180, kResynthMm = 2.0;
// The seed's closed-form gain is held within these (inside the loss detector's plausible 0.5–2):
// where the synthesis is misaligned with the frame, the least-squares gain shrinks toward 0 (it
// regresses on a poor predictor) and lowers the RMS by flattening the prediction, and the
// descent followed that into a wrong minimum (free.yaml's [p] at frame 136: gain 0.26).
inline constexpr double kSeedGainLo = 0.6, kSeedGainHi = 1.8;
// Illumination::kImageGradient's unit, full-frame pixels.
inline constexpr float kIllumUnitPx = 100;
// Shading terms of the basis in use (the others are held at 0).
inline int shade_terms(Illumination m) {
  return m == Illumination::kNormals ? 3 : m == Illumination::kImageGradient ? 2 : 0;
}

// Per view's samples and SSE into the statistics (rms per view and joint).
void fill_stats(const std::array<int, 2>& n, const std::array<double, 2>& sse, FitStats* st);

}  // namespace fitter_detail

using namespace detail;         // the sample batches and kernels (tracker/fitter_batch.hpp)
using namespace fitter_detail;  // the unknowns' layout above

struct FrameFitter::Level {
  cv::Mat grey, gx, gy;        // CV_32F
  float scale = 1;             // level pixels per full-frame pixel
  int stride = 1;              // every stride-th held sample (4^level: spacing · 2^level)
  std::array<Batch, 2> batch;  // the held samples of this level, per view
};

struct FrameFitter::Normal {
  Mat H = Mat::Zero();
  Vec b = Vec::Zero();
  double cost = kInf;  // robust mean + prior
  std::array<int, 2> n{0, 0};
  // Per view: Σs, Σs², ΣI, ΣsI, ΣI², Σr² (for closed-form gain/offset and plain RMS).
  std::array<std::array<double, 6>, 2> sums{};
  // Per view, with illum_sums: the Gram matrix of a = (s, 1, s·b₀, s·b₁, s·b₂) (upper triangle,
  // row by row: 15) and Σ a·I (5), for the closed-form illumination.
  std::array<std::array<double, 20>, 2> illum{};
};

struct FrameFitter::Held {
  std::unique_ptr<render::Synthesizer> synth;
  render::Synthesis out;                 // the last synthesis
  bool valid = false;                    // out and the batches hold a synthesis ...
  FitState at;                           // ... made at this state
  std::vector<SampleGeometry> geometry;  // per surface sample (index), filled lazily
  // Per view, the mean illumination basis of the visible samples: the batches hold b − mean, so
  // that g is the gain at the face's centre (the loss detector's plausible range keeps its
  // meaning) and barely correlates with the shading terms.
  std::array<Eigen::Vector3f, 2> basis_mean{Eigen::Vector3f::Zero(), Eigen::Vector3f::Zero()};
};

}  // namespace mother::tracker
