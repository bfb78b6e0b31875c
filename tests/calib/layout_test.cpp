// Target layout: loads the simulator's file format, checks geometry, groups faces; printing.
#include "calib/layout.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "calib/detect.hpp"
#include "calib/target_print.hpp"

namespace mother::calib {
namespace {

std::string write(const std::string& name, const std::string& text) {
  const std::string p = testing::TempDir() + "/" + name;
  std::ofstream(p) << text;
  return p;
}

const char* kTwoPanels = R"(family: tag36h11
tag_size_mm: 26
target_from_head:
  - [1, 0, 0, -45]
  - [0, 1, 0, 0]
  - [0, 0, 1, 0]
  - [0, 0, 0, 1]
tags:
  - id: 0
    panel: front
    corners:
      - [12, -13, -81.5]
      - [12, 13, -81.5]
      - [12, 13, -55.5]
      - [12, -13, -55.5]
  - id: 6
    panel: wing
    corners:
      - [75.5, 58, -115.5]
      - [49.5, 58, -115.5]
      - [49.5, 58, -89.5]
      - [75.5, 58, -89.5]
)";

TEST(Layout, LoadsTheSimulatorFormat) {
  TargetLayout L;
  base::Status s = TargetLayout::load(write("two.yaml", kTwoPanels), &L);
  ASSERT_TRUE(s.ok()) << s.message;
  ASSERT_EQ(L.tags.size(), 2u);
  EXPECT_DOUBLE_EQ(L.tag_size_mm, 26);
  EXPECT_DOUBLE_EQ(L.target_from_head(0, 3), -45);
  const TagGeometry* front = L.find(0);
  ASSERT_NE(front, nullptr);
  EXPECT_EQ(L.find(3), nullptr);
  // Front tag faces +x (the camera, in front of the speaker); the wing tag faces +y.
  EXPECT_GT(front->normal().x(), 0.999);
  EXPECT_GT(L.find(6)->normal().y(), 0.999);
  EXPECT_EQ(L.planes().size(), 2u);
}

TEST(Layout, TheCommittedTargetLoadsWhenPresent) {
  const std::string p = std::string(MOTHER_SOURCE_DIR) + "/fixtures/target.yaml";
  if (!std::filesystem::exists(p)) GTEST_SKIP() << "fixtures/target.yaml not there yet";
  TargetLayout L;
  base::Status s = TargetLayout::load(p, &L);
  ASSERT_TRUE(s.ok()) << s.message;
  EXPECT_GE(L.tags.size(), 4u);
  EXPECT_GE(L.planes().size(), 2u);  // a face for the direct view and one for the mirror
}

TEST(Layout, RejectsBrokenFilesNamingTheProblem) {
  TargetLayout L;
  std::string bad = kTwoPanels;
  bad.replace(bad.find("[12, 13, -55.5]"), 15, "[12, 19, -55.5]");
  base::Status s = TargetLayout::load(write("bad.yaml", bad), &L);
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.exit_code(), 2);
  EXPECT_NE(s.message.find("tag 0"), std::string::npos) << s.message;
  std::string dup = kTwoPanels;
  dup.replace(dup.find("id: 6"), 5, "id: 0");
  s = TargetLayout::load(write("dup.yaml", dup), &L);
  EXPECT_NE(s.message.find("twice"), std::string::npos) << s.message;
  s = TargetLayout::load("/nonexistent/target.yaml", &L);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message.find("/nonexistent/target.yaml"), std::string::npos);
  s = TargetLayout::load(write("notags.yaml", "family: tag36h11\n"), &L);
  EXPECT_NE(s.message.find("tags"), std::string::npos);
}

// The printed grid, read back by the detector at the PNG's resolution, gives every tag with
// corners at true scale (pixels = mm × dpi / 25.4).
TEST(TargetPrint, PngGridIsTrueScaleAndDetectable) {
  TargetLayout L = TargetLayout::grid(2, 3, 20, 5);
  PrintOptions o;
  o.dpi = 150;
  const std::string png = testing::TempDir() + "/grid.png";
  base::Status s = print_target(L, png, o);
  ASSERT_TRUE(s.ok()) << s.message;
  cv::Mat img = cv::imread(png, cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(img.empty());
  EXPECT_NEAR(img.cols, 210 * 150 / 25.4, 2);
  TagDetector det;
  std::vector<TagDetection> tags = det.detect_whole(img);
  ASSERT_EQ(tags.size(), 6u);
  const double px_per_mm = 150 / 25.4;
  for (const TagDetection& t : tags) {
    const double side = cv::norm(t.corners[1] - t.corners[0]);
    EXPECT_NEAR(side / px_per_mm, 20, 0.2) << t.id;
  }
  // Neighbouring tags 25 mm apart (20 mm + 5 mm gap).
  EXPECT_NEAR(cv::norm(tags[1].center - tags[0].center) / px_per_mm, 25, 0.2);
  // pHYs chunk: 150 dpi = 5906 px/m.
  std::ifstream f(png, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(f)), {});
  const size_t at = bytes.find("pHYs");
  ASSERT_NE(at, std::string::npos);
  const auto* b = reinterpret_cast<const unsigned char*>(bytes.data() + at + 4);
  EXPECT_EQ((b[0] << 24) | (b[1] << 16) | (b[2] << 8) | b[3], 5906);
}

TEST(TargetPrint, PdfIsWellFormedWithOnePage) {
  TargetLayout L;
  ASSERT_TRUE(TargetLayout::load(write("two.yaml", kTwoPanels), &L).ok());
  const std::string pdf = testing::TempDir() + "/target.pdf";
  ASSERT_TRUE(print_target(L, pdf, {}).ok());
  std::ifstream f(pdf, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(f)), {});
  EXPECT_EQ(bytes.rfind("%PDF-1.4", 0), 0u);
  EXPECT_NE(bytes.find("/Count 1"), std::string::npos);
  EXPECT_NE(bytes.find("%%EOF"), std::string::npos);
  // xref offsets point at the objects.
  const size_t x = bytes.find("xref\n");
  const size_t first = std::stoul(bytes.substr(bytes.find("0000000000 65535 f \n", x) + 20, 10));
  EXPECT_EQ(bytes.compare(first, 7, "1 0 obj"), 0);
  EXPECT_FALSE(print_target(L, testing::TempDir() + "/target.svg", {}).ok());
}

}  // namespace
}  // namespace mother::calib
