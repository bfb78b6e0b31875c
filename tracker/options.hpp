// tracker/options.hpp — how the tracker fits each frame (method, pyramid, robustness, loss).
//
//   tracker::TrackOptions opt;               // defaults: Gauss–Newton, 3 levels, Huber
//   opt.method = tracker::Method::kSeed;     // the paper's dichotomic descent (baseline)
//   std::string why;
//   if (!opt.check(&why)) die(why);
//
// Unknowns per frame: the six articulatory parameters, the head pose (3 rotations, 3
// translations) and a gain + offset per view. The cost is the RMS grey difference between the
// synthesis (render::Synthesizer) and the frame over the samples of the projected face in both
// views jointly. Plain values: copy freely; check() may be called from any thread, and the
// fitter copies the options it is given (changing them later does not affect a running fit).
//
// Why the defaults: Gauss–Newton with 2 levels, gain and offset only and the pose led by the rigid,
// squarely seen samples is the accurate choice that stays fast enough for live tracking; each
// field's comment gives its trade-off. The measurements behind them: docs/notes/tracker.md.
//
// Pitfalls: thresholds are in grey levels (0–255) and parameters in corpus standard deviations;
// `lost_rms` must sit well above the tracking error of a good fit (≈ 10–15) and below the error
// of a face that is not there (≈ 40+), or loss detection will fire on good frames or never.
#pragma once

#include <string>

namespace mother::tracker {

enum class Method { kGaussNewton, kSeed };
// The illumination model per view, beside the textures' colours s (see tracker/fitter.hpp):
// prediction = s · (g + c·b) + o with the basis b of a sample:
//   kGainOffset:    none (c = 0): the gain and offset per view;
//   kImageGradient: its pixel about the face's centre in the view, per 100 px (2 terms);
//   kNormals:       its surface normal in the camera frame about the face's mean normal (3
//                   terms): first-order shading from lights that change intensity or direction
//                   relative to the face (a key light dimming, the head turned away from the
//                   pose the textures were captured at).
enum class Illumination { kGainOffset, kImageGradient, kNormals };
const char* method_name(Method m);                   // "gn", "seed"
bool parse_method(const std::string& s, Method* m);  // "gn" | "seed"

struct TrackOptions {
  Method method = Method::kGaussNewton;  // gn: the fast second-order fit; seed: the paper's
  int textures = 5;                      // textures blended by the synthesis, 1..5 (1 = faster)

  // --- Gauss–Newton / Levenberg–Marquardt (method gn)
  int levels = 2;                // pyramid levels, 1..5; level L halves the image L times.
                                 // Frame-to-frame motion is small: 2 is as accurate as 3 and
                                 // ~2× faster (a coarser level's steps are undone by the finer)
  double sample_spacing_px = 3;  // finest level's surface sample spacing, pixels (0.5–8);
                                 // level L uses every 4^L-th sample (spacing · 2^L); 2: 2.2×
                                 // the samples for the same errors on the fixture; 4 loses track
  int max_iterations = 6;        // LM iterations per coarse level, 1..100 (4 with 2 levels:
                                 // RMS 1.03× instead of 0.99× the oracle on the fixture)
  double huber_delta = 10;       // Huber threshold on a residual, grey levels (> 0): larger
                                 // residuals (specular spots, occlusions) count linearly
  double param_prior = 0.2;      // weight of a zero-mean prior on the six parameters, per
                                 // sample, ≥ 0 (keeps unobservable directions at neutral); 0.5:
                                 // points 0.64 mm instead of 0.43 on the fixture; 0.05 loses track
  // The same prior at the finest level only (of two or more levels: a one-level fit keeps
  // param_prior), ≥ 0; < 0: param_prior. The coarse levels need the
  // prior to keep a fast articulation from running off (0.1 at every level lost an [a] onset),
  // the finest level has the most samples to place the face with: a weaker prior there lets the
  // parameters reach postures outside the corpus (the lips at rest), which the prior held
  // towards the mean posture. 0.05 did better on clean renders and worse under a webcam's
  // noise and compression (docs/notes/tracker.md); 0.1 did no worse anywhere tried.
  double param_prior_finest = 0.1;
  // Weight of the surface samples that move with the parameters (lips, chin, cheeks) against
  // those rigid with the skull (1), in (0, 1]. For a given pose the parameters' fit is unchanged
  // (only moving samples depend on them; the prior keeps its balance), but the pose leans on the
  // rigid face: the moving parts' deformations the 6 parameters cannot express (mouth asymmetry,
  // ...) pulled the joint fit's head rotation. Smaller leans on the rigid face more (fixture
  // rotation 0.53° at 1, 0.24° at 0.1); 0.1 measured best of 0.05..1 over the fixture variants.
  // A model without rigid points weighs every sample alike (as 1 does).
  double articulated_weight = 0.1;
  // gn: samples weighed by how squarely they face their view, × max(0, n·d)^facing_power (n the
  // mean mesh's surface normal, d the unit direction to the view's (virtual) camera), set at the
  // synthesis and held with its colours (no per-iteration cost). ≥ 0, ≤ 8; 0: off. Why: the
  // head rotation error grows with the head's turn away from the textures' capture pose, and the
  // grazing samples carry it (see tracker/fitter.hpp). Trade-off: higher helps the pose but
  // costs the parameters (the lips' profile samples in the mirror tell protrusion); 1 is the
  // measured compromise of 0..2, for ~10 % more CPU per frame. Seed's plain RMS ignores weights.
  double facing_power = 1;
  // Illumination per view, both methods and the reference errors evaluate() computes. The
  // richer models barely improve the pose (a dimming key light: 0.53° → 0.51°) for 1.6× the CPU
  // per frame (more Jacobian columns, more syntheses). Hence gain and offset by default.
  Illumination illumination = Illumination::kGainOffset;
  // gn: at the final geometry, the illumination solved in closed form for the plain RMS (as the
  // seed method and the reference errors do) instead of the weighted step's: the reported RMS
  // is then the same measure for both methods. The fit itself does not change.
  bool final_illumination = true;
  // Coarse levels: up to this many LM iterations past max_iterations while each accepted step
  // still lowers the cost by ≥ extra_decrease (relative), 0..100. Why: on fast articulations
  // (the jaw moving 1–2 SD in a frame) the coarse level has not converged after max_iterations
  // and the finest level cannot finish it; frames at rest still stop at max_iterations, so the
  // cost is small (a flat, larger max_iterations does as well for ~40 % more work).
  int extra_iterations = 6;
  double extra_decrease = 0.01;  // see extra_iterations, (0, 1)

  int finest_iterations = 2;    // LM iterations on the finest level, 1..100 (the costliest)
  double stop_cost_rel = 0;     // convergence: an accepted step lowering the cost by less than
                                // this fraction ends the level (0: off; 1e-3 saves passes)
  double reuse_param = 1.0;     // a frame reuses the last synthesis (visible samples, colours)
  double reuse_rot_deg = 1.0;   // while its start is within these of the synthesis' state:
  double reuse_trans_mm = 2.0;  // SDs, degrees, mm (≥ 0; 0: synthesise every frame). The
                                // parameters' SDs are scaled by how far each moves the
                                // surface (FrameFitter::param_motion), so a weakly visible
                                // parameter swinging does not force a resynthesis. Smaller:
                                // more syntheses per frame for the same errors
  double stop_param = 0.005;    // convergence: largest parameter step below this (SDs) ...
  double stop_rot_deg = 0.005;  // ... and rotation step below this (degrees) ...
  double stop_trans_mm = 0.01;  // ... and translation step below this (mm)

  // --- dichotomic descent (method seed)
  double seed_step_param = 0.5;     // initial step per parameter, SDs (> 0)
  double seed_step_rot_deg = 1.0;   // initial rotation step, degrees (> 0)
  double seed_step_trans_mm = 2;    // initial translation step, mm (> 0)
  int seed_halvings = 6;            // how many times the steps halve before stopping, 1..20
  int seed_max_evaluations = 1200;  // cost evaluations per frame at most, ≥ 10. Too few run
                                    // out at fast closures (400 did); most frames converge
                                    // well before the cap, so a high one costs little
  // Seed steps: each unknown's step scaled by the cost's curvature along it (from the same
  // central differences), halved until the cost decreases; false: a step along the normalised
  // gradient whose length only halves (it drifts on fast head motion; see
  // tracker/fitter_seed.cpp).
  bool seed_scaled = true;
  // A tracked frame whose descent ends with its RMS above this × the previous frame's is
  // descended again from the pose it reached with the parameters halfway to neutral and from
  // neutral (frame 1's start), and the lowest RMS is kept (> 1; 0: off). Why: a fast closure
  // leaves the descent from the previous estimate in a local minimum of the plain RMS, where it
  // converges and which it carries on (the jaw left open, the lips held shut); each of the two
  // starts frees cases the other does not, so both are tried. Lower: more restarts, more CPU.
  double seed_restart_ratio = 1.15;
  // gn: the same restarts (from the parameters halved and from neutral) when a tracked frame's
  // RMS ends above this × the previous frame's (> 1; 0: off). Why: a fast opening from rest can
  // leave the jaw shut for several frames with an RMS still under lost_rms. Lower: more
  // restarts, more CPU (figures: docs/notes/tracker.md).
  double gn_restart_ratio = 1.15;

  // --- loss of track and recovery
  double lost_rms = 35;           // a frame is bad when its RMS is above this (grey levels)
  int lost_after = 3;             // consecutive bad frames before the track is declared lost, ≥ 1
  double max_abs_param = 5;       // a parameter beyond ±this SDs is implausible (bad at once)
  int min_samples = 200;          // fewer visible samples than this: the face is not there
  bool use_face_detector = true;  // Haar cascades re-initialise the head position on loss
  int settle_passes = 8;          // gn passes at most on a frame that starts from a
                                  // re-initialisation (first frame, recovery), ≥ 1: they stop
                                  // once a pass moves less than 0.02° / 0.05 mm / 0.01 SD

  // --- output
  bool smooth = false;        // exponential smoothing of the published values (off: raw fit)
  double smooth_alpha = 0.5;  // weight of the new value, (0, 1]

  bool check(std::string* why) const;
};

}  // namespace mother::tracker
