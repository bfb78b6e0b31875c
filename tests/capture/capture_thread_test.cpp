#include "capture/capture_thread.hpp"

#include <gtest/gtest.h>

#include <thread>

namespace mother::capture {
namespace {

using namespace std::chrono_literals;

// A scripted source: `count` frames, optionally slow, then kEnd or an error.
class ScriptedSource : public FrameSource {
 public:
  ScriptedSource(int count, std::chrono::microseconds period, Status end)
      : count_(count), period_(period), end_(std::move(end)) {
    info_.kind = "test";
    info_.name = "scripted";
  }
  Status start() override { return Status::Ok(); }
  Status next(Frame* f, int timeout_ms) override {
    if (infinite_) {
      std::this_thread::sleep_for(std::chrono::milliseconds(timeout_ms));
      return Status::Error(ETIMEDOUT, "no frame");
    }
    if (sent_ == count_) return end_;
    std::this_thread::sleep_for(period_);
    f->sequence = uint64_t(sent_);
    f->timestamp_us = 1000 + 40000 * sent_;
    f->payload.assign(16, uint8_t(sent_));
    ++sent_;
    return Status::Ok();
  }
  Status stop() override {
    stopped_ = true;
    return Status::Ok();
  }
  const SourceInfo& info() const override { return info_; }
  SourceStats stats() const override {
    SourceStats s;
    s.delivered = uint64_t(sent_);
    s.corrupt = 2;
    return s;
  }
  bool infinite_ = false;
  std::atomic<bool> stopped_{false};

 private:
  int count_, sent_ = 0;
  std::chrono::microseconds period_;
  Status end_;
  SourceInfo info_;
};

TEST(CaptureThread, FastConsumerSeesEveryFrameInOrder) {
  LatestSlot<Frame> slot;
  auto src = std::make_unique<ScriptedSource>(50, 2ms, Status::End());
  CaptureThread cap(std::move(src), &slot);
  ASSERT_TRUE(cap.start().ok());
  Frame f;
  std::vector<uint64_t> seen;
  while (slot.take(&f, 2s)) seen.push_back(f.sequence);
  cap.stop();
  EXPECT_TRUE(cap.status().is_end()) << cap.status().message;
  CaptureStats st = cap.stats();
  EXPECT_EQ(st.delivered, 50u);
  EXPECT_EQ(seen.size() + st.consumer_dropped, 50u);
  ASSERT_FALSE(seen.empty());
  EXPECT_EQ(seen.back(), 49u) << "the last frame always reaches the consumer";
  for (size_t i = 1; i < seen.size(); ++i) EXPECT_LT(seen[i - 1], seen[i]);
  EXPECT_EQ(st.corrupt, 2u) << "source counters are reported";
  EXPECT_FALSE(st.latency_valid) << "a test clock is not the host's";
}

TEST(CaptureThread, SlowConsumerNeverBlocksCaptureAndDropsAreCounted) {
  LatestSlot<Frame> slot;
  auto src = std::make_unique<ScriptedSource>(100, 500us, Status::End());
  CaptureThread cap(std::move(src), &slot);
  ASSERT_TRUE(cap.start().ok());
  Frame f;
  uint64_t taken = 0, last = 0;
  while (slot.take(&f, 2s)) {
    ++taken;
    last = f.sequence;
    std::this_thread::sleep_for(10ms);  // a tracker much slower than the camera
  }
  CaptureStats st = cap.stats();
  EXPECT_EQ(st.delivered, 100u);
  EXPECT_GT(st.consumer_dropped, 50u);
  EXPECT_EQ(taken + st.consumer_dropped, 100u);
  EXPECT_EQ(last, 99u);
}

TEST(CaptureThread, SourceErrorEndsTheThreadWithTheMessage) {
  LatestSlot<Frame> slot;
  auto src =
      std::make_unique<ScriptedSource>(5, 1ms, Status::Errno(ENODEV, "/dev/video7: VIDIOC_DQBUF"));
  CaptureThread cap(std::move(src), &slot);
  ASSERT_TRUE(cap.start().ok());
  Frame f;
  int n = 0;
  while (slot.take(&f, 2s)) ++n;
  EXPECT_TRUE(cap.finished());
  EXPECT_EQ(cap.status().code, ENODEV);
  EXPECT_NE(cap.status().message.find("/dev/video7"), std::string::npos);
  EXPECT_EQ(cap.status().exit_code(), 2);
  EXPECT_GE(n, 1);
}

TEST(CaptureThread, StopReturnsPromptlyOnAnIdleSourceAndStopsIt) {
  LatestSlot<Frame> slot;
  auto src = std::make_unique<ScriptedSource>(0, 0us, Status::End());
  src->infinite_ = true;
  ScriptedSource* raw = src.get();
  CaptureThreadOptions opt;
  opt.wait_ms = 20;
  CaptureThread cap(std::move(src), &slot, opt);
  ASSERT_TRUE(cap.start().ok());
  std::this_thread::sleep_for(30ms);
  auto t0 = std::chrono::steady_clock::now();
  cap.stop();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 500ms);
  EXPECT_TRUE(raw->stopped_);
  EXPECT_TRUE(cap.status().ok());
  EXPECT_TRUE(slot.closed());
}

TEST(CaptureThread, StallTimeoutReportsTheSource) {
  LatestSlot<Frame> slot;
  auto src = std::make_unique<ScriptedSource>(0, 0us, Status::End());
  src->infinite_ = true;
  CaptureThreadOptions opt;
  opt.wait_ms = 10;
  opt.stall_ms = 50;
  CaptureThread cap(std::move(src), &slot, opt);
  ASSERT_TRUE(cap.start().ok());
  Frame f;
  EXPECT_FALSE(slot.take(&f, 3s));
  EXPECT_EQ(cap.status().code, ETIMEDOUT);
  EXPECT_NE(cap.status().message.find("scripted"), std::string::npos);
}

TEST(CaptureThread, HookSeesEveryFrameEvenWhenTheConsumerDrops) {
  LatestSlot<Frame> slot;
  auto src = std::make_unique<ScriptedSource>(30, 0us, Status::End());
  CaptureThread cap(std::move(src), &slot);
  std::vector<uint64_t> hooked;
  cap.set_frame_hook([&](const Frame& f) { hooked.push_back(f.sequence); });
  ASSERT_TRUE(cap.start().ok());
  while (!cap.finished()) std::this_thread::sleep_for(1ms);
  cap.stop();
  ASSERT_EQ(hooked.size(), 30u);
  for (size_t i = 0; i < hooked.size(); ++i) EXPECT_EQ(hooked[i], i);
}

TEST(CaptureThreadOptions, CheckRejectsOutOfRange) {
  CaptureThreadOptions o;
  std::string why;
  EXPECT_TRUE(o.check(&why));
  o.wait_ms = 0;
  EXPECT_FALSE(o.check(&why));
  EXPECT_NE(why.find("wait_ms"), std::string::npos);
}

}  // namespace
}  // namespace mother::capture
