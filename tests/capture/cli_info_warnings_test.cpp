// `mother info` on recordings that read to the end but are not what a camera writes: bytes after
// the last complete frame, sequences that repeat or go back, timestamps that do not follow the
// sequence. Each is a warning on stderr naming the file (exit 0); a clean file has none.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "capture/recording.hpp"
#include "capture/test_pattern.hpp"

namespace mother::capture {
namespace {

struct CmdResult {
  int code = -1;
  std::string out, err;
};

std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "cli_info_warn_" + std::to_string(::getpid()) + "_" + name;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

CmdResult mother(const std::string& args) {
  const std::string out = temp_path("stdout"), err = temp_path("stderr");
  const std::string cmd = std::string(MOTHER_BIN) + " " + args + " >" + out + " 2>" + err;
  const int st = std::system(cmd.c_str());
  CmdResult r;
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  std::remove(out.c_str());
  std::remove(err.c_str());
  return r;
}

// 20 pattern frames, 40 ms apart; `edit` may change each frame's sequence and timestamp.
std::string write_recording(const std::string& name,
                            void (*edit)(size_t i, uint64_t* seq, int64_t* ts)) {
  SourceOptions opt;
  opt.fourcc = kFourccMJPG;
  opt.width = 160;
  opt.height = 120;
  opt.fps = 25;
  std::unique_ptr<FrameSource> src;
  EXPECT_TRUE(open_pattern_source("frames=20", opt, &src).ok());
  EXPECT_TRUE(src->start().ok());
  const std::string path = temp_path(name);
  RecordingWriter w;
  EXPECT_TRUE(w.open(path, src->info()).ok());
  Frame f;
  for (size_t i = 0; src->next(&f, 100).ok(); ++i) {
    f.sequence = i;
    f.timestamp_us = 1000000 + int64_t(i) * 40000;
    if (edit) edit(i, &f.sequence, &f.timestamp_us);
    EXPECT_TRUE(w.write(f).ok());
  }
  EXPECT_TRUE(w.close().ok());
  return path;
}

TEST(CliInfoWarnings, ACleanRecordingHasNone) {
  const std::string rec = write_recording("clean.mkv", nullptr);
  const CmdResult r = mother("info " + rec);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
  const CmdResult j = mother("info --json " + rec);
  EXPECT_TRUE(nlohmann::json::parse(j.out)["warnings"].empty()) << j.out;
  std::remove(rec.c_str());
}

TEST(CliInfoWarnings, TrailingBytesAfterTheLastFrame) {
  const std::string rec = write_recording("trailing.mkv", nullptr);
  std::ofstream(rec, std::ios::binary | std::ios::app) << std::string(777, '\x5a');
  const CmdResult r = mother("info " + rec);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("frames:    20"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("mother info: warning: " + rec + ": 777 trailing byte(s)"),
            std::string::npos)
      << r.err;
  const CmdResult j = mother("info --json " + rec);
  EXPECT_EQ(j.code, 0);
  EXPECT_EQ(nlohmann::json::parse(j.out)["warnings"].size(), 1u) << j.out;
  std::remove(rec.c_str());
}

TEST(CliInfoWarnings, SequenceThatRepeatsOrGoesBack) {
  const std::string rec = write_recording("seq.mkv", [](size_t i, uint64_t* seq, int64_t*) {
    if (i == 7) *seq = 6;   // repeats frame 6's
    if (i == 12) *seq = 3;  // goes back
  });
  const CmdResult r = mother("info " + rec);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find(rec + ": frame 7: sequence 6 after 6 (2 frame(s) whose sequence does "
                             "not follow)"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find("timestamp does not follow"), std::string::npos) << r.err;
  std::remove(rec.c_str());
}

TEST(CliInfoWarnings, TimestampThatDoesNotFollowTheSequence) {
  // Frame 9 comes 2 s after frame 8 although its sequence follows (the writer keeps it).
  const std::string rec = write_recording("ts.mkv", [](size_t i, uint64_t*, int64_t* ts) {
    if (i >= 9) *ts += 2000000;
  });
  const CmdResult r = mother("info " + rec);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find(rec + ": frame 9: timestamp "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("(1 frame(s) whose timestamp does not follow)"), std::string::npos) << r.err;
  std::remove(rec.c_str());
}

}  // namespace
}  // namespace mother::capture
