// base/clock.hpp — a monotonic stopwatch for the per-frame and per-step timings that the
// tracker, the demo and the reports print.
//
//   base::Stopwatch w;            // starts now
//   fit(...);
//   double us = w.elapsed_us();   // microseconds since construction (or restart())
//
// Monotonic (std::chrono::steady_clock): never jumps with the wall clock, so it is right for
// durations and wrong for timestamps that must match a camera driver's (those come with the
// frame, capture::Frame::timestamp_us). Threads: a value; one thread per stopwatch.
#pragma once

#include <time.h>

#include <chrono>

namespace mother::base {

class Stopwatch {
 public:
  Stopwatch() : t0_(std::chrono::steady_clock::now()) {}
  void restart() { t0_ = std::chrono::steady_clock::now(); }
  double elapsed_us() const {
    return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0_)
        .count();
  }
  double elapsed_s() const { return 1e-6 * elapsed_us(); }

 private:
  std::chrono::steady_clock::time_point t0_;
};

// This thread's CPU time, µs (CLOCK_THREAD_CPUTIME_ID): what a step cost the core it ran on,
// whatever else the machine was doing.
inline double thread_cpu_us() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e6 * double(ts.tv_sec) + 1e-3 * double(ts.tv_nsec);
}

}  // namespace mother::base
