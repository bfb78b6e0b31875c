// detect_recording on several threads: the same frames, tags and corners as on one, in file
// order; and errors that name the recording.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "calib/frames.hpp"

namespace mother::calib {
namespace {

const std::string kCalib = std::string(MOTHER_SOURCE_DIR) + "/fixtures/calib.mkv";

std::vector<FrameTags> detect(const std::string& path, int threads, const DetectorOptions& o,
                              int first_index = 0) {
  TagDetector det(o);
  std::vector<FrameTags> frames;
  cv::Size size;
  const base::Status s =
      detect_recording(path, &det, nullptr, first_index, &frames, &size, {}, nullptr, threads);
  EXPECT_TRUE(s.ok()) << s.message;
  EXPECT_EQ(size, cv::Size(640, 480));
  return frames;
}

TEST(DetectRecording, SeveralThreadsFindWhatOneFinds) {
  if (!std::filesystem::exists(kCalib)) GTEST_SKIP() << kCalib << " not rendered";
  DetectorOptions one_thread;
  one_thread.nthreads = 1;
  const std::vector<FrameTags> a = detect(kCalib, 1, one_thread, 5);
  const std::vector<FrameTags> b = detect(kCalib, 3, one_thread, 5);  // more workers than cores
  ASSERT_EQ(a.size(), 120u);
  ASSERT_EQ(b.size(), a.size());
  size_t tags = 0;
  double worst = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(b[i].index, int(5 + i));
    EXPECT_EQ(b[i].frame_in_source, int(i));  // file order, whichever worker took the frame
    EXPECT_EQ(b[i].source, kCalib);
    ASSERT_EQ(b[i].tags.size(), a[i].tags.size()) << "frame " << i;
    for (size_t k = 0; k < a[i].tags.size(); ++k) {
      const TagDetection &x = a[i].tags[k], &y = b[i].tags[k];
      EXPECT_EQ(x.id, y.id);
      EXPECT_EQ(x.view, y.view);
      EXPECT_EQ(x.occluded, y.occluded);
      for (int c = 0; c < 4; ++c)
        worst = std::max(worst, std::hypot(x.corners[c].x - y.corners[c].x,
                                           x.corners[c].y - y.corners[c].y));
    }
    tags += a[i].tags.size();
  }
  EXPECT_GT(tags, 1000u);
  EXPECT_LT(worst, 1e-9) << "px";
}

TEST(DetectRecording, ErrorsNameTheRecording) {
  const std::string dir = testing::TempDir() + "/detect_recording";
  std::filesystem::create_directories(dir);
  const std::string junk = dir + "/junk.mkv";
  std::ofstream(junk) << "not a recording at all";
  for (int threads : {1, 2}) {
    TagDetector det;
    std::vector<FrameTags> frames;
    cv::Size size;
    base::Status s =
        detect_recording(junk, &det, nullptr, 0, &frames, &size, {}, nullptr, threads);
    EXPECT_FALSE(s.ok());
    EXPECT_NE(s.message.find("junk.mkv"), std::string::npos) << s.message;
    s = detect_recording(dir + "/missing.mkv", &det, nullptr, 0, &frames, &size, {}, nullptr,
                         threads);
    EXPECT_FALSE(s.ok());
    EXPECT_NE(s.message.find("missing.mkv"), std::string::npos) << s.message;
    EXPECT_TRUE(frames.empty());
  }
}

}  // namespace
}  // namespace mother::calib
