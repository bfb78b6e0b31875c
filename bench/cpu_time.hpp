// bench/cpu_time.hpp — the calling thread's CPU time, for the benches' ratios to a baseline
// measured in the same run.
//
//   const double t0 = mother::bench::thread_cpu_seconds();  ...;  dt = thread_cpu_seconds() - t0;
//
// Thread CPU time, not wall time: the machine is shared, and a busy neighbour must not skew the
// ratio between a piece of work and its baseline.
#pragma once

#include <time.h>

namespace mother::bench {

inline double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

}  // namespace mother::bench
