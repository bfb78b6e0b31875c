// The fit on single fixture frames: from a perturbed start, Gauss–Newton and the dichotomic
// descent reach the oracle's error and the true posture/pose; the Jacobian matches numbers.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>

#include "tests/tracker/tracker_fixture_util.hpp"
#include "tracker/evaluation.hpp"
#include "tracker/fitter.hpp"

namespace {

using namespace mother;
using namespace mother::tracker;
using tracker_test::inputs;
using tracker_test::truth_frame;

// Start: neutral parameters, the true pose turned by 2° about the head's origin and moved 3 mm
// (more than a frame's head motion).
FitState perturbed(const model::TruthFrame& t) {
  FitState s = neutral_state(t);
  s.camera_from_head =
      apply_twist(Eigen::Vector3d(0.02, -0.025, 0.015), Eigen::Vector3d(2.0, -1.5, 2.0),
                  s.camera_from_head, s.camera_from_head.translation());
  return s;
}

TEST(Fit, GaussNewtonReachesTheOracleOnAnOpenJawFrame) {
  const auto& in = inputs();
  TrackOptions opt;
  if (std::getenv("TRK_LEVELS")) opt.levels = std::atoi(std::getenv("TRK_LEVELS"));
  if (std::getenv("TRK_TEX")) opt.textures = std::atoi(std::getenv("TRK_TEX"));
  if (std::getenv("TRK_PRIOR")) opt.param_prior = std::atof(std::getenv("TRK_PRIOR"));
  if (std::getenv("TRK_IT")) opt.max_iterations = std::atoi(std::getenv("TRK_IT"));
  FrameFitter fit(in.model, in.mesh, in.textures, in.rig, opt);
  const int idx = 22;  // [a], jaw open
  const model::TruthFrame& t = truth_frame(idx);
  fit.set_frame(tracker_test::fixture_frames("apa-ipi-upu.mkv")[idx]);
  FitState oracle = oracle_state(in.model, t), neutral = neutral_state(t);
  const double rms_oracle = fit.evaluate(&oracle, true).rms;
  const double rms_neutral = fit.evaluate(&neutral, true).rms;
  // As in tracking: the previous frame's parameters, the pose perturbed (the fixture re-rendered
  // with 5 mm beads no longer lets gn reach the open jaw from neutral parameters in one frame).
  FitState s = perturbed(t);
  s.params = oracle_state(in.model, truth_frame(idx - 1)).params;
  const FitStats st = fit.fit_gn(&s);
  const TruthErrors e = truth_errors(in.model, s.params, s.camera_from_head, t);
  std::printf(
      "gn: rms %.2f (oracle %.2f, neutral %.2f) points %.3f mm rot %.3f deg trans %.3f mm,"
      " %d iterations\n",
      st.rms, rms_oracle, rms_neutral, e.points_rmse_mm, e.rot_err_deg, e.trans_err_mm,
      st.iterations);
  for (int k = 0; k < 6; ++k)
    std::printf("  p%d fit %.2f oracle %.2f\n", k, s.params[k], oracle.params[k]);
  // Issue 7's targets (measured 13 Dec, rigid face driving the pose: rms 5.92 vs oracle 6.07,
  // 0.25 mm, 0.20°, 0.41 mm; the joint cost gave 0.505°).
  EXPECT_LT(rms_oracle, rms_neutral);
  EXPECT_LT(st.rms, rms_oracle * 1.1);
  EXPECT_LT(e.points_rmse_mm, 0.8);
  EXPECT_LT(e.rot_err_deg, 0.5);
  EXPECT_LT(e.trans_err_mm, 1.0);
  EXPECT_NEAR(s.params[model::kJawOpening], oracle.params[model::kJawOpening], 0.6);
}

// At rest (lips closed, jaw up: a posture outside the 34 of the corpus, its parameters 2–4 SD
// from the mean) the weaker prior at the finest level (TrackOptions::param_prior_finest) lets the
// fit reach it; the coarse levels' prior alone held it towards the mean posture.
TEST(Fit, WeakerFinestPriorReachesTheRestPosture) {
  const auto& in = inputs();
  const int idx = 10;  // rest, before [apa]
  const model::TruthFrame& t = truth_frame(idx);
  const cv::Mat& frame = tracker_test::fixture_frames("apa-ipi-upu.mkv")[idx];
  double err[2];
  for (int k = 0; k < 2; ++k) {
    TrackOptions opt;
    if (k == 0) opt.param_prior_finest = opt.param_prior;  // one prior at every level
    FrameFitter fit(in.model, in.mesh, in.textures, in.rig, opt);
    fit.set_frame(frame);
    FitState s = perturbed(t);
    s.params = oracle_state(in.model, truth_frame(idx - 1)).params;
    for (int pass = 0; pass < 3; ++pass) fit.fit_gn(&s);  // as over a few still frames
    err[k] = truth_errors(in.model, s.params, s.camera_from_head, t).points_rmse_mm;
  }
  std::printf("rest frame %d: points %.3f mm with one prior, %.3f with the finest's weaker\n", idx,
              err[0], err[1]);
  EXPECT_LT(err[1], 0.9 * err[0]);
}

// A fitter (method as in opt) holding the fixture's frame idx.
std::unique_ptr<FrameFitter> fitter_on(int idx, const TrackOptions& opt) {
  const auto& in = inputs();
  auto fit = std::make_unique<FrameFitter>(in.model, in.mesh, in.textures, in.rig, opt);
  fit->set_frame(tracker_test::fixture_frames("apa-ipi-upu.mkv")[size_t(idx)]);
  return fit;
}

TEST(Fit, SeedDescentImprovesFromNeutral) {
  TrackOptions opt;
  opt.method = Method::kSeed;
  const int idx = 22;
  const auto seed_fit = fitter_on(idx, opt);
  FrameFitter& fit = *seed_fit;
  FitState s = perturbed(truth_frame(idx));
  FitState start = s;
  const double before = fit.evaluate(&start, true).rms;
  const FitStats st = fit.fit_seed(&s);
  std::printf("seed: rms %.2f -> %.2f, %d evaluations\n", before, st.rms, st.iterations);
  EXPECT_LT(st.rms, before * 0.95);
  EXPECT_LE(st.iterations, opt.seed_max_evaluations + 1);
}

// Time to target (`mother track --seed-target`): with gn's RMS as its target, seed stops as soon
// as it gets there — at or below the target, in fewer evaluations than its own convergence —
// and an unreachable target (0.5 grey levels) leaves the descent as it was.
TEST(Fit, SeedStopsAtItsTargetRms) {
  TrackOptions opt;
  opt.method = Method::kSeed;
  const int idx = 22;
  const auto seed_fit = fitter_on(idx, opt);
  FrameFitter& fit = *seed_fit;
  FitState g = perturbed(truth_frame(idx));
  g.params = oracle_state(inputs().model, truth_frame(idx - 1)).params;
  const FitState start = g;
  const double target = fitter_on(idx, TrackOptions{})->fit_gn(&g).rms;
  FitState full = start, unreachable = start, stopped = start;
  const FitStats f = fit.fit_seed(&full);
  fit.set_seed_target(0.5);
  const FitStats u = fit.fit_seed(&unreachable);
  fit.set_seed_target(target);
  const FitStats st = fit.fit_seed(&stopped);
  fit.set_seed_target(0);
  std::printf("seed to gn's rms %.3f: %.3f after %d evaluations (own convergence %.3f after %d)\n",
              target, st.rms, st.iterations, f.rms, f.iterations);
  ASSERT_LT(f.rms, target);  // else the target says nothing about stopping early
  EXPECT_LE(st.rms, target + 1e-6);
  EXPECT_TRUE(st.converged);
  EXPECT_LT(st.iterations, f.iterations);
  EXPECT_EQ(u.iterations, f.iterations);
  EXPECT_DOUBLE_EQ(u.rms, f.rms);
}

}  // namespace

namespace {
// The analytic gradient (what Gauss–Newton's normal equations are built from) against central
// differences of the cost, for every unknown, with an illumination model: its Jacobian has 14 +
// its shading terms columns (tracker/fitter_batch.hpp), the terms it does not have are held (a
// zero gradient, and the cost does not depend on them: the basis is 0).
void check_gradient(Illumination illumination) {
  const auto& in = inputs();
  TrackOptions opt;
  opt.levels = 1;
  opt.illumination = illumination;
  FrameFitter fit(in.model, in.mesh, in.textures, in.rig, opt);
  const int idx = 22;
  const model::TruthFrame& t = truth_frame(idx);
  fit.set_frame(tracker_test::fixture_frames("apa-ipi-upu.mkv")[idx]);
  FitState s = perturbed(t);
  s.params[model::kJawOpening] = 0.5;
  // Shading in both views.
  s.shade[0] = {0.05, -0.04, 0.02}, s.shade[1] = {-0.03, 0.06, 0.01};
  constexpr int kU = FrameFitter::kUnknowns;
  Eigen::Matrix<double, kU, 1> g;
  fit.robust_cost(s, 0, &g);
  Eigen::Matrix<double, kU, 1> numeric;
  // The fitter's rotations turn about the mean mesh vertex (tracker/fitter.hpp).
  Eigen::Vector3d pivot = Eigen::Vector3d::Zero();
  for (int i = 0; i < in.mesh.vertex_count(); ++i) pivot += in.mesh.vertex_mean.segment<3>(3 * i);
  pivot /= in.mesh.vertex_count();
  const double h[kU] = {0.02, 0.02,  0.02, 0.02,  0.02,  0.02,  1e-3,  1e-3, 1e-3,  0.1,   0.1,
                        0.1,  0.005, 0.2,  0.005, 0.005, 0.005, 0.005, 0.2,  0.005, 0.005, 0.005};
  for (int i = 0; i < kU; ++i) {
    auto at = [&](double d) {
      FitState x = s;
      if (i < 6) x.params[i] += d;
      Eigen::Vector3d w = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero();
      if (i >= 6 && i < 9) w[i - 6] = d;
      if (i >= 9 && i < 12) v[i - 9] = d;
      x.camera_from_head = apply_twist(w, v, s.camera_from_head, s.camera_from_head * pivot);
      if (i >= 12) {
        const size_t v = size_t(i - 12) / 5;
        const int k = (i - 12) % 5;
        if (k == 0) x.gain[v] += d;
        if (k == 1) x.offset[v] += d;
        if (k >= 2) x.shade[v][size_t(k - 2)] += d;
      }
      return fit.robust_cost(x, 0, nullptr);
    };
    const double hs = i >= 6 && i < 12 ? 5.0 : 1.0;
    const double num = (at(hs * h[i]) - at(-hs * h[i])) / (2 * hs * h[i]);
    std::printf("unknown %2d: analytic %10.4f numeric %10.4f\n", i, g[i], num);
    numeric[i] = num;
    // The illumination enters linearly: exact. Geometry: visibility flicker makes the cost
    // slightly rough, so the pose is compared as a direction below.
    if (i >= 12) {
      EXPECT_NEAR(g[i], num, 0.02 * std::abs(num) + 0.01) << "unknown " << i;
    }
    const int terms = illumination == Illumination::kNormals         ? 3
                      : illumination == Illumination::kImageGradient ? 2
                                                                     : 0;
    if (i >= 12 && (i - 12) % 5 >= 2 + terms) {
      EXPECT_EQ(g[i], 0.0) << "unknown " << i;  // a term the model does not have
    }
    if (i >= 12 && (i - 12) % 5 >= 2 && (i - 12) % 5 < 2 + terms) {
      EXPECT_GT(std::abs(num), 1e-3) << "unknown " << i;  // the term is in the cost
    }
  }
  // Rotations (about the fitter's pivot) and translations, each block as a direction (measured
  // 0.998 and 0.9999 on 13 Dec).
  for (int block : {6, 9}) {
    const Eigen::Vector3d ga = g.segment<3>(block), gn = numeric.segment<3>(block);
    EXPECT_GT(ga.dot(gn) / (ga.norm() * gn.norm()), 0.98) << "block " << block;
  }
}
TEST(Fit, AnalyticGradientMatchesFiniteDifferences) { check_gradient(Illumination::kGainOffset); }
TEST(Fit, AnalyticGradientMatchesWithAGainGradient) {
  check_gradient(Illumination::kImageGradient);
}
TEST(Fit, AnalyticGradientMatchesWithNormalShading) { check_gradient(Illumination::kNormals); }

// Samples weighed by how squarely they face their view (TrackOptions::facing_power): the
// weights change the robust cost (grazing samples count less), the options reject a negative
// power, and the fit with the default power still meets the targets (the test above).
TEST(Fit, FacingWeightsChangeTheCostAndAreChecked) {
  const auto& in = inputs();
  const int idx = 22;
  const model::TruthFrame& t = truth_frame(idx);
  const FitState s = perturbed(t);
  double cost[3];
  const double power[3] = {0, 1, 4};
  for (int k = 0; k < 3; ++k) {
    TrackOptions opt;
    opt.levels = 1;
    opt.facing_power = power[k];
    std::string why;
    ASSERT_TRUE(opt.check(&why)) << why;
    FrameFitter fit(in.model, in.mesh, in.textures, in.rig, opt);
    fit.set_frame(tracker_test::fixture_frames("apa-ipi-upu.mkv")[idx]);
    cost[k] = fit.robust_cost(s, 0, nullptr);
    std::printf("facing_power %.0f: robust cost %.4f\n", power[k], cost[k]);
    EXPECT_TRUE(std::isfinite(cost[k]));
  }
  EXPECT_GT(std::abs(cost[1] - cost[0]), 1e-3 * cost[0]);
  EXPECT_GT(std::abs(cost[2] - cost[1]), 1e-3 * cost[0]);
  TrackOptions bad;
  bad.facing_power = -1;
  std::string why;
  EXPECT_FALSE(bad.check(&why));
  EXPECT_NE(why.find("facing_power"), std::string::npos);
}
}  // namespace
