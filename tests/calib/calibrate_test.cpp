// Calibration on synthetic detections of a known rig: recovers the truth, beats or matches the
// stereoCalibrate baseline, and refuses bad input with a clear reason.
#include "calib/calibrate.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <map>
#include <random>

#include "calib/refine.hpp"
#include "tests/calib/synth_util.hpp"

namespace mother::calib {
namespace {

struct Outcome {
  base::Status status;
  CalibResult result;
};

// The synthetic rigs have tangential distortion: these tests estimate the full model (p1, p2
// free: the default, see CalibOptions::estimate_tangential).
CalibOptions full_model() {
  CalibOptions o;
  EXPECT_TRUE(o.estimate_tangential);
  o.border_px = 0;  // synthetic corners are exact projections: a tag cut by the edge is fine
  // Their noise is the same at every incidence and size, unlike a detector's: keep every
  // sighting at full weight (what max_incidence_deg and full_weight_side_px correct for is
  // absent here; they cost these scenes 0.05° of pose, measured).
  o.max_incidence_deg = 90;
  o.full_weight_side_px = 0;
  return o;
}

Outcome run(const std::vector<FrameTags>& frames, const TargetLayout& layout, const Rig& rig,
            const CalibOptions& opt = full_model(), const Rig* intr = nullptr) {
  Outcome r;
  r.status = calibrate(frames, layout, rig.image_size, rig.split, opt, &r.result, intr);
  return r;
}

TEST(Calibrate, RecoversKnownRigFromNoisyCorners) {
  for (double angle : {40.0, 45.0, 50.0}) {
    Rig truth = synth::make_rig(angle);
    TargetLayout layout = synth::make_layout();
    synth::Scene scene = synth::make_scene(truth, layout, 40, 0.05, 11 + unsigned(angle));
    CalibOptions opt = full_model();
    opt.baseline = true;  // compared below
    Outcome r = run(scene.frames, layout, truth, opt);
    ASSERT_TRUE(r.status.ok()) << r.status.message;
    const Rig& got = r.result.rig;
    SCOPED_TRACE("angle " + std::to_string(angle));
    // A 100 mm target at ~560 mm spans a fifth of the frame: intrinsics are only moderately
    // observable, so the bounds are those of this geometry at 0.05 px corner noise.
    EXPECT_LT(got.rms_all_px, 0.07);
    EXPECT_GT(got.rms_all_px, 0.03);  // the noise is 0.05 px: a lower figure would be overfitting
    EXPECT_LT(synth::angle_deg(got.mirror_normal, truth.mirror_normal), 0.15);
    EXPECT_NEAR(got.mirror_distance_mm, truth.mirror_distance_mm, 0.5);
    EXPECT_NEAR(got.K(0, 0) / truth.K(0, 0), 1, 0.0015);
    EXPECT_NEAR(got.K(1, 1) / truth.K(1, 1), 1, 0.0015);
    EXPECT_NEAR(got.K(0, 2), truth.K(0, 2), 2.0);
    EXPECT_NEAR(got.K(1, 2), truth.K(1, 2), 2.0);
    ASSERT_GE(r.result.frames.size(), 30u);
    for (const FrameResult& f : r.result.frames) {
      double rot, t;
      synth::pose_error(f.camera_from_target, scene.camera_from_target[f.index], &rot, &t);
      EXPECT_LT(rot, 0.2);
      EXPECT_LT(t, 1.5);
      Eigen::Matrix4d head = scene.camera_from_target[f.index] * layout.target_from_head;
      synth::pose_error(f.camera_from_head, head, &rot, &t);
      EXPECT_LT(t, 2.0);  // 40–60 mm lever arm from the target to the head origin
    }
    EXPECT_GT(r.result.coverage_direct, 0.05);
    EXPECT_GT(r.result.coverage_mirror, 0.05);
    // Triangulated test points through the calibrated rig.
    double sum = 0;
    int n = 0;
    for (int i = 0; i < 200; ++i) {
      Eigen::Vector3d x(-80 + 0.4 * i, -30 + 0.3 * (i % 50), 540 + 0.2 * i);
      Rig::Projection p = truth.project(x);
      if (!p.direct_valid || !p.mirror_valid) continue;
      Rig::Triangulation t = got.triangulate(p.direct, p.mirror);
      sum += (t.x_in_camera - x).squaredNorm();
      ++n;
    }
    ASSERT_GT(n, 50);
    EXPECT_LT(std::sqrt(sum / n), 1.5);  // the mirror normal dominates: 0.1° ≈ 1 mm here
    // The baseline ran on the same detections and did not beat us on the mirror.
    ASSERT_TRUE(r.result.baseline.ok) << r.result.baseline.why;
    // (Frames with tags in both views once oblique sightings are out: 17 of 40 at 50°.)
    EXPECT_GT(r.result.baseline.frames, 12);
    const double base_angle =
        synth::angle_deg(r.result.baseline.implied_normal, truth.mirror_normal);
    EXPECT_LT(synth::angle_deg(got.mirror_normal, truth.mirror_normal), base_angle + 1e-3);
  }
}

TEST(Calibrate, ExactCornersGiveTheExactRig) {
  Rig truth = synth::make_rig(45);
  TargetLayout layout = synth::make_layout();
  synth::Scene scene = synth::make_scene(truth, layout, 12, 0.0, 21);
  CalibOptions opt = full_model();
  opt.baseline = false;
  Outcome r = run(scene.frames, layout, truth, opt);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  EXPECT_LT(r.result.rig.rms_all_px, 1e-6);
  EXPECT_LT(synth::angle_deg(r.result.rig.mirror_normal, truth.mirror_normal), 1e-5);
  EXPECT_NEAR(r.result.rig.mirror_distance_mm, truth.mirror_distance_mm, 1e-4);
  EXPECT_NEAR(r.result.rig.K(0, 2), truth.K(0, 2), 1e-4);
}

// Every tag seen a little small, more so in the mirror, and differently by how its corners were
// measured (a webcam's sharpening under a blur, as on rendered webcam sessions): without the
// edge bias the mirror tilts; with it, each bias is found and the rig is the true one again.
TEST(Calibrate, EachViewsEdgeBiasIsFoundFromTheLayout) {
  Rig truth = synth::make_rig(45);
  TargetLayout layout = synth::make_layout();
  synth::Scene scene = synth::make_scene(truth, layout, 40, 0.02, 17);
  const double bias[2][2] = {{-0.06, -0.02}, {-0.09, -0.09}};  // [view][grid fit]
  for (FrameTags& f : scene.frames)
    for (TagDetection& t : f.tags) {
      const std::array<cv::Point2d, 4> c = t.corners;
      const int v = t.view == TagView::kMirror;
      t.grid_refined = v == 0 && t.id % 2 == 0;
      const double b = bias[v][t.grid_refined];
      for (int k = 0; k < 4; ++k)
        t.corners[k] = c[k] + b * detail::corner_bias_direction(c.data(), k);
    }
  CalibOptions off = full_model();
  off.fit_edge_bias = false;
  off.baseline = false;
  CalibOptions on = off;
  on.fit_edge_bias = true;
  Outcome a = run(scene.frames, layout, truth, off), b = run(scene.frames, layout, truth, on);
  ASSERT_TRUE(a.status.ok()) << a.status.message;
  ASSERT_TRUE(b.status.ok()) << b.status.message;
  const double err_off = synth::angle_deg(a.result.rig.mirror_normal, truth.mirror_normal);
  const double err_on = synth::angle_deg(b.result.rig.mirror_normal, truth.mirror_normal);
  std::printf(
      "tags small by 0.06 (border fit) / 0.02 (grid fit) px per side directly, 0.09 in the mirror: "
      "mirror normal off by %.4f deg (bias not fitted), %.4f deg (fitted: %+.4f / %+.4f, %+.4f "
      "px)\n",
      err_off, err_on, b.result.edge_bias_px[0][0], b.result.edge_bias_px[0][1],
      b.result.edge_bias_px[1][0]);
  EXPECT_NEAR(b.result.edge_bias_px[0][0], bias[0][0], 0.01);
  EXPECT_NEAR(b.result.edge_bias_px[0][1], bias[0][1], 0.01);
  EXPECT_NEAR(b.result.edge_bias_px[1][0], bias[1][0], 0.01);
  EXPECT_EQ(b.result.edge_bias_px[1][1], 0);  // no such corners
  EXPECT_EQ(a.result.edge_bias_px[0][0], 0);
  EXPECT_LT(err_on, 0.04);  // 0.03 measured; the corners' noise alone is 0.02 px
  EXPECT_GT(err_off, 4 * err_on);
  EXPECT_NEAR(b.result.rig.K(0, 2), truth.K(0, 2), 1.0);
}

// Sightings smeared by motion (their widest side's step much wider than the view's sharpest) have
// corners off in ways no per-view bias takes out; they weigh less (blur_weight_px), and the rig
// comes out as if they were not there.
TEST(Calibrate, BlurredSightingsWeighLess) {
  Rig truth = synth::make_rig(45);
  TargetLayout layout = synth::make_layout();
  synth::Scene scene = synth::make_scene(truth, layout, 40, 0.02, 23);
  std::mt19937 rng(3);
  std::normal_distribution<double> off(0, 0.25);
  int smeared = 0;
  for (FrameTags& f : scene.frames) {
    const bool blurred = f.index % 3 == 0;  // a third of the frames: the head moved fast
    for (TagDetection& t : f.tags) {
      t.edge_width_px = blurred ? 2.5 : 0.8;
      if (!blurred) continue;
      ++smeared;
      const double dx = off(rng), dy = off(rng);  // the whole tag off, and shrunk
      const std::array<cv::Point2d, 4> c = t.corners;
      for (int k = 0; k < 4; ++k)
        t.corners[k] =
            c[k] + cv::Point2d(dx, dy) - 0.2 * detail::corner_bias_direction(c.data(), k);
    }
  }
  ASSERT_GT(smeared, 20);
  CalibOptions off_opt = full_model(), on = full_model();
  off_opt.baseline = on.baseline = false;
  off_opt.blur_weight_px = 0;
  on.blur_weight_px = 0.25;
  Outcome a = run(scene.frames, layout, truth, off_opt), b = run(scene.frames, layout, truth, on);
  ASSERT_TRUE(a.status.ok()) << a.status.message;
  ASSERT_TRUE(b.status.ok()) << b.status.message;
  const double err_off = synth::angle_deg(a.result.rig.mirror_normal, truth.mirror_normal);
  const double err_on = synth::angle_deg(b.result.rig.mirror_normal, truth.mirror_normal);
  std::printf(
      "a third of the frames smeared: mirror normal off by %.4f deg at full weight, "
      "%.4f deg weighted by blur\n",
      err_off, err_on);
  EXPECT_LT(err_on, 0.07);  // 0.053 measured
  EXPECT_GT(err_off, 3 * err_on);
}

// Sightings the detector flags as partly hidden (TagDetection::occluded) are left out and
// counted: flagged tags with one side 0.6 px off do not touch the exact rig.
TEST(Calibrate, TagsFlaggedPartlyHiddenAreLeftOut) {
  Rig truth = synth::make_rig(45);
  TargetLayout layout = synth::make_layout();
  synth::Scene scene = synth::make_scene(truth, layout, 12, 0.0, 21);
  int flagged = 0;
  for (FrameTags& f : scene.frames)
    for (TagDetection& t : f.tags)
      if ((t.id + f.index) % 5 == 0) {
        t.occluded = true;
        t.occluded_why = "test";
        t.corners[1].x -= 0.6, t.corners[2].x -= 0.6;
        ++flagged;
      }
  ASSERT_GT(flagged, 10);
  CalibOptions opt = full_model();
  opt.baseline = false;
  Outcome r = run(scene.frames, layout, truth, opt);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  EXPECT_EQ(r.result.tags_occluded, flagged);
  EXPECT_LT(r.result.rig.rms_all_px, 1e-6);
  EXPECT_NEAR(r.result.rig.K(0, 2), truth.K(0, 2), 1e-4);
}

TEST(Calibrate, FixedIntrinsicsStayFixed) {
  Rig truth = synth::make_rig(45);
  TargetLayout layout = synth::make_layout();
  synth::Scene scene = synth::make_scene(truth, layout, 5, 0.1, 3);
  Outcome r = run(scene.frames, layout, truth, {}, &truth);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  EXPECT_DOUBLE_EQ(r.result.rig.K(0, 0), truth.K(0, 0));
  EXPECT_DOUBLE_EQ(r.result.rig.dist[0], truth.dist[0]);
  EXPECT_LT(synth::angle_deg(r.result.rig.mirror_normal, truth.mirror_normal), 0.2);
}

TEST(Calibrate, RejectsFramesWithTooFewTagsOrLargeResiduals) {
  Rig truth = synth::make_rig(45);
  TargetLayout layout = synth::make_layout();
  synth::Scene scene = synth::make_scene(truth, layout, 30, 0.05, 5);
  // Frame 3: only one direct tag left. Frame 7: mirror corners displaced by 12 px (a bad frame).
  auto& f3 = scene.frames[3].tags;
  int direct_seen = 0;
  std::vector<TagDetection> kept;
  for (const TagDetection& t : f3)
    if (t.view != TagView::kDirect || direct_seen++ < 1) kept.push_back(t);
  f3 = kept;
  for (TagDetection& t : scene.frames[7].tags)
    if (t.view == TagView::kMirror)
      for (auto& c : t.corners) c += cv::Point2d(10, -6);
  Outcome r = run(scene.frames, layout, truth);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  std::map<int, std::string> why;
  for (const Rejection& j : r.result.rejected) why[j.index] = j.why;
  ASSERT_TRUE(why.count(3));
  EXPECT_NE(why[3].find("too few tags"), std::string::npos) << why[3];
  ASSERT_TRUE(why.count(7));
  EXPECT_NE(why[7].find("large residual"), std::string::npos) << why[7];
  EXPECT_LT(synth::angle_deg(r.result.rig.mirror_normal, truth.mirror_normal), 0.2);
  EXPECT_LT(r.result.rig.rms_all_px, 0.08);
}

TEST(Calibrate, BadInputIsRefusedWithAReason) {
  Rig truth = synth::make_rig(45);
  TargetLayout layout = synth::make_layout();
  synth::Scene scene = synth::make_scene(truth, layout, 20, 0.1, 9);
  auto expect_refused = [&](const std::vector<FrameTags>& frames, const std::string& needle,
                            const TargetLayout& L) {
    Outcome r = run(frames, L, truth);
    EXPECT_FALSE(r.status.ok());
    EXPECT_EQ(r.status.exit_code(), 2) << r.status.message;
    EXPECT_NE(r.status.message.find(needle), std::string::npos) << r.status.message;
  };
  // No tags at all.
  std::vector<FrameTags> empty = scene.frames;
  for (auto& f : empty) f.tags.clear();
  expect_refused(empty, "no AprilTags", layout);
  // Tags only in the direct view.
  std::vector<FrameTags> direct_only = scene.frames;
  for (auto& f : direct_only)
    std::erase_if(f.tags, [](const TagDetection& t) { return t.view == TagView::kMirror; });
  expect_refused(direct_only, "mirror view is empty or the split is wrong", layout);
  // One pose repeated.
  std::vector<FrameTags> still(10, scene.frames[0]);
  for (int i = 0; i < 10; ++i) still[i].index = i;
  expect_refused(still, "degenerate", layout);
  // A layout that knows none of the ids.
  TargetLayout other = TargetLayout::grid(2, 2, 12, 4, 100);
  expect_refused(scene.frames, "wrong layout", other);
  // Every tag flagged partly hidden (a target printed without its white margin): said so.
  std::vector<FrameTags> hidden = scene.frames;
  for (auto& f : hidden)
    for (auto& t : f.tags) t.occluded = true;
  expect_refused(hidden, "flagged partly hidden", layout);
}

// Small and foreshortened tags weigh less (∝ side² below full_weight_side_px); tags seen more
// obliquely than max_incidence_deg are dropped, in either view, keeping obj/px/ids in step.
TEST(Calibrate, SmallTagsWeighLessAndObliqueOnesAreDropped) {
  CalibOptions o;
  o.full_weight_side_px = 40;
  const cv::Point2d big[4] = {{0, 0}, {50, 0}, {50, 45}, {0, 45}};
  const cv::Point2d thin[4] = {{0, 0}, {50, 0}, {50, 20}, {0, 20}};
  EXPECT_DOUBLE_EQ(detail::tag_weight(o, big), 1);
  EXPECT_NEAR(detail::tag_weight(o, thin), 0.25, 1e-12);
  o.full_weight_side_px = 0;
  EXPECT_DOUBLE_EQ(detail::tag_weight(o, thin), 1);

  const Rig rig = synth::make_rig(45);
  const TargetLayout layout = synth::make_layout(true);
  detail::Params p{};
  p.n[0] = rig.mirror_normal.x(), p.n[1] = rig.mirror_normal.y(), p.n[2] = rig.mirror_normal.z();
  p.d = rig.mirror_distance_mm;
  // One frame sighting every tag in both views, at a pose turned 0, 40 and 75 deg about the
  // vertical: the count of tags kept must fall as the incidence grows, and match a direct count.
  for (double yaw : {0.0, 40.0, 75.0}) {
    detail::WorkFrame f;
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    T.topLeftCorner<3, 3>() =
        Eigen::AngleAxisd(yaw * M_PI / 180, Eigen::Vector3d::UnitY()).matrix();
    T.block<3, 1>(0, 3) = Eigen::Vector3d(-60, 0, 550);
    detail::pose_to_params(T, f.pose);
    int expect_kept = 0;
    for (int v = 0; v < 2; ++v)
      for (const TagGeometry& g : layout.tags) {
        f.ids[v].push_back(g.id);
        f.grid[v].push_back(0);
        f.width[v].push_back(0);
        for (int k = 0; k < 4; ++k) {
          const Eigen::Vector3d& x = g.corners_in_target[k];
          f.obj[v].emplace_back(x.x(), x.y(), x.z());
          f.px[v].emplace_back(k, v);
        }
        Eigen::Vector3d c = Eigen::Vector3d::Zero();
        for (const Eigen::Vector3d& x : g.corners_in_target) c += x / 4;
        Eigen::Vector3d cc = (T * c.homogeneous()).head<3>(),
                        n = T.topLeftCorner<3, 3>() * g.normal();
        if (v == 1) cc = rig.reflect(cc), n -= 2 * rig.mirror_normal.dot(n) * rig.mirror_normal;
        expect_kept += std::abs(n.dot(cc.normalized())) >= std::cos(60 * M_PI / 180);
      }
    std::vector<detail::WorkFrame> frames{f};
    const int before = int(f.ids[0].size() + f.ids[1].size());
    const int dropped = detail::drop_oblique_tags(p, layout, 60, &frames);
    const detail::WorkFrame& g = frames[0];
    EXPECT_EQ(before - dropped, expect_kept) << "yaw " << yaw;
    for (int v = 0; v < 2; ++v) {
      EXPECT_EQ(g.obj[v].size(), 4 * g.ids[v].size());
      EXPECT_EQ(g.px[v].size(), 4 * g.ids[v].size());
    }
    if (yaw == 75.0) EXPECT_GT(dropped, 0);
  }
}

TEST(Calibrate, MirrorFromPosesInvertsTheReflection) {
  Rig rig = synth::make_rig(44);
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).matrix();
  T.block<3, 1>(0, 3) = Eigen::Vector3d(-50, 10, 560);
  Eigen::Matrix4d S = Eigen::Vector4d(1, -1, 1, 1).asDiagonal();
  Eigen::Matrix4d reflected = rig.reflection() * T * S;  // proper: det(D) det(S) = +1
  Eigen::Vector3d n;
  double d;
  ASSERT_TRUE(mirror_from_poses(T, reflected, &n, &d));
  EXPECT_LT((n - rig.mirror_normal).norm(), 1e-9);
  EXPECT_NEAR(d, rig.mirror_distance_mm, 1e-9);
}

}  // namespace
}  // namespace mother::calib
