// capture/latest_slot.hpp — a one-place mailbox where the newest value wins.
//
// The capture thread must never wait for the tracker, and the tracker always wants the newest
// frame: the producer overwrites whatever the consumer has not taken yet (and the overwrite is
// counted as a consumer drop), the consumer takes at most one value at a time.
//
// Values move by swap, so in steady state nothing is allocated: put() hands back the previous
// (dropped or already consumed) object for the producer to refill, take() hands the consumer's
// old object back to the slot.
//
//   LatestSlot<Frame> slot;
//   // producer                               // consumer
//   Frame f; source->next(&f, 100);            Frame g;
//   slot.put(&f);   // f now holds a recycled  if (slot.take(&g, 50ms)) use(g);
//                   // frame: refill it
//   slot.close();   // wakes the consumer; take() then returns false once the slot is empty
//
// Pitfalls: after put(&v), v's contents are unspecified (a recycled value): never read it.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <utility>

namespace mother::capture {

template <class T>
class LatestSlot {
 public:
  // Publishes *value (swapped in); *value receives a recycled object.
  void put(T* value) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (full_) ++overwritten_;
      std::swap(value_, *value);
      full_ = true;
      ++published_;
    }
    cv_.notify_one();
  }

  // Waits up to `timeout` for a value; swaps it into *out. False on timeout or when closed
  // and empty.
  template <class Rep, class Period>
  bool take(T* out, std::chrono::duration<Rep, Period> timeout) {
    std::unique_lock<std::mutex> lock(mu_);
    if (!cv_.wait_for(lock, timeout, [&] { return full_ || closed_; })) return false;
    if (!full_) return false;
    std::swap(value_, *out);
    full_ = false;
    ++taken_;
    return true;
  }

  // Non-blocking take.
  bool try_take(T* out) { return take(out, std::chrono::milliseconds(0)); }

  void close() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      closed_ = true;
    }
    cv_.notify_all();
  }
  bool closed() const {
    std::lock_guard<std::mutex> lock(mu_);
    return closed_;
  }
  uint64_t published() const { return locked(published_); }
  uint64_t taken() const { return locked(taken_); }
  // Values the consumer never saw because a newer one replaced them.
  uint64_t overwritten() const { return locked(overwritten_); }

 private:
  uint64_t locked(const uint64_t& v) const {
    std::lock_guard<std::mutex> lock(mu_);
    return v;
  }
  mutable std::mutex mu_;
  std::condition_variable cv_;
  T value_{};
  bool full_ = false, closed_ = false;
  uint64_t published_ = 0, taken_ = 0, overwritten_ = 0;
};

}  // namespace mother::capture
