// The head pose: the rigid face drives it (TrackOptions::articulated_weight), a re-initialised
// frame settles over several passes (settle_passes), and the seed method's scaled steps reach
// the oracle's error where the plain normalised-gradient steps do not.
#include <gtest/gtest.h>

#include <cstdio>

#include "tests/tracker/tracker_fixture_util.hpp"
#include "tracker/evaluation.hpp"
#include "tracker/fitter.hpp"
#include "tracker/frame_tracker.hpp"

namespace {

using namespace mother;
using namespace mother::tracker;
using tracker_test::inputs;
using tracker_test::truth_frame;

// Frames where the joint cost's rotation was off most (at rest, [a], [u]): from the true state,
// the fit should stay near the true pose.
TEST(Pose, RigidFaceDrivesTheHeadRotation) {
  const auto& in = inputs();
  const auto& frames = tracker_test::fixture_frames("apa-ipi-upu.mkv");
  double err[2] = {0, 0};
  const double weights[2] = {1.0, TrackOptions().articulated_weight};
  const int picks[] = {12, 48, 144, 156};
  for (int k = 0; k < 2; ++k) {
    TrackOptions opt;
    opt.articulated_weight = weights[k];
    FrameFitter fit(in.model, in.mesh, in.textures, in.rig, opt);
    for (int idx : picks) {
      const model::TruthFrame& t = truth_frame(idx);
      fit.set_frame(frames[size_t(idx)]);
      FitState s = oracle_state(in.model, t);
      for (int pass = 0; pass < 3; ++pass) fit.fit_gn(&s);
      err[k] += truth_errors(in.model, s.params, s.camera_from_head, t).rot_err_deg / 4;
    }
  }
  std::printf("mean rotation error from the truth: joint cost %.3f deg, rigid-led %.3f deg\n",
              err[0], err[1]);
  // Measured 13 Dec: 0.74° and 0.19°.
  EXPECT_LT(err[1], 0.6 * err[0]);
  EXPECT_LT(err[1], 0.4);
}

TEST(Pose, OptionsRejectBadWeightsAndPasses) {
  TrackOptions opt;
  std::string why;
  EXPECT_TRUE(opt.check(&why)) << why;
  opt.articulated_weight = 0;
  EXPECT_FALSE(opt.check(&why));
  opt.articulated_weight = 1.5;
  EXPECT_FALSE(opt.check(&why));
  opt = TrackOptions();
  opt.settle_passes = 0;
  EXPECT_FALSE(opt.check(&why));
}

// A track re-initialised 5° and 5 mm away from the head (a rest frame): with settling, the
// first frame ends near the true pose; one pass leaves it further.
TEST(Pose, ReinitialisedFrameSettles) {
  const auto& in = inputs();
  const int idx = 120;
  const model::TruthFrame& t = truth_frame(idx);
  Eigen::Isometry3d truth;
  truth.matrix() = t.camera_from_head;
  const Eigen::Isometry3d off =
      apply_twist(Eigen::Vector3d(0.0, 0.065, 0.055), Eigen::Vector3d(4, -3, 2), truth,
                  truth * Eigen::Vector3d(30, 0, 0));
  double err[2];
  const int passes[2] = {1, TrackOptions().settle_passes};
  for (int k = 0; k < 2; ++k) {
    TrackOptions opt;
    opt.use_face_detector = false;  // the last good pose re-initialises: `off`
    opt.settle_passes = passes[k];
    FrameTracker trk(in.model, in.mesh, in.textures, in.rig, opt);
    trk.set_initial_pose(off);
    trk.reset();
    TrackResult r;
    trk.track(tracker_test::fixture_frames("apa-ipi-upu.mkv")[idx], &r);
    err[k] = truth_errors(in.model, r.params, r.camera_from_head, t).rot_err_deg;
    std::printf("settle passes %d: rotation error %.3f deg, %d iterations\n", passes[k], err[k],
                r.iterations);
  }
  EXPECT_LT(err[1], 0.5);
  EXPECT_LT(err[1], err[0]);
}

// Seed from a perturbed pose and neutral parameters on an open-jaw frame: the scaled steps come
// within 1.1× of the oracle's error, below the plain rule's.
TEST(Pose, SeedScaledStepsBeatPlainSteps) {
  const auto& in = inputs();
  const int idx = 22;
  const model::TruthFrame& t = truth_frame(idx);
  double rms[2], oracle = 0;
  for (int k = 0; k < 2; ++k) {
    TrackOptions opt;
    opt.method = Method::kSeed;
    opt.seed_scaled = k == 1;
    FrameFitter fit(in.model, in.mesh, in.textures, in.rig, opt);
    fit.set_frame(tracker_test::fixture_frames("apa-ipi-upu.mkv")[idx]);
    FitState o = oracle_state(in.model, t);
    oracle = fit.evaluate(&o, true).rms;
    // As in tracking: the previous frame's parameters, the pose 1° and 1.5 mm off.
    FitState s = neutral_state(t);
    s.params = oracle_state(in.model, truth_frame(idx - 1)).params;
    s.camera_from_head =
        apply_twist(Eigen::Vector3d(0.01, -0.01, 0.01), Eigen::Vector3d(1.0, -0.5, 1.0),
                    s.camera_from_head, s.camera_from_head * Eigen::Vector3d(30, 0, 0));
    const FitStats st = fit.fit_seed(&s);
    rms[k] = st.rms;
    std::printf("seed %s: rms %.2f (oracle %.2f), %d evaluations\n", k ? "scaled" : "plain", st.rms,
                oracle, st.iterations);
    EXPECT_LE(st.iterations, opt.seed_max_evaluations + 1);
  }
  EXPECT_LT(rms[1], 1.1 * oracle);
  EXPECT_LT(rms[1], rms[0]);
}

}  // namespace
