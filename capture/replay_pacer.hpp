// capture/replay_pacer.hpp — delivering a replay's frames at their recorded spacing (the
// `paced` option of file sources: recordings and other video files alike).
//
//   ReplayPacer pacer;               // restart() on start()
//   Status s = pacer.wait(frame.timestamp_us, timeout_ms, path);
//   if (!s.ok()) return s;           // ETIMEDOUT: not due within timeout_ms (try again)
//
// The first frame waited for is due at once; each later one at its timestamp's distance from
// the first's, on the steady clock. Used from the source's one thread.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <string>
#include <thread>

#include "base/status.hpp"

namespace mother::capture {

class ReplayPacer {
 public:
  void restart() { have_start_ = false; }

  // Sleeps until the frame stamped timestamp_us is due and returns Ok, or, when it is not due
  // within timeout_ms, sleeps timeout_ms and returns ETIMEDOUT naming `path`.
  base::Status wait(int64_t timestamp_us, int timeout_ms, const std::string& path) {
    using Clock = std::chrono::steady_clock;
    if (!have_start_) {
      have_start_ = true;
      wall0_ = Clock::now();
      pts0_ = timestamp_us;
    }
    const Clock::time_point due = wall0_ + std::chrono::microseconds(timestamp_us - pts0_);
    const Clock::time_point limit =
        Clock::now() + std::chrono::milliseconds(std::max(timeout_ms, 0));
    if (due > limit) {
      std::this_thread::sleep_until(limit);
      return base::Status::Error(ETIMEDOUT, path + ": next frame not due yet");
    }
    std::this_thread::sleep_until(due);
    return base::Status::Ok();
  }

 private:
  bool have_start_ = false;
  std::chrono::steady_clock::time_point wall0_;
  int64_t pts0_ = 0;
};

}  // namespace mother::capture
