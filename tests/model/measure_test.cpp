// Bead measurement on drawn frames: blobs at sub-pixel positions in both views, mirror
// matching, triangulation, head pose from the rigid beads, labels tracked across postures.
#include "model/measure.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "tests/model/fixture_util.hpp"
#include "tests/model/synth_util.hpp"

namespace mother::model {
namespace {

// Grey frame with anti-aliased green discs (3 mm beads) where the rig sees each bead.
cv::Mat draw(const calib::Rig& rig, const PointSet& p, const Eigen::Matrix4d& cfh) {
  cv::Mat img(480, 640, CV_8UC3, cv::Scalar(150, 160, 175));
  const int shift = 4;
  for (int b = 0; b < kBeads; ++b) {
    const Eigen::Vector3d x = cfh.topLeftCorner<3, 3>() * p.x[b] + cfh.topRightCorner<3, 1>();
    const auto pr = rig.project(x);
    const double r_px = 650 * 1.5 / x.z();
    for (int v = 0; v < 2; ++v) {
      if (!(v == 0 ? pr.direct_valid : pr.mirror_valid)) continue;
      const cv::Point2d c = v == 0 ? pr.direct : pr.mirror;
      const double rr = v == 0 ? r_px : 650 * 1.5 / rig.reflect(x).z();
      cv::circle(img, cv::Point(int(std::lround(c.x * 16)), int(std::lround(c.y * 16))),
                 int(std::lround(rr * 16)), cv::Scalar(40, 190, 40), cv::FILLED, cv::LINE_AA,
                 shift);
    }
  }
  return img;
}

TEST(Measure, BeadsTriangulatedFromBothViewsWithinATenthOfAMillimetre) {
  const calib::Rig rig = test::synthetic_rig();
  const PointSet p = synth::face({});
  const Eigen::Matrix4d cfh = test::facing_head_pose(0, {-118, 28, 470});
  const cv::Mat img = draw(rig, p, cfh);
  MeasureOptions o;
  const auto d = detect_beads(img, rig.split.direct, o), m = detect_beads(img, rig.split.mirror, o);
  EXPECT_GE(d.size(), 28u);
  EXPECT_GE(m.size(), 20u);
  const auto beads = match_beads(d, m, rig, o);
  ASSERT_GE(beads.size(), 20u);
  double s = 0;
  for (const Bead3& b : beads) {
    double best = 1e9;
    for (int k = 0; k < kBeads; ++k)
      best = std::min(
          best,
          (cfh.topLeftCorner<3, 3>() * p.x[k] + cfh.topRightCorner<3, 1>() - b.x_in_camera).norm());
    EXPECT_LT(best, 0.5);
    s += best * best;
  }
  EXPECT_LT(std::sqrt(s / beads.size()), 0.2);
}

// Labels across postures: the jaw opens by up to 16° between frames (the chin beads move by
// more than their spacing), the head moves a little; every named bead must be the right one
// (no swap: beads are ≥ 5 mm apart, so a swapped name is off by far more than 1.5 mm).
TEST(Measure, HeadPoseAndLabelsAcrossPosturesFromARecording) {
  const calib::Rig rig = test::synthetic_rig();
  HeadBeads ref;
  const PointSet rest = synth::face({});
  for (int b = 0; b < kBeads; ++b) ref.x[b] = rest.x[b], ref.valid[b] = true, ref.rigid[b] = b < 10;
  // Four postures, head moving a little between them.
  std::vector<synth::Hidden> hs(4);
  hs[1].jaw_deg = 8, hs[2].jaw_deg = 16, hs[2].protrusion = 4, hs[3].jaw_deg = 4, hs[3].spread = 1;
  const std::string path =
      (std::filesystem::temp_directory_path() / "mother_model_measure.mkv").string();
  std::vector<Eigen::Matrix4d> poses;
  std::vector<cv::Mat> images;
  for (int i = 0; i < 4; ++i) {
    poses.push_back(
        test::facing_head_pose(3.0 * i - 4, Eigen::Vector3d(-118 + 3 * i, 28 - i, 470 + 4 * i)));
    images.push_back(draw(rig, synth::face(hs[i]), poses.back()));
  }
  ASSERT_TRUE(test::write_bgr_recording(path, images).ok());
  PointsFile pf;
  std::string log;
  base::Status s = measure_recording(path, rig, ref, nullptr, {}, "", &pf, &log);
  ASSERT_TRUE(s.ok()) << s.message;
  ASSERT_EQ(pf.frames.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    const MeasuredFrame& f = pf.frames[i];
    ASSERT_TRUE(f.camera_from_head.has_value()) << "frame " << i;
    EXPECT_LT((f.camera_from_head->topRightCorner<3, 1>() - poses[i].topRightCorner<3, 1>()).norm(),
              0.5);
    const PointSet truth = synth::face(hs[i]);
    int labelled = 0;
    double s2 = 0;
    for (int b = 0; b < kBeads; ++b) {
      if (!f.points.valid[b]) continue;
      ++labelled;
      const double d = (f.points.x[b] - truth.x[b]).norm();
      s2 += d * d;
      EXPECT_LT(d, 1.5) << "frame " << i << " " << point_names()[b];
    }
    // 16° of jaw from the reference in one step is beyond the per-frame gates for some chin
    // beads (a corpus walks there by small steps): they are left missing, never misnamed.
    // (With the disc fit, frame 2 of these 3 mm flat discs: 15 named, 0.44 mm; centroids: 16,
    // 0.40 mm. The fixture's shaded 5 mm beads are what the fit is for: beads_disc_test.cpp.
    // merge_share 1.0, a blob refused where an unnamed bead's disc would overlap it, leaves one
    // more of them missing: 14.)
    EXPECT_GE(labelled, 14) << "frame " << i;
    EXPECT_LT(std::sqrt(s2 / std::max(1, labelled)), 0.45) << "frame " << i;
    EXPECT_TRUE(f.points.valid[kUT]);
  }
  std::filesystem::remove(path);
}

TEST(Measure, FitRigidRecoversATransform) {
  std::vector<Eigen::Vector3d> a, b;
  const Eigen::Matrix4d T = test::facing_head_pose(17, {5, -3, 400});
  for (int i = 0; i < 6; ++i) {
    a.push_back(Eigen::Vector3d(i * 7.0, (i * i) % 5 * 3.0, (i % 3) * 11.0));
    b.push_back(T.topLeftCorner<3, 3>() * a.back() + T.topRightCorner<3, 1>());
  }
  EXPECT_LT((fit_rigid(a, b) - T).norm(), 1e-9);
}

}  // namespace
}  // namespace mother::model
