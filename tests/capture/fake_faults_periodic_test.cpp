// The fake device's repeating faults (KIND@N[xCOUNT]/PERIOD) and its stall: parsed with clear
// errors, and delivered at N, N + PERIOD, … through the real V4L2 source.
#include <gtest/gtest.h>

#include <chrono>

#include "capture/fake_v4l2.hpp"
#include "tests/capture/fake_v4l2_test_util.hpp"

namespace mother::capture {
namespace {

using testing::drain;
using testing::mjpeg_frames;

struct Outcome {
  Status end;
  std::vector<Frame> frames;
  SourceStats stats;
};

Outcome run(std::vector<Frame> frames, const std::string& faults, const std::string& name) {
  Outcome r;
  SourceOptions opt;
  opt.faults = faults;
  std::unique_ptr<FrameSource> src;
  Status s = open_fake_source_from_frames(std::move(frames), name, opt, &src);
  EXPECT_TRUE(s.ok()) << s.message;
  if (!s.ok()) return r;
  EXPECT_TRUE(src->start().ok());
  r.end = drain(src.get(), &r.frames, 1000);
  r.stats = src->stats();
  return r;
}

TEST(FakeFaultsPeriodic, ParsesThePeriodAndCountsForEveryKind) {
  std::vector<FakeFault> f;
  ASSERT_TRUE(
      parse_fake_faults("corrupt@100x2/150, EAGAIN@5/7, gap@3x4/10, unplug@900x1500, stall@9", &f)
          .ok());
  ASSERT_EQ(f.size(), 5u);
  EXPECT_EQ(f[0].kind, FakeFault::Kind::kCorrupt);
  EXPECT_EQ(f[0].frame, 100u);
  EXPECT_EQ(f[0].count, 2u);
  EXPECT_EQ(f[0].period, 150u);
  EXPECT_EQ(f[1].kind, FakeFault::Kind::kEagain);
  EXPECT_EQ(f[1].count, 1u);
  EXPECT_EQ(f[1].period, 7u);
  EXPECT_EQ(f[3].kind, FakeFault::Kind::kUnplug);
  EXPECT_EQ(f[3].count, 1500u);  // ms away
  EXPECT_EQ(f[3].period, 0u);
  EXPECT_EQ(f[4].kind, FakeFault::Kind::kStall);
  EXPECT_EQ(f[4].count, 1000u);  // the default silence, ms
}

TEST(FakeFaultsPeriodic, OccurrencesStartAndCoverAsDocumented) {
  FakeFault f;
  f.kind = FakeFault::Kind::kCorrupt;
  f.frame = 100;
  f.count = 2;
  f.period = 150;
  for (uint64_t k : {100, 101, 250, 251, 400}) EXPECT_TRUE(f.covers(k)) << k;
  for (uint64_t k : {0, 99, 102, 249, 252, 399}) EXPECT_FALSE(f.covers(k)) << k;
  EXPECT_TRUE(f.starts_at(250));
  EXPECT_FALSE(f.starts_at(251));
  f.period = 0;  // once
  EXPECT_FALSE(f.covers(250));
  EXPECT_TRUE(f.starts_at(100));
  EXPECT_FALSE(f.starts_at(250));
}

TEST(FakeFaultsPeriodic, BadPeriodsAreRefusedNamingTheItem) {
  const std::pair<const char*, const char*> bad[] = {
      {"corrupt@10x5/3", "COUNT 5 > PERIOD 3"},
      {"corrupt@10/0", "PERIOD must be a number >= 1"},
      {"corrupt@10/", "PERIOD must be a number >= 1"},
      {"corrupt@10/x", "PERIOD must be a number >= 1"},
      {"enodev@10/20", "enodev takes no period"},
      {"end@10/20", "end takes no period"},
      {"end@10x2", "end takes no count"},
      {"eio@10/20", "eio takes no period"},
      {"unplug@10x0", "COUNT (ms) must be a number >= 1"},
      {"corrupt@/5", "N must be a frame index"},
      {"wobble@1/5", "unknown kind 'wobble'"},
  };
  for (const auto& [script, why] : bad) {
    std::vector<FakeFault> f;
    const Status s = parse_fake_faults(std::string("gap@1,") + script, &f);
    EXPECT_EQ(s.code, Status::kBadInput) << script;
    EXPECT_NE(s.message.find(why), std::string::npos) << script << ": " << s.message;
    EXPECT_NE(s.message.find(std::string("'") + script + "'"), std::string::npos) << s.message;
  }
}

TEST(FakeFaultsPeriodic, CorruptEveryPeriodCutsExactlyThoseFrames) {
  Outcome r = run(mjpeg_frames(20), "corrupt@2x2/7", "periodic_corrupt.mkv");
  EXPECT_TRUE(r.end.is_end()) << r.end.message;
  // The V4L2 source skips a truncated MJPEG and counts it: exactly frames 2, 3, 9, 10, 16, 17.
  std::vector<uint64_t> got;
  for (const Frame& f : r.frames) got.push_back(f.sequence - testing::kFirstSeq);
  const std::vector<uint64_t> want = {0, 1, 4, 5, 6, 7, 8, 11, 12, 13, 14, 15, 18, 19};
  EXPECT_EQ(got, want);
  EXPECT_EQ(r.stats.corrupt, 6u);
}

TEST(FakeFaultsPeriodic, EagainAndGapRepeatAtEveryOccurrence) {
  Outcome r = run(mjpeg_frames(20), "eagain@1x2/5,gap@4x3/8", "periodic_eagain.mkv");
  EXPECT_TRUE(r.end.is_end()) << r.end.message;
  ASSERT_EQ(r.frames.size(), 20u);
  EXPECT_EQ(r.stats.retries, 8u);  // 2 at each of frames 1, 6, 11, 16
  // Sequences jump by 3 before frames 4, 12 (and 20, past the end): 6 skipped numbers.
  const uint64_t s0 = testing::kFirstSeq;
  EXPECT_EQ(r.frames[3].sequence, s0 + 3);
  EXPECT_EQ(r.frames[4].sequence, s0 + 4 + 3);
  EXPECT_EQ(r.frames[12].sequence, s0 + 12 + 6);
  EXPECT_EQ(r.frames[19].sequence, s0 + 19 + 6);
  EXPECT_EQ(r.stats.driver_dropped, 6u);
}

TEST(FakeFaultsPeriodic, StallSilencesTheDeviceThenEveryFrameComes) {
  using Clock = std::chrono::steady_clock;
  SourceOptions opt;
  opt.faults = "stall@4x300";
  std::unique_ptr<FrameSource> src;
  ASSERT_TRUE(open_fake_source_from_frames(mjpeg_frames(8), "stall.mkv", opt, &src).ok());
  ASSERT_TRUE(src->start().ok());
  std::vector<double> at_ms;
  const auto t0 = Clock::now();
  Frame f;
  Status s;
  while ((s = src->next(&f, 1000)).ok())
    at_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  EXPECT_TRUE(s.is_end()) << s.message;
  ASSERT_EQ(at_ms.size(), 8u);  // nothing lost
  EXPECT_GE(at_ms[4] - at_ms[3], 290);
  EXPECT_LT(at_ms[3], 200);  // the frames before come at once (unpaced)
}

TEST(FakeFaultsPeriodic, PacedStallShiftsTheTimelineWithoutDrops) {
  SourceOptions opt;
  opt.faults = "stall@3x200";
  opt.paced = true;
  std::unique_ptr<FrameSource> src;
  ASSERT_TRUE(open_fake_source_from_frames(mjpeg_frames(8), "stall_paced.mkv", opt, &src).ok());
  ASSERT_TRUE(src->start().ok());
  std::vector<Frame> frames;
  Status s = drain(src.get(), &frames, 1000);
  EXPECT_TRUE(s.is_end()) << s.message;
  ASSERT_EQ(frames.size(), 8u);
  EXPECT_EQ(src->stats().driver_dropped, 0u);
  // Stamped at delivery: the step across the stall is the recorded one plus the silence.
  const int64_t step = frames[3].timestamp_us - frames[2].timestamp_us;
  EXPECT_GE(step, 200000 + testing::kStepTs - 2000);
  EXPECT_NEAR(double(frames[5].timestamp_us - frames[4].timestamp_us), testing::kStepTs, 2000);
}

TEST(FakeFaultsPeriodic, EndStopsALoopingStreamAtFrameN) {
  SourceOptions opt;
  opt.faults = "end@25";
  opt.loop = true;
  std::unique_ptr<FrameSource> src;
  ASSERT_TRUE(open_fake_source_from_frames(mjpeg_frames(10), "end_loop.mkv", opt, &src).ok());
  ASSERT_TRUE(src->start().ok());
  std::vector<Frame> frames;
  Status s = drain(src.get(), &frames, 1000);
  EXPECT_TRUE(s.is_end()) << s.message;
  EXPECT_EQ(frames.size(), 25u);  // two and a half loops
}

}  // namespace
}  // namespace mother::capture
