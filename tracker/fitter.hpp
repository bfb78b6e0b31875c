// tracker/fitter.hpp — analysis-by-synthesis of one frame: the unknowns that make the CPU
// synthesis match the frame in both views (paper §4.1).
//
//   tracker::FrameFitter fit(model, mesh, textures, rig, options);   // once (allocates)
//   tracker::FitState s;                      // params 0 (neutral), pose from the last frame
//   s.camera_from_head = initial_pose;
//   for (each frame) {
//     fit.set_frame(bgr);                     // grey pyramid + gradients, buffers reused
//     tracker::FitStats st = fit.fit_gn(&s);  // or fit_seed(&s); s is updated in place
//   }
//
// Inputs: the frame (CV_8UC3 BGR, the rig's size, full-frame pixels with both views); a FitState
// to start from. Outputs: the FitState updated in place (parameters in corpus SDs,
// camera_from_head in mm, per view a gain, an offset in grey levels and shading coefficients)
// and FitStats (RMS in grey levels 0–255, samples, iterations). Ownership and threads: the
// fitter holds references to the model, mesh, textures and rig (they must outlive it) and owns
// its pyramid and sample buffers; it is not thread-safe: one fitter per thread (the tracker
// thread), no GL.
//
// Unknowns θ: the six parameters p, the pose (a rotation ω, radians about camera axes through
// the face's centre c = T·(mean vertex), then a translation v, mm, applied on the left of
// camera_from_head — pivoting at the face keeps ω and v nearly independent), and per view an
// illumination: a gain g, an offset o and three shading coefficients c. Residual of a visible
// surface sample seen at pixel u in view v:
//   r = I(u) − (s · (g_v + c_v·b) + o_v),   s = the synthetic grey level of the sample,
// b = the sample's illumination basis (TrackOptions::illumination), held from the synthesis and
// centred on the view's mean (so g is the gain at the face's centre): none (default: gain and
// offset, for speed — see TrackOptions::illumination), its pixel per 100 px (a gain gradient
// across the view), or its surface normal in the camera frame. A Lambertian face's shading is
// linear in its normal, so a light that dims or turns, or a head turned away from the pose the
// textures were captured at, changes each sample's brightness by s · (c·b) to first order — what
// a uniform gain cannot follow. Still linear in (g, o, c): the seed fit solves them in closed
// form, gn in its step. The richer models fit the image better but let shading take some of the
// pose's signal. Shading is held at 0 where the pose may be degrees off (the first passes after
// a re-initialisation, the recovery's candidate scores): free terms there absorb the
// misalignment and the fit lands elsewhere (10° off on free.yaml's first frame).
// Gauss–Newton (fit_gn): ∂r/∂u = ∇I at u; ∂u/∂x_head = Sample::d_px_d_x (through the mirror
// reflection in the mirror view); x_head = Σ bary_j (mean_j + B_j p) gives ∂/∂p; the pose
// derivative at x_cam = T x_head, with a = R·(∂r/∂x_head)ᵀ: ∂r/∂v = a, ∂r/∂ω = (x_cam − c) × a
// (the basis b is held like the colours: no derivative through the pose).
// Sample weights: a sample on a triangle whose vertices do not move with the parameters (rigid
// with the skull) weighs 1, a moving one `articulated_weight`; the robust cost is the weighted
// sum over (samples × the moving samples' mean weight), so the parameters' equations and their
// prior are those of the unweighted cost while the pose leans on the rigid face (the moving
// parts' unmodelled deformations no longer pull it). The reported RMS is unweighted. Every
// sample is also weighed by how squarely it faces its view, max(0, n·d)^facing_power
// (tracker/sample_weights.hpp). Why: the rotation error grows with the head's turn away from the
// pose the textures were captured at, and the grazing samples carry it (their texels sit at the
// planar mesh's depth and slide against the image once the head turns).
// The synthesis (visibility with its z-buffer, blended colours) runs once per frame at the finest
// spacing — and not at all while a frame starts within reuse_* of the last synthesis' state —
// and coarse level L takes every 4^L-th of its samples. The LM iterations hold that set of
// visible samples and their colours and only re-project them (x_head = x0 + B p per sample, the
// rig's projection), in structure-of-arrays batches (vectorised, AVX2 where the CPU has it);
// once the state is farther than 1 SD / 1° / 2 mm from the synthesis' state it synthesises
// again. The reported RMS is the finest level's last accumulation (the final state, held
// colours: no extra synthesis). Normal equations: sqrt-Huber-weighted Jacobian rows in float, H =
// JᵀJ by one matrix product per view, over the unknowns in the step only (14 columns with gain
// and offset, 16 with the gradient, 17 with normals: tracker/fitter_batch.hpp). Levenberg–Marquardt
// with Marquardt's diagonal damping, Huber weights, coarse-to-fine over `levels` (level L: image
// pyrDown'ed L times, samples 2^L times sparser), early stop on small steps; a coarse level goes
// on past max_iterations (up to extra_iterations more) while its steps still lower the cost by
// ≥ extra_decrease: a fast articulation needs more steps than a frame at rest. Dichotomic descent
// (fit_seed, the paper's baseline, in tracker/fitter_seed.cpp): finite-difference gradient of the
// plain RMS (with the optimal illumination per view in closed form, its gain held within 0.6–1.8)
// over the 12 geometric unknowns, each unknown's step scaled by the curvature the same differences
// give, halved until the cost decreases, finest level only.
//
// Pitfalls: the pose derivative assumes d_px_d_x is w.r.t. the head-frame position, as
// render/synth.hpp documents. Costs of different levels are not comparable (different samples).
// Not thread-safe: one fitter per thread.
// Measurements behind these choices: docs/notes/tracker.md.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "calib/rig.hpp"
#include "model/face_model.hpp"
#include "render/face_mesh.hpp"
#include "render/synth.hpp"
#include "render/texture.hpp"
#include "tracker/options.hpp"

namespace mother::tracker {

struct FitState {
  model::Params params = model::Params::Zero();
  Eigen::Isometry3d camera_from_head = Eigen::Isometry3d::Identity();
  std::array<double, 2> gain{1, 1}, offset{0, 0};
  // Per view, the shading coefficients c (gain change per unit of the basis; 0 with
  // Illumination::kGainOffset).
  std::array<std::array<double, 3>, 2> shade{};
};

struct FitStats {
  std::array<double, 2> rms_view{0, 0};  // plain RMS per view at the final state, grey levels
  double rms = 0;                        // both views jointly
  std::array<int, 2> samples{0, 0};      // visible samples per view at the final state
  int iterations = 0;                    // cost evaluations (gn: accumulations; seed: syntheses)
  int syntheses = 0;                     // synthesis runs
  bool converged = false;
};

class FrameFitter {
 public:
  // All references must outlive the fitter. Options are checked by the caller.
  FrameFitter(const model::FaceModel& model, const render::FaceMesh& mesh,
              const render::TextureSet& textures, const calib::Rig& rig,
              const TrackOptions& options);
  ~FrameFitter();
  FrameFitter(const FrameFitter&) = delete;
  FrameFitter& operator=(const FrameFitter&) = delete;

  // The frame to fit (CV_8UC3 BGR, rig-sized): builds the grey pyramid and its gradients.
  void set_frame(const cv::Mat& bgr);
  // hold_shading: the shading coefficients stay as they are in *s, e.g. on a frame that starts
  // from a re-initialisation, whose pose may be degrees off: free shading there absorbs part of
  // the pose error at the coarse level and the fit lands elsewhere (free.yaml's first frame).
  FitStats fit_gn(FitState* s, bool hold_shading = false);
  // free_gain: seed's gain unbounded (a frame re-initialised from a face detection, whose gain is
  // unknown); otherwise it stays within [0.6, 1.8].
  FitStats fit_seed(FitState* s, bool hold_shading = false, bool free_gain = false);
  // Time-to-target comparisons: fit_seed stops as soon as its RMS is at or below `rms` (e.g.
  // what gn reached on the same frame), converged; 0 (the default): to its own convergence.
  void set_seed_target(double rms) { seed_target_ = rms; }
  // The error of a given geometry on the finest level; solve_gain: gain/offset per view by
  // least squares first (written into *s), else *s's own.
  FitStats evaluate(FitState* s, bool solve_gain);
  // As fit_gn but only the coarsest `level` (0 = finest) and without changing levels: used by
  // the recovery's pose search to score candidates cheaply. Returns the robust mean cost.
  double coarse_cost(const FitState& s, int level);
  int levels() const { return int(levels_.size()); }
  // For tests: the robust mean cost (with s's illumination) and its analytic gradient over the
  // 22 unknowns (p, ω, v, then per view g, o, c₀, c₁, c₂: direct, mirror) at one level.
  static constexpr int kUnknowns = 22;
  double robust_cost(const FitState& s, int level, Eigen::Matrix<double, kUnknowns, 1>* gradient);

 private:
  struct Level;
  struct Normal;
  struct Held;
  // Runs the synthesis at s and holds its visible samples (with their colours) for accumulate.
  void synthesise(const FitState& s);
  // Accumulates cost and normal equations at s over the level's share of the held samples,
  // re-projected at s with their colours held (cheap: no z-buffer, no blending).
  // illum_sums: also the sums the closed-form illumination needs (evaluate, seed, coarse_cost).
  void accumulate(int level, const FitState& s, Normal* n, bool need_jacobian,
                  bool illum_sums = false);
  // The illumination of view v minimising the plain SSE at the last accumulation in *n (into
  // *s unless null); returns that SSE. bounded: the gain within the seed's range (fitter.cpp).
  double solve_illumination(const Normal& n, int v, FitState* s, bool bounded = false) const;
  double seed_cost(FitState* s, int* evals);
  // A parameter change as the largest |Δp_k| · param_reach_[k]: SDs of the parameter that moves
  // the surface most. A weakly visible parameter (pharyngeal) swinging 1 SD between the coarse
  // and the finest level changes little of what the synthesis holds.
  double param_motion(const model::Params& dp) const;

  const model::FaceModel& model_;
  const render::FaceMesh& mesh_;
  const calib::Rig& rig_;
  TrackOptions options_;
  std::vector<float> basis_;  // vertex_basis as float, row-major 3V × 6
  std::vector<float> mean_;   // vertex_mean as float, 3V
  std::vector<std::unique_ptr<Level>> levels_;
  std::unique_ptr<Held> held_;  // the one synthesis (finest spacing) and its held samples
  std::unique_ptr<Normal> cur_, cand_;
  bool hold_shading_ = false;            // fit_gn's argument: c out of the step
  bool seed_free_gain_ = true;           // fit_seed's argument: its closed-form gain unbounded
  double seed_target_ = 0;               // set_seed_target's RMS, 0: none
  std::array<double, 6> param_reach_{};  // per parameter: largest vertex mm per SD / the most
  std::vector<float> normals_;           // per mesh vertex, head frame, unit (3V)
  cv::Mat grey8_;                        // the frame's grey (set_frame)
  Eigen::Vector3d pivot_in_head_ = Eigen::Vector3d::Zero();  // mean mesh vertex
};

// A rotation ω (radians, camera axes) about `pivot` (camera frame, mm) then a translation v,
// applied on the left: x ↦ pivot + R(ω)(T x − pivot) + v.
Eigen::Isometry3d apply_twist(const Eigen::Vector3d& omega, const Eigen::Vector3d& v,
                              const Eigen::Isometry3d& T,
                              const Eigen::Vector3d& pivot = Eigen::Vector3d::Zero());

}  // namespace mother::tracker
