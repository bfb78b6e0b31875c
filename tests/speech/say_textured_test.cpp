// `mother say` with a textured model (`mother textures` of the corpus fixture, built once per
// run in a temporary directory): the video is the textured talking head (render/offscreen.hpp)
// with the voice muxed in, and --view plays it in the avatar window. The window test needs a
// display (run the suite under `xvfb-run -a`); without one it checks the clear refusal instead.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>

#include "tests/common/run_command.hpp"
#include "tests/common/truth_files.hpp"

#ifndef MOTHER_BIN
#define MOTHER_BIN "mother"
#endif

namespace {

namespace fs = std::filesystem;
const std::string kSrc = MOTHER_SOURCE_DIR;
const std::string kData = kSrc + "/tests/speech/data/";
const std::string kBin = MOTHER_BIN;

int sh(const std::string& cmd, std::string* out = nullptr) {
  const mother::testing_util::CommandRun r = mother::testing_util::run_command(cmd);
  if (out) *out = r.out;
  return r.exit_code;
}

bool have_display() {
  const char* d = std::getenv("DISPLAY");
  return d && *d;
}

class SayTextured : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = testing::TempDir() + "/speech_textured_" + std::to_string(::getpid());
    fs::create_directories(dir_);
    model_ = dir_ + "/model.yaml";
    std::string out;
    const truth_util::TruthFiles tf = truth_util::truth_files(kSrc + "/fixtures/corpus.truth.json");
    ASSERT_EQ(sh(kBin + " build-model " + tf.points + " --labels " + kSrc +
                     "/fixtures/corpus.labels.yaml --out " + model_,
                 &out),
              0)
        << out;
    ASSERT_EQ(
        sh(kBin + " textures " + kSrc + "/fixtures/corpus.mkv --model " + model_ + " --rig " +
               tf.rig + " --labels " + kSrc + "/fixtures/corpus.labels.yaml --points " + tf.points,
           &out),
        0)
        << out;
    ASSERT_TRUE(fs::exists(dir_ + "/model.textures")) << out;
    ASSERT_EQ(sh(kBin + " learn-coartic " + kData + "vcv.track.csv --labels " + kData +
                     "vcv.labels.yaml --model " + model_ + " --out " + dir_ + "/coartic.yaml",
                 &out),
              0)
        << out;
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  std::string say(const std::string& extra) const {
    return kBin + " say 'apa' --model " + model_ + " --coartic " + dir_ + "/coartic.yaml " + extra;
  }
  static std::string dir_, model_;
};
std::string SayTextured::dir_, SayTextured::model_;

TEST_F(SayTextured, VideoIsTheTexturedHeadWithAudio) {
  const std::string mp4 = dir_ + "/say.mp4";
  std::string out;
  ASSERT_EQ(sh(say("--out " + mp4), &out), 0) << out;
  EXPECT_NE(out.find("rendering"), std::string::npos) << out;
  EXPECT_EQ(out.find("no textures"), std::string::npos) << out;
  std::string probe;
  ASSERT_EQ(
      sh("ffprobe -v error -show_entries stream=codec_type,duration -of csv=p=0 " + mp4, &probe), 0)
      << probe;
  std::istringstream in(probe);
  std::string line;
  double video = -1, audio = -1;
  while (std::getline(in, line)) {
    const auto comma = line.find(',');
    if (comma == std::string::npos) continue;
    (line.substr(0, comma) == "video" ? video : audio) = std::stod(line.substr(comma + 1));
  }
  ASSERT_GT(video, 1.0) << probe;
  EXPECT_NEAR(video, audio, 0.01) << probe;  // audio padded to whole frames
  // A frame of the open [a]: the avatar's dark background (BGR 48 40 36) in the corner — the
  // mesh drawing's is white — and the face's skin texture on at least 5 % of the picture.
  const std::string png = dir_ + "/frame.png";
  ASSERT_EQ(sh("ffmpeg -v error -y -ss 0.45 -i " + mp4 + " -frames:v 1 " + png, &out), 0) << out;
  const cv::Mat img = cv::imread(png);
  ASSERT_FALSE(img.empty());
  ASSERT_EQ(img.cols, 640);
  const cv::Vec3b corner = img.at<cv::Vec3b>(img.rows - 5, img.cols - 5);
  EXPECT_NEAR(corner[0], 48, 12);
  EXPECT_NEAR(corner[1], 40, 12);
  EXPECT_NEAR(corner[2], 36, 12);
  int skin = 0;  // the textured face's skin: red well over blue, bright
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const cv::Vec3b& p = img.at<cv::Vec3b>(y, x);
      skin += p[2] > 110 && p[2] > p[0] + 25;
    }
  EXPECT_GT(skin, img.total() / 20) << "no textured face in the frame";
}

TEST_F(SayTextured, ViewPlaysInTheAvatarWindow) {
  std::string out;
  if (!have_display()) {
    // No display: a clear refusal naming the way out.
    EXPECT_EQ(sh(say("--view"), &out), 2) << out;
    EXPECT_NE(out.find("xvfb-run"), std::string::npos) << out;
    GTEST_SKIP() << "no DISPLAY: run under xvfb-run -a for the avatar window";
  }
  const std::string shot = dir_ + "/view.png";
  ASSERT_EQ(sh(say("--view --view-frames 8 --view-screenshot " + shot), &out), 0) << out;
  EXPECT_NE(out.find("avatar window: 8 frames"), std::string::npos) << out;
  EXPECT_NE(out.find("wrote " + shot), std::string::npos) << out;
  const cv::Mat img = cv::imread(shot);
  ASSERT_FALSE(img.empty());
  cv::Scalar mean, sd;
  cv::meanStdDev(img, mean, sd);
  EXPECT_GT(sd[2], 20) << "the window showed a flat picture";
}

TEST_F(SayTextured, ViewNeedsTextures) {
  fs::copy_file(model_, dir_ + "/bare.yaml", fs::copy_options::overwrite_existing);
  std::string out;
  EXPECT_EQ(sh(kBin + " say 'apa' --model " + dir_ + "/bare.yaml --coartic " + dir_ +
                   "/coartic.yaml --view",
               &out),
            2)
      << out;
  EXPECT_NE(out.find("no textures"), std::string::npos) << out;
}

}  // namespace
