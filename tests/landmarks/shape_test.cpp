// landmarks/shape.hpp: the measures on the 68 points and the .pts reader.
#include "landmarks/shape.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace mother::landmarks {
namespace {

namespace fs = std::filesystem;

fs::path temp_file(const std::string& name) {
  return fs::temp_directory_path() / ("mother_pts_" + std::to_string(::getpid()) + "_" + name);
}

// A synthetic shape: eye corners 100 px apart, inner lips open by 12 px, mouth 60 px wide.
Shape synthetic() {
  Shape s;
  for (int i = 0; i < kNumPoints; ++i) s[size_t(i)] = {double(i), double(2 * i)};
  s[kPEyeOuterRight] = {100, 100};
  s[kPEyeOuterLeft] = {200, 100};
  s[kPMouthRight] = {120, 220};
  s[kPMouthLeft] = {180, 220};
  for (int k = 0; k < 3; ++k) {
    s[size_t(kPInnerUpper + k)] = {140.0 + 10 * k, 214};  // iBUG 62, 63, 64
    s[size_t(67 - k)] = {140.0 + 10 * k, 226};            // iBUG 68, 67, 66
  }
  return s;
}

TEST(Shape, Measures) {
  const Shape s = synthetic();
  EXPECT_DOUBLE_EQ(inter_ocular(s), 100);
  EXPECT_DOUBLE_EQ(inner_lip_gap(s), 12);
  EXPECT_DOUBLE_EQ(normalized_lip_gap(s), 0.12);
  EXPECT_DOUBLE_EQ(mouth_width(s), 60);
  EXPECT_DOUBLE_EQ(normalized_mean_error(s, s), 0);
  Shape moved = s;
  for (cv::Point2d& p : moved) p += cv::Point2d(3, 4);  // 5 px each
  EXPECT_NEAR(normalized_mean_error(moved, s), 0.05, 1e-12);
  // Pairing: iBUG 62 faces 68, not 66; a crossed pairing would give a larger gap.
  Shape skew = s;
  skew[size_t(kPInnerUpper)].x -= 30;
  skew[size_t(67)].x -= 30;
  EXPECT_DOUBLE_EQ(inner_lip_gap(skew), 12);
  Shape degenerate{};
  EXPECT_EQ(normalized_lip_gap(degenerate), 0);
  EXPECT_TRUE(std::isnan(normalized_mean_error(s, degenerate)));
  const cv::Rect2d b = bounding_box(s);
  EXPECT_DOUBLE_EQ(b.x, 0);
  EXPECT_DOUBLE_EQ(b.x + b.width, 200);
}

std::string pts_text(int n, bool close = true) {
  std::string t = "version: 1\nn_points:  68\n{\n";
  for (int i = 0; i < n; ++i) t += std::to_string(i + 1) + ".5 " + std::to_string(2 * i + 1) + "\n";
  if (close) t += "}";
  return t;
}

TEST(ReadPts, ConvertsOneBasedToZeroBased) {
  const fs::path p = temp_file("ok.pts");
  std::ofstream(p) << pts_text(68);
  Shape s;
  Status st = read_pts(p.string(), &s);
  ASSERT_TRUE(st.ok()) << st.message;
  EXPECT_DOUBLE_EQ(s[0].x, 0.5);
  EXPECT_DOUBLE_EQ(s[0].y, 0);
  EXPECT_DOUBLE_EQ(s[67].x, 67.5);
  EXPECT_DOUBLE_EQ(s[67].y, 134);
  fs::remove(p);
}

TEST(ReadPts, ErrorsNameTheFileAndLine) {
  const fs::path p = temp_file("bad.pts");
  Shape s;
  struct Case {
    std::string text, expect;
  };
  for (const Case& c : {Case{pts_text(67), "only 67 of 68"}, Case{pts_text(68, false), "'}'"},
                        Case{"version: 1\nn_points: 5\n{\n", "n_points is 5"},
                        Case{"hello\n", ":1: unexpected 'hello'"},
                        Case{"n_points: 68\n{\n1 2 3\n", ":3: expected two numbers"}}) {
    std::ofstream(p) << c.text;
    Status st = read_pts(p.string(), &s);
    EXPECT_EQ(st.code, Status::kBadInput) << c.expect;
    EXPECT_NE(st.message.find(p.string()), std::string::npos) << st.message;
    EXPECT_NE(st.message.find(c.expect), std::string::npos) << st.message;
  }
  fs::remove(p);
  EXPECT_EQ(read_pts(p.string(), &s).code, ENOENT);
}

}  // namespace
}  // namespace mother::landmarks
