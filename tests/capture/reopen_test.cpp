// A camera unplugged and plugged back: the fake's unplug fault (the node vanishes, comes back,
// the stream goes on) and CaptureThread's reopen after ENODEV (counted, timed, given up on).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>

#include "capture/capture_thread.hpp"
#include "capture/fake_v4l2.hpp"
#include "tests/capture/fake_v4l2_test_util.hpp"

namespace mother::capture {
namespace {

using namespace std::chrono_literals;
using testing::drain;
using testing::kFirstSeq;
using testing::mjpeg_frames;

Status open_fake(const std::vector<Frame>& frames, const std::string& name,
                 const std::string& faults, std::unique_ptr<FrameSource>* out) {
  SourceOptions opt;
  opt.faults = faults;
  return open_fake_source_from_frames(frames, name, opt, out);
}

TEST(FakeUnplug, TheNodeVanishesThenComesBackAndTheStreamGoesOn) {
  const auto frames = mjpeg_frames(12);
  const std::string name = "unplug_direct.mkv", faults = "unplug@5x200";
  std::unique_ptr<FrameSource> src;
  ASSERT_TRUE(open_fake(frames, name, faults, &src).ok());
  ASSERT_TRUE(src->start().ok());
  std::vector<Frame> got;
  Status s = drain(src.get(), &got, 500);
  EXPECT_EQ(s.code, ENODEV) << s.message;
  ASSERT_EQ(got.size(), 5u);
  src.reset();  // closed: the device is parked for the next open of the same spec
  // Still away: like open() on a missing node.
  s = open_fake(frames, name, faults, &src);
  EXPECT_EQ(s.code, ENOENT) << s.message;
  EXPECT_NE(s.message.find("fake:" + name), std::string::npos) << s.message;
  std::this_thread::sleep_for(250ms);
  ASSERT_TRUE((s = open_fake(frames, name, faults, &src)).ok()) << s.message;
  ASSERT_TRUE(src->start().ok());
  s = drain(src.get(), &got, 500);
  EXPECT_TRUE(s.is_end()) << s.message;
  // Every frame once, in order: the one due at the unplug comes first after the return.
  ASSERT_EQ(got.size(), 12u);
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_TRUE(got[i].payload == frames[i].payload) << i;
    EXPECT_EQ(got[i].sequence, kFirstSeq + i);
  }
}

TEST(FakeUnplug, AFreshSpecIsANewDeviceNotTheParkedOne) {
  const auto frames = mjpeg_frames(6);
  std::unique_ptr<FrameSource> src;
  ASSERT_TRUE(open_fake(frames, "unplug_other.mkv", "unplug@2x5000", &src).ok());
  ASSERT_TRUE(src->start().ok());
  std::vector<Frame> got;
  EXPECT_EQ(drain(src.get(), &got, 500).code, ENODEV);
  src.reset();
  // Another fault script is another device (the parked one is away for 5 s).
  ASSERT_TRUE(open_fake(frames, "unplug_other.mkv", "", &src).ok());
  ASSERT_TRUE(src->start().ok());
  got.clear();
  EXPECT_TRUE(drain(src.get(), &got, 500).is_end());
  EXPECT_EQ(got.size(), 6u);
}

TEST(CaptureThreadReopen, ReopensAfterEnodevAndCountsTheTimeLost) {
  const auto frames = mjpeg_frames(30);
  const std::string name = "reopen_thread.mkv", faults = "unplug@10x300";
  std::unique_ptr<FrameSource> src;
  ASSERT_TRUE(open_fake(frames, name, faults, &src).ok());
  LatestSlot<Frame> slot;
  CaptureThreadOptions opt;
  opt.reopen_s = 5;
  opt.reopen_interval_ms = 50;
  CaptureThread cap(std::move(src), &slot, opt);
  std::atomic<int> attempts{0}, hooks{0};
  std::vector<uint64_t> seen;  // the hook runs on the capture thread, for every frame
  cap.set_frame_hook([&](const Frame& f) { seen.push_back(f.sequence); });
  cap.set_reopener([&](std::unique_ptr<FrameSource>* out) {
    ++attempts;
    return open_fake(frames, name, faults, out);
  });
  cap.set_reopen_hook([&] {
    EXPECT_EQ(seen.size(), 10u);  // before the first frame back
    ++hooks;
  });
  ASSERT_TRUE(cap.start().ok());
  const auto t0 = std::chrono::steady_clock::now();
  while (!cap.finished() && std::chrono::steady_clock::now() - t0 < 10s)
    std::this_thread::sleep_for(10ms);
  cap.stop();
  EXPECT_TRUE(cap.status().is_end()) << cap.status().message;
  const CaptureStats st = cap.stats();
  EXPECT_EQ(st.reopens, 1u);
  EXPECT_EQ(hooks.load(), 1);
  EXPECT_GE(attempts.load(), 5);  // away 300 ms, tried every 50 ms
  EXPECT_GE(st.reopen_lost_s, 0.29);
  EXPECT_LT(st.reopen_lost_s, 2.0);
  EXPECT_EQ(st.delivered, 30u);
  ASSERT_EQ(seen.size(), 30u);
  for (size_t i = 0; i < seen.size(); ++i) EXPECT_EQ(seen[i], kFirstSeq + i);
  EXPECT_EQ(cap.info().name, "fake:" + name);
}

TEST(CaptureThreadReopen, GivesUpAfterReopenSecondsNamingTheDevice) {
  const auto frames = mjpeg_frames(10);
  std::unique_ptr<FrameSource> src;
  ASSERT_TRUE(open_fake(frames, "gone_for_good.mkv", "enodev@4", &src).ok());
  LatestSlot<Frame> slot;
  CaptureThreadOptions opt;
  opt.reopen_s = 0.3;
  opt.reopen_interval_ms = 50;
  CaptureThread cap(std::move(src), &slot, opt);
  std::atomic<int> attempts{0};
  cap.set_reopener([&](std::unique_ptr<FrameSource>* out) {
    ++attempts;
    (void)out;
    return Status::Error(ENOENT, "/dev/video0: No such file or directory");
  });
  ASSERT_TRUE(cap.start().ok());
  const auto t0 = std::chrono::steady_clock::now();
  while (!cap.finished() && std::chrono::steady_clock::now() - t0 < 5s)
    std::this_thread::sleep_for(10ms);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_TRUE(cap.finished());
  EXPECT_LT(took, 1.5);
  const Status s = cap.status();
  EXPECT_EQ(s.code, ENODEV) << s.message;
  EXPECT_NE(s.message.find("fake:gone_for_good.mkv"), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("not back after"), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("No such file"), std::string::npos) << s.message;
  EXPECT_GE(attempts.load(), 4);
  EXPECT_EQ(cap.stats().reopens, 0u);
  EXPECT_EQ(cap.stats().delivered, 4u);
  cap.stop();
}

TEST(CaptureThreadReopen, ZeroSecondsEndsAtOnceWithoutTrying) {
  std::unique_ptr<FrameSource> src;
  ASSERT_TRUE(open_fake(mjpeg_frames(6), "no_reopen.mkv", "enodev@3", &src).ok());
  LatestSlot<Frame> slot;
  CaptureThreadOptions opt;
  opt.reopen_s = 0;
  CaptureThread cap(std::move(src), &slot, opt);
  std::atomic<int> attempts{0};
  cap.set_reopener([&](std::unique_ptr<FrameSource>*) {
    ++attempts;
    return Status::Ok();
  });
  ASSERT_TRUE(cap.start().ok());
  while (!cap.finished()) std::this_thread::sleep_for(5ms);
  EXPECT_EQ(cap.status().code, ENODEV) << cap.status().message;
  EXPECT_EQ(attempts.load(), 0);
  cap.stop();
}

TEST(CaptureThreadReopen, StopDuringTheReopenReturnsPromptly) {
  std::unique_ptr<FrameSource> src;
  ASSERT_TRUE(open_fake(mjpeg_frames(6), "stop_reopen.mkv", "enodev@2", &src).ok());
  LatestSlot<Frame> slot;
  CaptureThreadOptions opt;
  opt.reopen_s = 60;
  opt.reopen_interval_ms = 5000;
  CaptureThread cap(std::move(src), &slot, opt);
  cap.set_reopener([](std::unique_ptr<FrameSource>*) { return Status::Error(ENOENT, "gone"); });
  ASSERT_TRUE(cap.start().ok());
  std::this_thread::sleep_for(200ms);  // in the reopen's wait by now
  EXPECT_FALSE(cap.finished());
  const auto t0 = std::chrono::steady_clock::now();
  cap.stop();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 500ms);
  EXPECT_TRUE(cap.status().ok()) << cap.status().message;
}

TEST(CaptureThreadReopen, OptionsCheckRejectsOutOfRange) {
  std::string why;
  CaptureThreadOptions o;
  EXPECT_TRUE(o.check(&why)) << why;
  o.reopen_s = -1;
  EXPECT_FALSE(o.check(&why));
  EXPECT_NE(why.find("reopen_s"), std::string::npos);
  o.reopen_s = NAN;
  EXPECT_FALSE(o.check(&why));
  o.reopen_s = 10;
  o.reopen_interval_ms = 5;
  EXPECT_FALSE(o.check(&why));
  EXPECT_NE(why.find("reopen_interval_ms"), std::string::npos);
}

}  // namespace
}  // namespace mother::capture
