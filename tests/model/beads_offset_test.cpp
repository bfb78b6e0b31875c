// The mirror view's shading offset (MeasureOptions::mirror_offset, HeadBeads::mirror_offset_px)
// taken out of the mirror centres by measure_recording: a recording drawn with its mirror discs
// shifted. (Its measurement on the calibration fixture: beads_disc_test.cpp, which walks that
// session once for the reference and the offset.)
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "model/measure.hpp"
#include "tests/model/fixture_util.hpp"
#include "tests/model/synth_util.hpp"

namespace mother::model {
namespace {

// A frame of flat green discs (5 mm beads) on grey where the rig sees each bead; the mirror's
// discs drawn `mirror_dx` px to the right of their true place.
cv::Mat draw_shifted(const calib::Rig& rig, const PointSet& p, const Eigen::Matrix4d& cfh,
                     double mirror_dx) {
  cv::Mat img(480, 640, CV_8UC3, cv::Scalar(150, 160, 175));
  for (int b = 0; b < kBeads; ++b) {
    const Eigen::Vector3d x = apply_transform(cfh, p.x[b]);
    const calib::Rig::Projection pr = rig.project(x);
    for (int v = 0; v < 2; ++v) {
      if (!(v == 0 ? pr.direct_valid : pr.mirror_valid)) continue;
      const cv::Point2d c = v == 0 ? pr.direct : pr.mirror + cv::Point2d(mirror_dx, 0);
      const double r = 650 * 2.5 / (v == 0 ? x.z() : rig.reflect(x).z());
      cv::circle(img, cv::Point(int(std::lround(c.x * 16)), int(std::lround(c.y * 16))),
                 int(std::lround(r * 16)), cv::Scalar(40, 190, 40), cv::FILLED, cv::LINE_AA, 4);
    }
  }
  return img;
}

TEST(BeadsOffset, MeasureRecordingSubtractsTheMirrorOffset) {
  const calib::Rig rig = test::synthetic_rig();
  const PointSet face = synth::face({});
  HeadBeads ref;
  for (int b = 0; b < kBeads; ++b) ref.x[b] = face.x[b], ref.valid[b] = true, ref.rigid[b] = b < 10;
  Eigen::Matrix4d cfh = Eigen::Matrix4d::Identity();  // head +x → camera −z, +y → +x, +z → −y
  cfh.topLeftCorner<3, 3>() << 0, 1, 0, 0, 0, -1, -1, 0, 0;
  cfh.topRightCorner<3, 1>() << -118, 28, 470;
  const double dx = 0.6;
  const std::string path =
      (std::filesystem::temp_directory_path() / "mother_beads_offset_test.mkv").string();
  ASSERT_TRUE(test::write_bgr_recording(path, {draw_shifted(rig, face, cfh, dx)}).ok());
  // The head's translation along the camera's x (the mirror's depth direction): the shifted
  // mirror discs move it; with the offset known it comes back.
  auto head_error_mm = [&](bool correct) {
    HeadBeads r = ref;
    r.mirror_offset_px = Eigen::Vector2d(dx, 0), r.mirror_offset_n = 100;
    MeasureOptions o;
    o.mirror_offset = correct;
    PointsFile pf;
    std::string log;
    EXPECT_TRUE(measure_recording(path, rig, r, nullptr, o, "", &pf, &log).ok()) << log;
    if (pf.frames.size() != 1 || !pf.frames[0].camera_from_head) return 1e9;
    return (pf.frames[0].camera_from_head->topRightCorner<3, 1>() - cfh.topRightCorner<3, 1>())
        .norm();
  };
  const double raw = head_error_mm(false), corrected = head_error_mm(true);
  std::filesystem::remove(path);
  std::printf("head translation error: %.3f mm as fitted, %.3f mm with the offset\n", raw,
              corrected);
  EXPECT_GT(raw, 0.2);
  EXPECT_LT(corrected, 0.25);  // measured 0.143 (raw 0.792): the flat discs' own error
  EXPECT_LT(corrected, 0.3 * raw);
}

}  // namespace
}  // namespace mother::model
