// `mother record` and `mother info` end to end, through the real program (MOTHER_BIN).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <thread>

#include "capture/recording.hpp"

namespace mother::capture {
namespace {

struct CmdResult {
  int code = -1;
  std::string out, err;
};

std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "cli_rec_" + std::to_string(::getpid()) + "_" + name;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

CmdResult mother(const std::string& args) {
  std::string out = temp_path("stdout"), err = temp_path("stderr");
  std::string cmd = std::string(MOTHER_BIN) + " " + args + " >" + out + " 2>" + err;
  int st = std::system(cmd.c_str());
  CmdResult r;
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  std::remove(out.c_str());
  std::remove(err.c_str());
  return r;
}

TEST(CliRecord, RecordsThePatternAndInfoSummarisesIt) {
  std::string rec = temp_path("pattern.mkv");
  CmdResult r = mother("record --source 'pattern:frames=40,drop=7:8:20' --out " + rec +
                       " --format YUYV --size 160x120 --fps 30");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("recorded 40 frames"), std::string::npos) << r.out;
  CmdResult i = mother("info --json " + rec);
  ASSERT_EQ(i.code, 0) << i.err;
  auto j = nlohmann::json::parse(i.out);
  EXPECT_EQ(j["frames"], 40);
  EXPECT_EQ(j["fourcc"], "YUYV");
  EXPECT_EQ(j["width"], 160);
  EXPECT_EQ(j["height"], 120);
  EXPECT_EQ(j["gaps"], 2);
  EXPECT_EQ(j["missing"], 3);
  EXPECT_EQ(j["corrupt"], 0);
  // Sequences 0..42 at 30 fps span 1.4 s; 40 frames arrived: 39 intervals.
  EXPECT_NEAR(j["mean_fps"].get<double>(), 39 / 1.4, 0.01);
  EXPECT_NEAR(j["duration_s"].get<double>(), 1.4 + 1.4 / 39, 0.001);
  EXPECT_EQ(j["tags"]["pattern"], "frames=40,drop=7:8:20");
  EXPECT_EQ(j["complete"], true);
  CmdResult text = mother("info " + rec);
  EXPECT_EQ(text.code, 0);
  EXPECT_NE(text.out.find("frames:    40"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("YUYV 160x120"), std::string::npos) << text.out;

  // Re-recording the recording (file: source) is bit-exact.
  std::string copy = temp_path("copy.mkv");
  r = mother("record --source file:" + rec + " --out " + copy);
  ASSERT_EQ(r.code, 0) << r.err;
  RecordingReader a, b;
  ASSERT_TRUE(a.open(rec).ok());
  ASSERT_TRUE(b.open(copy).ok());
  Frame fa, fb;
  int n = 0;
  while (a.read(&fa).ok()) {
    ASSERT_TRUE(b.read(&fb).ok());
    EXPECT_EQ(fa.sequence, fb.sequence);
    EXPECT_EQ(fa.timestamp_us, fb.timestamp_us);
    EXPECT_TRUE(fa.payload == fb.payload);
    ++n;
  }
  EXPECT_EQ(n, 40);
  EXPECT_TRUE(b.read(&fb).is_end());
  std::remove(rec.c_str());
  std::remove(copy.c_str());
}

TEST(CliRecord, BitexactRecordingsAreByteIdentical) {
  std::string a = temp_path("a.mkv"), b = temp_path("b.mkv");
  ASSERT_EQ(mother("record --source pattern:frames=5 --size 64x48 --bitexact --out " + a).code, 0);
  ASSERT_EQ(mother("record --source pattern:frames=5 --size 64x48 --bitexact --out " + b).code, 0);
  EXPECT_EQ(slurp(a), slurp(b));
  std::remove(a.c_str());
  std::remove(b.c_str());
}

TEST(CliRecord, BadArgumentsExit2NamingTheArgument) {
  std::string out = temp_path("never.mkv");
  const std::string base = "record --source pattern:frames=3 --out " + out + " ";
  struct Case {
    std::string args, needle;
  } cases[] = {
      {base + "--size 640by480", "--size"},
      {base + "--size 0x480", "--size"},
      {base + "--format H264", "--format"},
      {base + "--control exposure", "--control"},
      {base + "--control exposure=fast", "--control"},
      {base + "--buffers 1", "buffers"},
      {base + "--frames 3 --seconds 2", "--frames"},
      {base + "--fps -5", "--fps"},
      {"record --source pattern:frames=3", "--out"},
      {"record --out " + out, "--source"},
      {"record --source 'pattern:bogus=1' --out " + out, "bogus"},
      {"record --source /nonexistent/thing --out " + out, "/nonexistent/thing"},
      {"record --source pattern:frames=3 --out /nonexistent-dir/x.mkv", "/nonexistent-dir/x.mkv"},
  };
  for (const Case& c : cases) {
    CmdResult r = mother(c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << c.args << "\n" << r.err;
  }
  std::remove(out.c_str());
}

TEST(CliInfo, MissingAndDamagedFiles) {
  CmdResult r = mother("info /nonexistent/rec.mkv");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("/nonexistent/rec.mkv"), std::string::npos) << r.err;
  r = mother("info");
  EXPECT_EQ(r.code, 2);

  std::string rec = temp_path("dmg.mkv");
  ASSERT_EQ(mother("record --source pattern:frames=30 --size 160x120 --out " + rec).code, 0);
  std::string bytes = slurp(rec);
  std::ofstream(rec, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size() / 2));
  r = mother("info " + rec);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("frames:"), std::string::npos) << r.out;  // what was readable
  EXPECT_NE(r.err.find(rec), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("frame "), std::string::npos) << r.err;
  r = mother("info --json " + rec);
  EXPECT_EQ(r.code, 2);
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["complete"], false);
  EXPECT_GT(j["frames"].get<int>(), 5);
  EXPECT_LT(j["frames"].get<int>(), 30);
  EXPECT_NE(j["error"].get<std::string>().find(rec), std::string::npos);
  std::remove(rec.c_str());
}

TEST(CliRecord, SourceFailingMidStreamFinalisesAndExits1) {
  // A damaged recording replayed as the source stands in for a camera unplugged mid-stream.
  std::string rec = temp_path("src.mkv"), out = temp_path("out.mkv");
  ASSERT_EQ(mother("record --source pattern:frames=30 --size 160x120 --out " + rec).code, 0);
  std::string bytes = slurp(rec);
  for (size_t i = bytes.size() / 2; i < bytes.size() / 2 + 64; ++i) bytes[i] = char(0xA5);
  std::ofstream(rec, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
  CmdResult r = mother("record --source file:" + rec + " --out " + out);
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find(rec), std::string::npos) << r.err;
  CmdResult i = mother("info --json " + out);
  ASSERT_EQ(i.code, 0) << i.err;  // the output is complete and finalised
  auto j = nlohmann::json::parse(i.out);
  EXPECT_GT(j["frames"].get<int>(), 5);
  EXPECT_LT(j["frames"].get<int>(), 30);
  std::remove(rec.c_str());
  std::remove(out.c_str());
}

class CliSignal : public ::testing::TestWithParam<int> {};

TEST_P(CliSignal, StopsCleanlyAndFinalises) {
  std::string out = temp_path("sig" + std::to_string(GetParam()) + ".mkv");
  pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::freopen("/dev/null", "w", stdout);
    std::freopen("/dev/null", "w", stderr);
    execl(MOTHER_BIN, MOTHER_BIN, "record", "--source", "pattern:", "--size", "64x48", "--fps",
          "50", "--paced", "--out", out.c_str(), (char*)nullptr);
    _exit(127);
  }
  // Wait until frames are being written (the handlers are installed before the file exists).
  auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (slurp(out).size() < 20000 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  kill(pid, GetParam());
  int st = 0;
  ASSERT_EQ(waitpid(pid, &st, 0), pid);
  ASSERT_TRUE(WIFEXITED(st));
  EXPECT_EQ(WEXITSTATUS(st), 0);
  RecordingSummary sum;
  Status s = summarize_recording(out, &sum);
  EXPECT_TRUE(s.ok()) << s.message;
  EXPECT_GT(sum.frames, 5u);
  EXPECT_NEAR(sum.mean_fps, 50, 5);
  std::remove(out.c_str());
}

INSTANTIATE_TEST_SUITE_P(Signals, CliSignal, ::testing::Values(SIGINT, SIGTERM),
                         [](const auto& p) { return p.param == SIGINT ? "SIGINT" : "SIGTERM"; });

}  // namespace
}  // namespace mother::capture
