// Fast articulations: gn's extra coarse iterations finish a frame the fixed count left behind,
// and seed's restart leaves the local minimum a fast closure leaves it in (TrackOptions:
// extra_iterations, seed_restart_ratio). Frames of the apa-ipi-upu fixture, the truth-derived
// model and the true rig (tests/tracker/tracker_fixture_util.hpp).
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "tests/tracker/tracker_fixture_util.hpp"
#include "tracker/evaluation.hpp"
#include "tracker/fitter.hpp"
#include "tracker/frame_tracker.hpp"

namespace {

using namespace mother;
using namespace mother::tracker;
using tracker_test::inputs;
using tracker_test::truth_frame;

const cv::Mat& frame(int i) { return tracker_test::fixture_frames("apa-ipi-upu.mkv")[size_t(i)]; }

// gn on frame `to` from the oracle state of frame `from` (a jump of the jaw and lips), with
// extra coarse iterations or without: the plain RMS and the points error.
struct GnResult {
  double rms = 0, points_mm = 0;
  int iterations = 0;
};
GnResult gn_jump(int from, int to, int extra) {
  const auto& in = inputs();
  TrackOptions opt;
  opt.extra_iterations = extra;
  FrameFitter fit(in.model, in.mesh, in.textures, in.rig, opt);
  fit.set_frame(frame(from));
  FitState s = oracle_state(in.model, truth_frame(from));
  fit.evaluate(&s, true);  // its illumination, as the previous frame's fit would leave it
  fit.set_frame(frame(to));
  const FitStats st = fit.fit_gn(&s);
  return {st.rms,
          truth_errors(in.model, s.params, s.camera_from_head, truth_frame(to)).points_rmse_mm,
          st.iterations};
}

TEST(Convergence, GaussNewtonExtraCoarseIterationsFollowTheClosure) {
  // Frame 25 → 26: the [p] closure, the jaw closes ~2.3 SD in one frame.
  const GnResult fixed = gn_jump(25, 26, 0),
                 extra = gn_jump(25, 26, TrackOptions().extra_iterations);
  std::printf(
      "25->26: fixed count rms %.2f points %.2f mm (%d it), extra rms %.2f points %.2f mm"
      " (%d it)\n",
      fixed.rms, fixed.points_mm, fixed.iterations, extra.rms, extra.points_mm, extra.iterations);
  EXPECT_LT(extra.rms, fixed.rms - 0.3);
  EXPECT_LT(extra.points_mm, fixed.points_mm);
  EXPECT_GT(extra.iterations, fixed.iterations);
}

TEST(Convergence, GaussNewtonExtraIterationsCostNothingAtRest) {
  // Frame 5 → 6 (rest): the coarse level converges within max_iterations, the fit is the same.
  const GnResult fixed = gn_jump(5, 6, 0), extra = gn_jump(5, 6, TrackOptions().extra_iterations);
  std::printf("5->6: rms %.3f / %.3f, %d / %d iterations\n", fixed.rms, extra.rms, fixed.iterations,
              extra.iterations);
  EXPECT_LE(extra.iterations, fixed.iterations + 2);
  EXPECT_NEAR(extra.rms, fixed.rms, 0.05);
}

// seed through a jump (frame 25's estimate, then frame 31: the lips reopened after the closure),
// with the restart or without; returns the RMS on frame 31.
double seed_jump(double restart_ratio, int* iterations) {
  const auto& in = inputs();
  TrackOptions opt;
  opt.method = Method::kSeed;
  opt.use_face_detector = false;
  opt.seed_restart_ratio = restart_ratio;
  FrameTracker trk(in.model, in.mesh, in.textures, in.rig, opt);
  FitState s = oracle_state(in.model, truth_frame(25));
  trk.fitter().set_frame(frame(25));
  trk.fitter().evaluate(&s, true);
  trk.set_initial_state(s);
  TrackResult r;
  trk.track(frame(25), &r);
  trk.track(frame(31), &r);
  *iterations = r.iterations;
  return r.rms;
}

TEST(Convergence, SeedRestartLeavesTheClosuresMinimum) {
  int it_off = 0, it_on = 0;
  const double off = seed_jump(0, &it_off);
  const double on = seed_jump(TrackOptions().seed_restart_ratio, &it_on);
  std::printf("seed 25->31: rms %.2f without restart (%d evaluations), %.2f with (%d)\n", off,
              it_off, on, it_on);
  EXPECT_LT(on, off);
  EXPECT_GT(it_on, it_off);  // it did restart
}

// gn through the [a] onset from rest (frame `from`'s oracle estimate, then frame `to`), with the
// restart or without: the RMS and the points error on frame `to`.
GnResult gn_tracked_jump(int from, int to, double restart_ratio) {
  const auto& in = inputs();
  TrackOptions opt;
  opt.use_face_detector = false;
  opt.gn_restart_ratio = restart_ratio;
  FrameTracker trk(in.model, in.mesh, in.textures, in.rig, opt);
  FitState s = oracle_state(in.model, truth_frame(from));
  trk.fitter().set_frame(frame(from));
  trk.fitter().evaluate(&s, true);
  trk.set_initial_state(s);
  TrackResult r;
  trk.track(frame(from), &r);
  trk.track(frame(to), &r);
  const double points =
      truth_errors(in.model, r.params, r.camera_from_head, truth_frame(to)).points_rmse_mm;
  return {r.rms, points, r.iterations};
}

TEST(Convergence, GaussNewtonRestartOpensTheJawFromRest) {
  // Frame 16 (lips 3 mm apart) → 19 (19.4 mm): the descent from the closed estimate stops short.
  const GnResult off = gn_tracked_jump(16, 19, 0),
                 on = gn_tracked_jump(16, 19, TrackOptions().gn_restart_ratio);
  std::printf("gn 16->19: without restart rms %.2f points %.2f mm (%d it), with %.2f %.2f (%d)\n",
              off.rms, off.points_mm, off.iterations, on.rms, on.points_mm, on.iterations);
  EXPECT_GT(on.iterations, off.iterations);  // it did restart
  EXPECT_LT(on.rms, off.rms);
  EXPECT_LT(on.points_mm, off.points_mm);
}

TEST(Convergence, OptionsAreChecked) {
  std::string why;
  TrackOptions o;
  EXPECT_TRUE(o.check(&why)) << why;
  o.extra_iterations = -1;
  EXPECT_FALSE(o.check(&why));
  o = TrackOptions();
  o.extra_decrease = 0;
  EXPECT_FALSE(o.check(&why));
  o = TrackOptions();
  o.gn_restart_ratio = 1.0;  // would restart every frame
  EXPECT_FALSE(o.check(&why));
  o = TrackOptions();
  o.seed_restart_ratio = 0.9;  // would restart every frame
  EXPECT_FALSE(o.check(&why));
  EXPECT_NE(why.find("seed_restart_ratio"), std::string::npos);
  o.seed_restart_ratio = 0;  // off
  EXPECT_TRUE(o.check(&why)) << why;
}

}  // namespace
