// Tests of the avatar's plain parts: parameter CSV parsing and sampling, the overlay and its
// font, the virtual frontal camera (GL projection = OpenCV projection).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <opencv2/core.hpp>

#include "render/avatar_camera.hpp"
#include "render/avatar_overlay.hpp"
#include "render/avatar_params.hpp"

namespace mother::render {
namespace {

const char* kHeader =
    "frame,sequence,timestamp_us,jaw_opening,lip_protrusion,lip_closing,lip_raising,jaw_advance,"
    "pharyngeal,rx,ry,rz,tx,ty,tz,rms\n";

TEST(ParamCsv, ReadsTrackerColumnsInAnyOrder) {
  std::vector<ParamSample> seq;
  const std::string text = std::string(kHeader) +
                           "0,100,1000000,1.5,0,0,0,0,0,0.1,0,0,1,2,400,3.2\n"
                           "# a comment\n"
                           "\n"
                           "1,101,1040000,nan,-1,0,0,0,0.25,,,,,,,3.1\n";
  base::Status s = parse_param_csv(text, "t.csv", &seq);
  ASSERT_TRUE(s.ok()) << s.message;
  ASSERT_EQ(seq.size(), 2u);
  EXPECT_EQ(seq[0].sequence, 100u);
  EXPECT_EQ(seq[0].timestamp_us, 1000000);
  EXPECT_DOUBLE_EQ(seq[0].params[0], 1.5);
  EXPECT_TRUE(seq[0].has_pose);
  EXPECT_DOUBLE_EQ(seq[0].translation.z(), 400);
  EXPECT_DOUBLE_EQ(seq[1].params[0], 1.5);  // nan holds the previous value
  EXPECT_DOUBLE_EQ(seq[1].params[1], -1);
  EXPECT_DOUBLE_EQ(seq[1].params[5], 0.25);
  EXPECT_FALSE(seq[1].has_pose);
  // Columns reordered, no frame/sequence: frame = line order.
  s = parse_param_csv(
      "pharyngeal,jaw_advance,lip_raising,lip_closing,lip_protrusion,jaw_opening,timestamp_us\n"
      "6,5,4,3,2,1,0\n",
      "r.csv", &seq);
  ASSERT_TRUE(s.ok()) << s.message;
  EXPECT_DOUBLE_EQ(seq[0].params[0], 1);
  EXPECT_DOUBLE_EQ(seq[0].params[5], 6);
  EXPECT_EQ(seq[0].frame, 0);
}

TEST(ParamCsv, ErrorsNameTheLine) {
  std::vector<ParamSample> seq;
  base::Status s = parse_param_csv("frame,timestamp_us,jaw_opening\n0,0,1\n", "a.csv", &seq);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message.find("a.csv:1:"), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("lip_protrusion"), std::string::npos) << s.message;
  s = parse_param_csv(std::string(kHeader) + "0,0,0,1,0,0,0,0,0\n1,1,40000,zz,0,0,0,0,0\n", "b.csv",
                      &seq);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message.find("b.csv:3:"), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("zz"), std::string::npos) << s.message;
  s = parse_param_csv(std::string(kHeader) + "0,0,500,1,0,0,0,0,0\n1,1,400,1,0,0,0,0,0\n", "c.csv",
                      &seq);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message.find("c.csv:3:"), std::string::npos) << s.message;
  s = parse_param_csv(std::string(kHeader) + "0,0,,1,0,0,0,0,0\n", "d.csv", &seq);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message.find("timestamp_us"), std::string::npos) << s.message;
  EXPECT_FALSE(parse_param_csv("", "e.csv", &seq).ok());
  EXPECT_FALSE(parse_param_csv(kHeader, "f.csv", &seq).ok());
  EXPECT_FALSE(load_param_csv("/nonexistent/x.csv", &seq).ok());
}

TEST(ParamCsv, SaveLoadRoundTripAndSampling) {
  std::vector<ParamSample> seq(3);
  for (int i = 0; i < 3; ++i) {
    seq[size_t(i)].frame = i;
    seq[size_t(i)].sequence = uint64_t(10 + i);
    seq[size_t(i)].timestamp_us = 5000000 + i * 40000;
    seq[size_t(i)].params[2] = 0.125 * i;
  }
  seq[1].has_pose = true;
  seq[1].rotation = Eigen::Vector3d(0.1, 0.2, 0.3);
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("gl_params_" + std::to_string(::getpid()) + ".csv"))
                               .string();
  ASSERT_TRUE(save_param_csv(path, seq).ok());
  std::vector<ParamSample> back;
  ASSERT_TRUE(load_param_csv(path, &back).ok());
  std::filesystem::remove(path);
  ASSERT_EQ(back.size(), 3u);
  EXPECT_EQ(back[2].sequence, 12u);
  EXPECT_DOUBLE_EQ(back[2].params[2], 0.25);
  EXPECT_TRUE(back[1].has_pose);
  EXPECT_FALSE(back[0].has_pose);
  EXPECT_DOUBLE_EQ(back[1].rotation.z(), 0.3);
  EXPECT_EQ(sequence_duration_us(back), 80000);
  EXPECT_EQ(sample_index(back, -5), 0u);
  EXPECT_EQ(sample_index(back, 0), 0u);
  EXPECT_EQ(sample_index(back, 39999), 0u);
  EXPECT_EQ(sample_index(back, 40000), 1u);
  EXPECT_EQ(sample_index(back, 1000000), 2u);
}

TEST(Overlay, TextAndBarsDrawWhereExpected) {
  EXPECT_EQ(text_width("AB", 2), 2 * 12 - 2);
  Overlay ov;
  add_text("I", 10, 20, 1, {1, 1, 1, 1}, &ov);
  cv::Mat img(40, 40, CV_8UC3, cv::Scalar::all(0));
  draw_overlay(ov, &img);
  // 'I': top bar columns 1..3 on row 0, stem at column 2 on rows 1..5.
  EXPECT_EQ(img.at<cv::Vec3b>(20, 11), cv::Vec3b(255, 255, 255));
  EXPECT_EQ(img.at<cv::Vec3b>(23, 12), cv::Vec3b(255, 255, 255));
  EXPECT_EQ(img.at<cv::Vec3b>(23, 11), cv::Vec3b(0, 0, 0));
  EXPECT_EQ(img.at<cv::Vec3b>(20, 10), cv::Vec3b(0, 0, 0));
  // Bars: a positive parameter fills right of the zero mark, a negative one left of it.
  model::Params p = model::Params::Zero();
  p[0] = 3;
  p[1] = -3;
  ov.clear();
  const float h = add_parameter_bars(p, 0, 0, 1, &ov);
  EXPECT_GT(h, 6 * 7.f);
  cv::Mat bars(int(h) + 2, 400, CV_8UC3, cv::Scalar::all(0));
  draw_overlay(ov, &bars);
  int green_right = 0, red_left = 0;
  for (const OverlayRect& r : ov.rects) {
    if (r.rgba[1] > 0.8f && r.rgba[0] < 0.5f && r.w > 20) ++green_right;
    if (r.rgba[0] > 0.9f && r.rgba[1] < 0.5f && r.w > 20) ++red_left;
  }
  EXPECT_EQ(green_right, 1);
  EXPECT_EQ(red_left, 1);
  // Blending: a half-transparent rectangle halves the colour.
  ov.clear();
  ov.rects.push_back({0, 0, 4, 4, {1, 1, 1, 0.5f}});
  cv::Mat g(4, 4, CV_8UC3, cv::Scalar::all(0));
  draw_overlay(ov, &g);
  EXPECT_NEAR(g.at<cv::Vec3b>(1, 1)[0], 128, 1);
}

TEST(AvatarCamera, FrontalGlProjectionAgreesWithOpenCvPixels) {
  model::FaceModel m;  // mean = 0 everywhere: the camera falls back to a nominal box
  for (int i = 0; i < model::kPoints; ++i) m.mean.segment<3>(3 * i) << -30, 40 - i, -60 + 2 * i;
  AvatarCameraOptions o;
  std::string why;
  ASSERT_TRUE(o.check(&why)) << why;
  for (bool mirror : {false, true}) {
    o.mirror = mirror;
    AvatarCamera c = AvatarCamera::frontal(m, o);
    const Eigen::Matrix4f P = c.gl_projection() * c.gl_view();
    // The speaker's left (+y) is on the image's right unless mirrored.
    Eigen::Vector2d left, right;
    ASSERT_TRUE(c.project(Eigen::Vector3d(0, 30, 0), &left));
    ASSERT_TRUE(c.project(Eigen::Vector3d(0, -30, 0), &right));
    EXPECT_EQ(left.x() > right.x(), !mirror);
    for (const Eigen::Vector3d& x :
         {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(10, 25, -40), Eigen::Vector3d(-20, -15, 30)}) {
      Eigen::Vector2d px;
      ASSERT_TRUE(c.project(x, &px));
      const Eigen::Vector4f clip = P * Eigen::Vector4f(float(x.x()), float(x.y()), float(x.z()), 1);
      ASSERT_GT(clip.w(), 0);
      const double nx = clip.x() / clip.w(), ny = clip.y() / clip.w(), nz = clip.z() / clip.w();
      // NDC → OpenCV pixel (centres at integers, y down).
      const double u = (nx + 1) * 0.5 * c.width - 0.5, v = (1 - ny) * 0.5 * c.height - 0.5;
      EXPECT_NEAR(u, px.x(), 1e-3);
      EXPECT_NEAR(v, px.y(), 1e-3);
      EXPECT_GT(nz, -1);
      EXPECT_LT(nz, 1);
    }
    // The rig's direct view projects like the camera (unmirrored).
    const calib::Rig rig = c.rig();
    const calib::Rig::Projection pr = rig.project(c.camera_from_head * Eigen::Vector3d(5, 5, 5));
    ASSERT_TRUE(pr.direct_valid);
    Eigen::Vector2d px;
    c.project(Eigen::Vector3d(5, 5, 5), &px);
    EXPECT_NEAR(mirror ? c.width - 1 - pr.direct.x : pr.direct.x, px.x(), 1e-6);
    EXPECT_NEAR(pr.direct.y, px.y(), 1e-6);
  }
  o.width = 641;
  EXPECT_FALSE(o.check(&why));
}

}  // namespace
}  // namespace mother::render
