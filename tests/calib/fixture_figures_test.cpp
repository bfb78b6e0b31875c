// The issue's "Done when" figures on the committed calibration fixture (fixtures/calib.mkv +
// calib.truth.json, rendered by sim/ from fixtures/scenes/calib.yaml at σ = 2): calibration
// errors against the truth (each printed as got / issue threshold), ours at least as good as the
// two-free-cameras baseline in every figure, and detection finding the visible tags. Skipped
// (with a message) while the fixture is not there. Variants: scripts/calib-figures.sh.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "calib/calibrate.hpp"
#include "calib/frames.hpp"
#include "calib/report.hpp"
#include "calib/eval_corners.hpp"
#include "tests/calib/fixture_util.hpp"

namespace mother::calib {
namespace {

// MOTHER_CALIB_FIXTURES=DIR measures another rendering (calib.mkv, calib.truth.json in DIR).
const std::string kDir = std::getenv("MOTHER_CALIB_FIXTURES")
                             ? std::string(std::getenv("MOTHER_CALIB_FIXTURES")) + "/"
                             : std::string(MOTHER_SOURCE_DIR) + "/fixtures/";
const std::string kLayout = std::string(MOTHER_SOURCE_DIR) + "/fixtures/target.yaml";

bool have_fixture() {
  return std::filesystem::exists(kDir + "calib.mkv") &&
         std::filesystem::exists(kDir + "calib.truth.json") && std::filesystem::exists(kLayout);
}

nlohmann::json truth_json() {
  std::ifstream f(kDir + "calib.truth.json");
  return nlohmann::json::parse(f);
}

// The fixture's detections with the default detector, made once for the tests that share them
// (a pass over the recording costs seconds). `ok` false: the detection failed (message in why).
struct FixtureDetections {
  bool ok = false;
  std::string why;
  std::vector<FrameTags> frames;
  cv::Size size;
};
const FixtureDetections& fixture_detections() {
  static const FixtureDetections d = [] {
    FixtureDetections r;
    TagDetector det;
    const base::Status s =
        detect_recording(kDir + "calib.mkv", &det, nullptr, 0, &r.frames, &r.size);
    r.ok = s.ok(), r.why = s.message;
    return r;
  }();
  return d;
}

// One line per figure: what we got, the issue's threshold, the baseline.
void show(const char* what, double got, double threshold, double base) {
  std::printf("  %-34s got %8.4f  issue <= %6.3f %-4s  baseline %8.4f\n", what, got, threshold,
              got <= threshold ? "met" : "NOT", base);
}

TEST(FixtureFigures, CalibrationMeetsTheIssueWhereItCanAndBeatsTheBaseline) {
  if (!have_fixture()) GTEST_SKIP() << "fixtures/calib.mkv or calib.truth.json not rendered yet";
  TargetLayout layout;
  ASSERT_TRUE(TargetLayout::load(kLayout, &layout).ok());
  const FixtureDetections& d = fixture_detections();
  ASSERT_TRUE(d.ok) << d.why;
  const std::vector<FrameTags>& frames = d.frames;
  const cv::Size size = d.size;
  CalibResult res;
  CalibOptions with_baseline;
  with_baseline.baseline = true;  // the figures compare ours with it
  base::Status s = calibrate(frames, layout, size,
                             capture::SplitGeometry::halves(size.width, size.height),
                             with_baseline, &res);
  ASSERT_TRUE(s.ok()) << s.message;
  TruthFigures ours, base;
  s = compare_with_truth(kDir + "calib.truth.json", res, layout, &ours, &base);
  ASSERT_TRUE(s.ok()) << s.message;
  ASSERT_TRUE(base.ok);
  std::printf("%s", figures_table(ours, base).c_str());
  show("RMS reprojection, px", ours.rms_px, 0.3, base.rms_px);
  show("mirror normal, deg", ours.normal_deg, 0.1, base.normal_deg);
  show("mirror distance, mm", ours.distance_mm, 0.5, base.distance_mm);
  show("focal length, %", ours.focal_pct, 0.3, base.focal_pct);
  show("triangulated points RMS, mm", ours.points_rms_mm, 0.3, base.points_rms_mm);
  show("camera_from_head rotation RMS, deg", ours.head_rot_rms_deg, 0.2, base.head_rot_rms_deg);
  show("camera_from_head translation RMS, mm", ours.head_t_rms_mm, 0.5, base.head_t_rms_mm);
  std::printf("  coverage direct %.0f %%, mirror %.0f %%; principal point error %.2f px\n",
              100 * res.coverage_direct, 100 * res.coverage_mirror, ours.principal_px);
  // The session covers the views (the warning for narrow sessions is not raised).
  EXPECT_GE(res.coverage_direct, 0.5);
  EXPECT_GE(res.coverage_mirror, 0.3);
  EXPECT_GT(ours.points, 2500);
  EXPECT_GE(ours.frames, 90);  // 96 of 120: oblique sightings out leave some frames too thin
  // Met: the issue's thresholds (120-frame session, 4×4 sensor supersampling, p1 p2 estimated,
  // the 12-tag front panel).
  EXPECT_LE(ours.rms_px, 0.3);
  EXPECT_LE(ours.normal_deg, 0.1);
  EXPECT_LE(ours.distance_mm, 0.5);
  EXPECT_LE(ours.focal_pct, 0.3);
  EXPECT_LE(ours.head_rot_rms_deg, 0.2);
  // Ours at least as good as the baseline in every accuracy figure.
  EXPECT_LE(ours.normal_deg, base.normal_deg);
  EXPECT_LE(ours.distance_mm, base.distance_mm);
  // Focal length: ours 0.008 %, the baseline 0.022 %, the fit's own 1σ 0.006 % (measured). Before
  // the simulator's sensor integrated each pixel over its own square (sim/rig_render.hpp), the
  // mirror view's corners were shifted 0.008 px and ours trailed the baseline within that 1σ.
  const double focal_sigma_pct = 100 * res.uncertainty.intr_std[0] / res.rig.K(0, 0);
  std::printf("  focal 1 sigma %.4f %%\n", focal_sigma_pct);
  EXPECT_GT(focal_sigma_pct, 0);
  EXPECT_LE(ours.focal_pct, base.focal_pct);
  EXPECT_LE(ours.principal_px, base.principal_px);
  EXPECT_LE(ours.points_rms_mm, base.points_rms_mm);
  EXPECT_LE(ours.head_rot_rms_deg, base.head_rot_rms_deg);
  EXPECT_LE(ours.head_t_rms_mm, base.head_t_rms_mm);
  // Met since the simulator warps its lens in linear light (encoded-value warping had left a
  // pose-dependent corner bias, 1.1 px of principal point), sightings beyond 55° of incidence
  // are left out and small tags weigh less: points 0.11 mm, head 0.11 mm, principal point
  // 0.13 px with this one-pass detection (measured; 0.88 mm, 0.86 mm, 1.11 px before; `mother
  // calibrate`'s two passes give 0.03 mm, 0.04 mm, 0.01 px).
  EXPECT_LE(ours.points_rms_mm, 0.3);
  EXPECT_LE(ours.head_t_rms_mm, 0.5);
  EXPECT_LE(ours.principal_px, 0.5);
}

// Every tag of a view's panel whose four corners the truth puts inside the view (2 px margin),
// facing that (real or virtual) camera, is found in that view, with the right id, near its true
// corners, without a size bias.
TEST(FixtureFigures, DetectionFindsTheVisibleTagsInBothViewsUnbiased) {
  if (!have_fixture()) GTEST_SKIP() << "fixtures/calib.mkv or calib.truth.json not rendered yet";
  TargetLayout layout;
  ASSERT_TRUE(TargetLayout::load(kLayout, &layout).ok());
  const nlohmann::json t = truth_json();
  const Rig rig = testing_util::truth_rig(t);
  TagDetector det;
  capture::MirrorSplit split(rig.split);
  int expected = 0, found = 0, checked_frames = 0, corners = 0;
  double worst = 0, outward = 0;
  // Frames where neither the wing nor the head hides a tag (the truth does not model occlusion).
  for (int fi : {2, 6, 32, 36, 40, 60}) {
    if (fi >= int(t["frames"].size())) continue;
    const auto& fr = t["frames"][fi];
    cv::Mat gray;
    ASSERT_TRUE(load_gray(kDir + "calib.mkv", fr["index"].get<int>(), &gray).ok());
    const std::vector<TagDetection> tags = det.detect_views(gray, split);
    ++checked_frames;
    for (const testing_util::VisibleTag& v : testing_util::visible_tags(t, fr, rig, layout)) {
      // Each view's own panel: front tags directly, wing tags in the mirror (front tags grazing
      // in the mirror are behind the wing).
      if ((v.view == TagView::kDirect) != (layout.find(v.id)->normal().x() > 0.5)) continue;
      ++expected;
      const int before = found;
      for (const TagDetection& d : tags)
        if (d.id == v.id && d.view == v.view) {
          ++found;
          const cv::Point2d ctr = (v.corners[0] + v.corners[1] + v.corners[2] + v.corners[3]) / 4;
          for (int k = 0; k < 4; ++k) {
            worst = std::max(worst, cv::norm(d.corners[k] - v.corners[k]));
            outward += (d.corners[k] - v.corners[k])
                           .dot((v.corners[k] - ctr) / cv::norm(v.corners[k] - ctr));
            ++corners;
          }
        }
      if (found == before)
        std::printf("  missed: frame %d %s tag %d (facing %.2f)\n", fi, tag_view_name(v.view), v.id,
                    v.facing);
    }
  }
  outward /= std::max(1, corners);
  std::printf(
      "tags: %d of %d visible tags found in %d frames; worst corner error %.2f px, mean "
      "outward (size) bias %.3f px\n",
      found, expected, checked_frames, worst, outward);
  EXPECT_LT(std::abs(outward), 0.08);
  EXPECT_GT(expected, 30);
  EXPECT_GE(found, expected * 95 / 100);
  EXPECT_LT(worst, 1.5);
}

// The detected corners against the truth's projection of the layout, apriltag's alone
// (`--no-refine`), refined from the black border's edges (`--no-grid`) and from every edge of
// the tag (the default), per view.
TEST(FixtureFigures, RefinedCornersAreCloserToTheTruthInBothViews) {
  if (!have_fixture()) GTEST_SKIP() << "fixtures/calib.mkv or calib.truth.json not rendered yet";
  TargetLayout layout;
  ASSERT_TRUE(TargetLayout::load(kLayout, &layout).ok());
  CornerErrors e[3];  // [apriltag, border edges, whole tag]
  const char* names[3] = {"apriltag (--no-refine)", "border edges (--no-grid)", "whole tag"};
  for (int mode = 0; mode < 3; ++mode) {
    DetectorOptions opt;
    opt.refine_corners = mode >= 1;
    opt.refine_grid = mode >= 2;
    opt.check_occlusion = false;  // the same sightings in every mode (the flags use the grid fit)
    TagDetector det(opt);
    std::vector<FrameTags> frames;
    cv::Size size;
    ASSERT_TRUE(detect_recording(kDir + "calib.mkv", &det, nullptr, 0, &frames, &size).ok());
    ASSERT_TRUE(corner_errors_vs_truth(kDir + "calib.truth.json", frames, layout, &e[mode]).ok());
    std::printf("%s:\n%s", names[mode], corner_errors_table(e[mode]).c_str());
  }
  for (int v = 0; v < 2; ++v) {
    const CornerErrorStats &a = e[0].view[v], &r = e[1].view[v], &g = e[2].view[v];
    EXPECT_GT(r.corners, v ? 800 : 1300);
    EXPECT_GE(r.corners, a.corners * 95 / 100);  // refinement loses (almost) no tag
    EXPECT_LT(r.rms_px, a.rms_px) << "view " << v;
    EXPECT_LT(r.median_px, 0.9 * a.median_px) << "view " << v;  // 0.54× direct, 0.85× mirror
    EXPECT_LT(std::abs(r.outward_px), 0.05) << "view " << v;
    // The size breakdown covers every corner; tags under 24 px carry the largest errors
    // (direct 0.159 px vs 0.045 at 24-36 px on the fixture, refined).
    int by_side = 0;
    for (int b = 0; b < 4; ++b) by_side += r.corners_by_side[b];
    EXPECT_EQ(by_side, r.corners) << "view " << v;
    if (r.corners_by_side[0] >= 40 && r.corners_by_side[1] >= 40)
      EXPECT_GT(r.rms_by_side_px[0], r.rms_by_side_px[1]) << "view " << v;
    // The whole-tag fit: the same corners, less noisy where the cells are wide enough (the
    // direct view: median 0.023 → 0.017 px), never worse, and no size bias.
    EXPECT_EQ(g.corners, r.corners) << "view " << v;
    EXPECT_LT(g.median_px, (v ? 1.02 : 0.85) * r.median_px) << "view " << v;
    EXPECT_LT(std::abs(g.outward_px), 0.01) << "view " << v;
  }
}

// No shift of a whole view, with the edges straightened by the true lens (as calibration's
// second pass straightens them by its own): the mirror's one camera cannot absorb such a shift
// (the baseline's free mirror camera can). The simulator's sensor once box-filtered the ideal
// image and then resampled it bilinearly, which left the mirror view's corners +0.008 px low and
// fy +0.04 px off over 27 sessions.
TEST(FixtureFigures, NeitherViewsCornersAreShiftedAsAWhole) {
  if (!have_fixture()) GTEST_SKIP() << "fixtures/calib.mkv or calib.truth.json not rendered yet";
  TargetLayout layout;
  ASSERT_TRUE(TargetLayout::load(kLayout, &layout).ok());
  const Rig rig = testing_util::truth_rig(truth_json());
  TagDetector det;
  det.set_lens(rig.K, rig.dist);
  std::vector<FrameTags> frames;
  cv::Size size;
  ASSERT_TRUE(detect_recording(kDir + "calib.mkv", &det, nullptr, 0, &frames, &size).ok());
  CornerErrors e;
  ASSERT_TRUE(corner_errors_vs_truth(kDir + "calib.truth.json", frames, layout, &e).ok());
  for (int v = 0; v < 2; ++v) {
    const CornerErrorStats& g = e.view[v];
    std::printf("%s view: %d corners, mean error (%+.4f, %+.4f) px\n", v ? "mirror" : "direct",
                g.corners, g.mean_px.x, g.mean_px.y);
    EXPECT_GT(g.corners, v ? 800 : 1300);
    EXPECT_LT(std::abs(g.mean_px.x), 0.004) << "view " << v;
    EXPECT_LT(std::abs(g.mean_px.y), 0.004) << "view " << v;
  }
}

// On the fixture the target's wing, seen past the front panel when the head turns, hides part of
// some front tags (the truth does not model it): the detector's partly-hidden flag must pick out
// sightings far worse than the rest, and few of them.
TEST(FixtureFigures, PartlyHiddenFlagsMarkTheSightingsFarFromTheTruth) {
  if (!have_fixture()) GTEST_SKIP() << "fixtures/calib.mkv or calib.truth.json not rendered yet";
  TargetLayout layout;
  ASSERT_TRUE(TargetLayout::load(kLayout, &layout).ok());
  const FixtureDetections& fd = fixture_detections();
  ASSERT_TRUE(fd.ok) << fd.why;
  const std::vector<FrameTags>& frames = fd.frames;
  int sightings = 0;
  for (const FrameTags& f : frames) sightings += int(f.tags.size());
  CornerErrors e;
  ASSERT_TRUE(corner_errors_vs_truth(kDir + "calib.truth.json", frames, layout, &e).ok());
  const CornerErrorStats& d = e.view[0];
  std::printf(
      "direct view: %d of %d sightings flagged partly hidden, corner RMS %.3f px (the "
      "rest %.3f px)\n",
      d.hidden_tags, sightings, d.hidden_rms_px, d.rms_px);
  EXPECT_GT(d.hidden_tags, 5);
  EXPECT_LT(d.hidden_tags + e.view[1].hidden_tags, sightings * 3 / 100);
  EXPECT_GT(d.hidden_rms_px, 4 * d.rms_px);
}

// With known intrinsics (`mother calibrate --intrinsics`, e.g. from a grid session) the mirror,
// the points and the head poses meet the issue's thresholds on the same recording.
TEST(FixtureFigures, WithKnownIntrinsicsEveryThresholdIsMet) {
  if (!have_fixture()) GTEST_SKIP() << "fixtures/calib.mkv or calib.truth.json not rendered yet";
  TargetLayout layout;
  ASSERT_TRUE(TargetLayout::load(kLayout, &layout).ok());
  const Rig known = testing_util::truth_rig(truth_json());
  const FixtureDetections& d = fixture_detections();
  ASSERT_TRUE(d.ok) << d.why;
  const std::vector<FrameTags>& frames = d.frames;
  const cv::Size size = d.size;
  CalibOptions copt;
  copt.baseline = false;
  CalibResult res;
  base::Status s = calibrate(frames, layout, size, known.split, copt, &res, &known);
  ASSERT_TRUE(s.ok()) << s.message;
  TruthFigures ours, base;
  ASSERT_TRUE(compare_with_truth(kDir + "calib.truth.json", res, layout, &ours, &base).ok());
  std::printf("known intrinsics:\n%s", figures_table(ours, base).c_str());
  EXPECT_LE(ours.rms_px, 0.3);
  EXPECT_LE(ours.normal_deg, 0.1);
  EXPECT_LE(ours.distance_mm, 0.5);
  EXPECT_LE(ours.points_rms_mm, 0.3);
  EXPECT_LE(ours.head_rot_rms_deg, 0.2);
  EXPECT_LE(ours.head_t_rms_mm, 0.5);
}

// The observability diagnosis (`mother calibrate --truth-corners`): the sightings keep their
// ids and views, their corners become the truth's plus the requested noise, in the chosen views.
TEST(FixtureFigures, TruthCornersReplaceTheChosenViewsWithTheRequestedNoise) {
  if (!have_fixture()) GTEST_SKIP() << "fixtures/calib.mkv or calib.truth.json not rendered yet";
  TargetLayout layout;
  ASSERT_TRUE(TargetLayout::load(kLayout, &layout).ok());
  const nlohmann::json t = truth_json();
  const Rig rig = testing_util::truth_rig(t);
  std::vector<FrameTags> frames;
  for (int fi = 0; fi < 40; ++fi) {
    FrameTags ft;
    ft.index = ft.frame_in_source = t["frames"][fi]["index"].get<int>();
    for (const testing_util::VisibleTag& v :
         testing_util::visible_tags(t, t["frames"][fi], rig, layout)) {
      TagDetection d;
      d.view = v.view;
      d.id = v.id;
      for (int k = 0; k < 4; ++k) d.corners[k] = v.corners[k] + cv::Point2d(0.7, -0.4);
      ft.tags.push_back(d);
    }
    frames.push_back(ft);
  }
  CornerErrors e;
  ASSERT_TRUE(corner_errors_vs_truth(kDir + "calib.truth.json", frames, layout, &e).ok());
  EXPECT_NEAR(e.view[0].mean_px.x, 0.7, 1e-6);  // the offset is seen as an error
  std::vector<FrameTags> exact = frames, noisy = frames, direct_only = frames;
  ASSERT_TRUE(replace_corners_with_truth(kDir + "calib.truth.json", layout, 0, 1, &exact).ok());
  ASSERT_TRUE(replace_corners_with_truth(kDir + "calib.truth.json", layout, 0.1, 1, &noisy).ok());
  ASSERT_TRUE(
      replace_corners_with_truth(kDir + "calib.truth.json", layout, 0, 1, &direct_only, 1).ok());
  CornerErrors ee, en, ed;
  ASSERT_TRUE(corner_errors_vs_truth(kDir + "calib.truth.json", exact, layout, &ee).ok());
  ASSERT_TRUE(corner_errors_vs_truth(kDir + "calib.truth.json", noisy, layout, &en).ok());
  ASSERT_TRUE(corner_errors_vs_truth(kDir + "calib.truth.json", direct_only, layout, &ed).ok());
  for (int v = 0; v < 2; ++v) {
    ASSERT_GT(ee.view[v].corners, 100) << "view " << v;
    EXPECT_EQ(ee.view[v].corners, e.view[v].corners);  // same sightings
    EXPECT_LT(ee.view[v].rms_px, 1e-6);
    // σ per coordinate 0.1 px: the 2-D RMS is 0.1·√2.
    EXPECT_NEAR(en.view[v].rms_px, 0.1 * std::sqrt(2.0), 0.015) << "view " << v;
  }
  EXPECT_LT(ed.view[0].rms_px, 1e-6);
  EXPECT_NEAR(ed.view[1].mean_px.x, 0.7, 1e-6);  // mirror view left as it was
}

}  // namespace
}  // namespace mother::calib
