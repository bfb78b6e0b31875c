// The calibration's own precision estimate (CalibResult::uncertainty) against the scatter of
// repeated sessions, and the intrinsics-only (grid session) path: its rig file, and a mirror rig
// calibrated on top of it with the baseline held to the same intrinsics.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>

#include "calib/calibrate.hpp"
#include "tests/calib/synth_util.hpp"

namespace mother::calib {
namespace {

CalibOptions synthetic_options() {
  CalibOptions o;
  o.border_px = 0;  // exact projections: a tag cut by the edge is fine
  o.max_incidence_deg = 90;
  o.full_weight_side_px = 0;
  o.baseline = false;
  return o;
}

TEST(Precision, PredictsTheScatterOfRepeatedSessions) {
  const Rig truth = synth::make_rig(45);
  const TargetLayout layout = synth::make_layout();
  double e_cx = 0, e_cy = 0, e_n = 0, p_cx = 0, p_cy = 0, p_n = 0;
  const int runs = 8;
  for (int s = 0; s < runs; ++s) {
    synth::Scene scene = synth::make_scene(truth, layout, 30, 0.05, 100 + s);
    CalibResult r;
    ASSERT_TRUE(
        calibrate(scene.frames, layout, truth.image_size, truth.split, synthetic_options(), &r)
            .ok());
    ASSERT_TRUE(r.uncertainty.ok);
    EXPECT_NEAR(r.uncertainty.sigma_px, 0.05, 0.01);  // the noise put in
    e_cx += std::pow(r.rig.K(0, 2) - truth.K(0, 2), 2);
    e_cy += std::pow(r.rig.K(1, 2) - truth.K(1, 2), 2);
    e_n += std::pow(synth::angle_deg(r.rig.mirror_normal, truth.mirror_normal), 2);
    p_cx += std::pow(r.uncertainty.intr_std[2], 2);
    p_cy += std::pow(r.uncertainty.intr_std[3], 2);
    p_n += std::pow(r.uncertainty.mirror_normal_std_deg, 2);
  }
  // Over 8 sessions the observed RMS error scatters by ~25 % about the true σ: within 2× of the
  // prediction, or the covariance is wrong (a missing σ̂ scaling is 20× off, a wrong block 100×).
  auto ratio = [&](double e, double p) { return std::sqrt(e / runs) / std::sqrt(p / runs); };
  std::printf("observed / predicted: cx %.2f, cy %.2f, mirror normal %.2f\n", ratio(e_cx, p_cx),
              ratio(e_cy, p_cy), ratio(e_n, p_n));
  for (double q : {ratio(e_cx, p_cx), ratio(e_cy, p_cy), ratio(e_n, p_n)}) {
    EXPECT_GT(q, 0.5);
    EXPECT_LT(q, 2.0);
  }
}

TEST(Precision, OptionsAcceptFramesSeenOnlyDirectly) {
  CalibOptions o;
  o.min_tags_mirror = 0;
  std::string why;
  EXPECT_TRUE(o.check(&why)) << why;
  o.min_tags_mirror = -1;
  EXPECT_FALSE(o.check(&why));
  EXPECT_NE(why.find("min_tags_mirror"), std::string::npos) << why;
}

// A session with frames seen only directly (min_tags_mirror = 0): they join our refinement,
// and the two-camera baseline leaves them out instead of failing (it gave NaN for every figure).
TEST(Precision, BaselineLeavesOutFramesSeenInOneViewOnly) {
  const Rig truth = synth::make_rig(45);
  const TargetLayout layout = synth::make_layout();
  synth::Scene scene = synth::make_scene(truth, layout, 24, 0.05, 7);
  int both = 0;
  for (size_t i = 0; i < scene.frames.size(); ++i) {
    if (i % 3 == 0) {  // a third of the frames: the mirror view sees nothing
      auto& tags = scene.frames[i].tags;
      tags.erase(std::remove_if(tags.begin(), tags.end(),
                                [](const TagDetection& t) { return t.view == TagView::kMirror; }),
                 tags.end());
    } else {
      ++both;
    }
  }
  CalibOptions o = synthetic_options();
  o.min_tags_mirror = 0;
  o.baseline = true;
  CalibResult r;
  ASSERT_TRUE(calibrate(scene.frames, layout, truth.image_size, truth.split, o, &r).ok());
  EXPECT_EQ(r.frames.size(), 24u);  // ours uses them all
  ASSERT_TRUE(r.baseline.ok) << r.baseline.why;
  EXPECT_EQ(r.baseline.frames, both);
  EXPECT_TRUE(std::isfinite(r.baseline.rms_px)) << r.baseline.rms_px;
  EXPECT_LT(r.baseline.rms_px, 0.2);
  EXPECT_TRUE(r.baseline.implied_normal.allFinite());
  EXPECT_LT(synth::angle_deg(r.baseline.implied_normal, truth.mirror_normal), 1.0);
}

// A session where only 3 frames see a tag in both views (the bevel tags are seen only directly
// elsewhere): cv::stereoCalibrate alone would fit both cameras to those 3 frames' few tags
// (on rendered sessions, 0.8–19 mm off). The baseline fits stereoCalibrate's objective to all
// corners, and, its model containing ours, fits them at least as well as we do.
TEST(Precision, BaselineFitsAllCornersNotOnlyTheTagsSeenInBothViews) {
  const Rig truth = synth::make_rig(45);
  const TargetLayout layout = synth::make_layout(/*bevel=*/true);
  synth::Scene scene = synth::make_scene(truth, layout, 30, 0.05, 9);
  int common_frames = 0;
  for (size_t i = 0; i < scene.frames.size(); ++i) {
    auto& tags = scene.frames[i].tags;
    std::set<int> direct;
    for (const TagDetection& t : tags)
      if (t.view == TagView::kDirect) direct.insert(t.id);
    bool common = false;
    for (const TagDetection& t : tags) common |= t.view == TagView::kMirror && direct.count(t.id);
    if (common && common_frames < 3) {
      ++common_frames;
      continue;
    }
    tags.erase(std::remove_if(tags.begin(), tags.end(),
                              [&](const TagDetection& t) {
                                return t.view == TagView::kMirror && direct.count(t.id);
                              }),
               tags.end());
  }
  ASSERT_EQ(common_frames, 3);
  CalibOptions o = synthetic_options();
  o.baseline = true;
  CalibResult r;
  ASSERT_TRUE(calibrate(scene.frames, layout, truth.image_size, truth.split, o, &r).ok());
  ASSERT_TRUE(r.baseline.ok) << r.baseline.why;
  std::printf(
      "baseline (%s): %d frames, RMS %.4f px (ours %.4f), principal point %.2f px off, "
      "mirror normal %.3f deg off\n",
      r.baseline.method.c_str(), r.baseline.frames, r.baseline.rms_px, r.rig.rms_all_px,
      std::hypot(r.baseline.K1(0, 2) - truth.K(0, 2), r.baseline.K1(1, 2) - truth.K(1, 2)),
      synth::angle_deg(r.baseline.implied_normal, truth.mirror_normal));
  EXPECT_EQ(r.baseline.frames, int(r.frames.size()));  // every frame, not the 3 with common tags
  EXPECT_LE(r.baseline.rms_px, r.rig.rms_all_px + 1e-9);
  EXPECT_NEAR(r.baseline.K1(0, 2), truth.K(0, 2), 3.0);
  EXPECT_NEAR(r.baseline.K1(1, 2), truth.K(1, 2), 3.0);
  EXPECT_LT(synth::angle_deg(r.baseline.implied_normal, truth.mirror_normal), 0.5);
}

// A flat grid, and the bite-plane object whose mirror sightings become reflected
// targets: intrinsics without any mirror unknowns.
TEST(IntrinsicsOnly, RecoversTheLensFromEitherTarget) {
  const Rig truth = synth::make_rig(45);
  for (bool grid : {true, false}) {
    SCOPED_TRACE(grid ? "grid" : "bite-plane object");
    const TargetLayout layout = grid ? TargetLayout::grid(4, 5, 25, 6.25) : synth::make_layout();
    synth::Scene scene = synth::make_scene(truth, layout, 40, 0.05, grid ? 7 : 8);
    CalibOptions o = synthetic_options();
    o.intrinsics_only = true;
    o.baseline = true;
    CalibResult r;
    base::Status s = calibrate(scene.frames, layout, truth.image_size, truth.split, o, &r);
    ASSERT_TRUE(s.ok()) << s.message;
    EXPECT_TRUE(r.rig.intrinsics_only);
    // One small plane (the grid) pins the lens less than two faces and a bevel do.
    const double f_tol = grid ? 0.003 : 0.0015, c_tol = grid ? 3.0 : 2.0;
    EXPECT_NEAR(r.rig.K(0, 0) / truth.K(0, 0), 1, f_tol);
    EXPECT_NEAR(r.rig.K(1, 1) / truth.K(1, 1), 1, f_tol);
    EXPECT_NEAR(r.rig.K(0, 2), truth.K(0, 2), c_tol);
    EXPECT_NEAR(r.rig.K(1, 2), truth.K(1, 2), c_tol);
    EXPECT_LT(r.rig.rms_all_px, 0.07);
    ASSERT_TRUE(r.baseline.ok) << r.baseline.why;
    if (r.corners_mirror == 0)  // no mirror sightings at all: the single-camera baseline
      EXPECT_NE(r.baseline.method.find("calibrateCamera"), std::string::npos);
    if (!grid) EXPECT_GT(r.corners_mirror, 100);  // mirror sightings used, as reflected targets
    // Only real target poses are reported, one per frame at most.
    EXPECT_LE(r.frames.size(), scene.frames.size());
    for (const FrameResult& f : r.frames) {
      double rot, t;
      synth::pose_error(f.camera_from_target, scene.camera_from_target[f.index], &rot, &t);
      EXPECT_LT(rot, grid ? 0.8 : 0.3);
    }
  }
}

TEST(IntrinsicsOnly, TheCommittedGridLayoutIsTheGridItSaysItIs) {
  TargetLayout L;
  const std::string p = std::string(MOTHER_SOURCE_DIR) + "/fixtures/grid.yaml";
  base::Status s = TargetLayout::load(p, &L);
  ASSERT_TRUE(s.ok()) << s.message;
  const TargetLayout g =
      TargetLayout::grid(4, 5, 25, 6.25);  // mother target --grid 4x5 --tag-mm 25
  ASSERT_EQ(L.tags.size(), g.tags.size());
  EXPECT_EQ(L.planes().size(), 1u);
  for (size_t i = 0; i < g.tags.size(); ++i)
    for (int k = 0; k < 4; ++k)
      EXPECT_LT((L.tags[i].corners_in_target[k] - g.tags[i].corners_in_target[k]).norm(), 1e-9);
}

TEST(IntrinsicsOnly, FileServesOnlyAsFixedIntrinsicsAndTheBaselineKeepsThem) {
  const Rig truth = synth::make_rig(45);
  const TargetLayout layout = synth::make_layout();
  CalibOptions o = synthetic_options();
  o.intrinsics_only = true;
  CalibResult k;
  synth::Scene grid = synth::make_scene(truth, TargetLayout::grid(4, 5, 25, 6.25), 40, 0.05, 9);
  ASSERT_TRUE(calibrate(grid.frames, TargetLayout::grid(4, 5, 25, 6.25), truth.image_size,
                        truth.split, o, &k)
                  .ok());
  const std::string path =
      (std::filesystem::temp_directory_path() / "mother_intrinsics_only_test.yaml").string();
  ASSERT_TRUE(k.rig.save(path).ok());
  Rig loaded;
  base::Status refused = Rig::load(path, &loaded);
  EXPECT_FALSE(refused.ok());
  EXPECT_NE(refused.message.find("intrinsics only"), std::string::npos) << refused.message;
  EXPECT_NE(refused.message.find(path), std::string::npos) << refused.message;
  ASSERT_TRUE(Rig::load(path, &loaded, /*allow_intrinsics_only=*/true).ok());
  std::filesystem::remove(path);
  EXPECT_TRUE(loaded.intrinsics_only);
  EXPECT_NEAR(loaded.K(0, 2), k.rig.K(0, 2), 1e-9);

  // The bite-plane session on top: the mirror is calibrated, the baseline gets the same lens.
  synth::Scene scene = synth::make_scene(truth, layout, 40, 0.05, 10);
  CalibOptions m = synthetic_options();
  m.baseline = true;
  CalibResult r;
  ASSERT_TRUE(calibrate(scene.frames, layout, truth.image_size, truth.split, m, &r, &loaded).ok());
  EXPECT_FALSE(r.rig.intrinsics_only);
  EXPECT_LT(synth::angle_deg(r.rig.mirror_normal, truth.mirror_normal), 0.15);
  ASSERT_TRUE(r.baseline.ok) << r.baseline.why;
  for (int i : {0, 1}) EXPECT_NEAR(r.baseline.K1(i, i), loaded.K(i, i), 1e-9);
  EXPECT_NEAR(r.baseline.K1(0, 2), loaded.K(0, 2), 1e-9);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(r.baseline.dist1[i], loaded.dist[i], 1e-12);
  // Fixed intrinsics have no precision of their own; the mirror's is still estimated.
  ASSERT_TRUE(r.uncertainty.ok);
  EXPECT_EQ(r.uncertainty.intr_std[2], 0);
  EXPECT_GT(r.uncertainty.mirror_normal_std_deg, 0);
}

}  // namespace
}  // namespace mother::calib
