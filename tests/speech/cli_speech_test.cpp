// `mother learn-coartic` and `mother say` end to end: files written, the mp4 has a video and an
// audio stream of the same duration (ffprobe), clear failures.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "tests/common/run_command.hpp"

#ifndef MOTHER_BIN
#define MOTHER_BIN "mother"
#endif

namespace {

const std::string kSrc = MOTHER_SOURCE_DIR;
const std::string kData = kSrc + "/tests/speech/data/";

int sh(const std::string& cmd, std::string* out = nullptr) {
  const mother::testing_util::CommandRun r = mother::testing_util::run_command(cmd);
  if (out) *out = r.out;
  return r.exit_code;
}

class Cli : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = testing::TempDir() + "/speech_cli";
    std::filesystem::create_directories(dir_);
    std::string out;
    ASSERT_EQ(sh(std::string(MOTHER_BIN) + " learn-coartic " + kData + "vcv.track.csv --labels " +
                     kData + "vcv.labels.yaml --model " + kData + "model.yaml --out " + dir_ +
                     "/coartic.yaml --plot " + dir_ + "/fig8",
                 &out),
              0)
        << out;
    EXPECT_NE(out.find("24 VCV tokens"), std::string::npos) << out;
  }
  static std::string dir_;
};
std::string Cli::dir_;

TEST_F(Cli, LearnWritesFigure8PerConsonant) {
  for (const char* c : {"p", "t", "k", "f", "s", "sh", "r", "l"})
    EXPECT_TRUE(std::filesystem::file_size(dir_ + "/fig8/fig8-" + c + ".png") > 1000) << c;
}

TEST_F(Cli, SayWritesVideoWithAudioOfTheSameDuration) {
  const std::string d = dir_;
  std::string out;
  ASSERT_EQ(sh(std::string(MOTHER_BIN) + " say 'apa, ipi, oupou' --model " + kData +
                   "model.yaml --coartic " + d + "/coartic.yaml --out " + d + "/say.mp4 --wav " +
                   d + "/say.wav --params " + d + "/say.csv --plot " + d + "/say.png --compare " +
                   kData + "apa.track.csv --compare-labels " + kSrc +
                   "/fixtures/apa-ipi-upu.labels.yaml",
               &out),
            0)
      << out;
  EXPECT_NE(out.find("100.0 % of full closure"), std::string::npos) << out;
  EXPECT_NE(out.find("9 of 9/9 phoneme events matched"), std::string::npos) << out;
  std::string probe;
  ASSERT_EQ(
      sh("ffprobe -v error -show_entries stream=codec_type,duration -of csv=p=0 " + d + "/say.mp4",
         &probe),
      0)
      << probe;
  std::istringstream in(probe);
  std::string line;
  double video = -1, audio = -1;
  while (std::getline(in, line)) {
    const auto comma = line.find(',');
    if (comma == std::string::npos) continue;
    const double dur = std::stod(line.substr(comma + 1));
    (line.substr(0, comma) == "video" ? video : audio) = dur;
  }
  ASSERT_GT(video, 1.0) << probe;
  ASSERT_GT(audio, 1.0) << probe;
  EXPECT_NEAR(video, audio, 0.01) << probe;  // audio padded to whole frames
  // CSV: the tracker's columns, one row per video frame.
  std::ifstream csv(d + "/say.csv");
  std::string head;
  std::getline(csv, head);
  EXPECT_EQ(head.rfind("frame,sequence,timestamp_us,jaw_opening,lip_protrusion,lip_closing", 0),
            0u);
  int rows = 0;
  while (std::getline(csv, line)) rows += !line.empty();
  EXPECT_NEAR(rows, video * 25, 1.5);
  EXPECT_GT(std::filesystem::file_size(d + "/say.wav"), 44u + 2u * 22050u);
}

TEST_F(Cli, SayRefusesBadText) {
  const std::string base = std::string(MOTHER_BIN) + " say %s --model " + kData +
                           "model.yaml --coartic " + dir_ + "/coartic.yaml --wav " + dir_ +
                           "/x.wav";
  auto run = [&](const std::string& text, const std::string& extra = "") {
    std::string cmd = base;
    cmd.replace(cmd.find("%s"), 2, text);
    std::string out;
    const int rc = sh(cmd + extra, &out);
    return std::make_pair(rc, out);
  };
  auto [rc, out] = run("''");
  EXPECT_EQ(rc, 2);
  EXPECT_NE(out.find("empty"), std::string::npos) << out;
  std::tie(rc, out) = run("'Hello world, my friend'");
  EXPECT_EQ(rc, 2);
  EXPECT_NE(out.find("not French"), std::string::npos) << out;
  std::tie(rc, out) = run("bonjour", " --voice no-such-voice");
  EXPECT_EQ(rc, 2);
  EXPECT_NE(out.find("unknown voice"), std::string::npos) << out;
}

}  // namespace
