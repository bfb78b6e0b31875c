// The fake V4L2 device's frame production: feed → buffers, pacing, loops and injected faults.
#include <linux/videodev2.h>

#include <algorithm>
#include <cstring>

#include "capture/fake_v4l2_impl.hpp"

namespace mother::capture {

bool FakeV4l2Device::Impl::take_fault(FakeFault::Kind kind, uint64_t frame) {
  std::map<uint64_t, uint64_t>& left = kind == FakeFault::Kind::kEagain ? eagain_left : eintr_left;
  left.erase(left.begin(), left.lower_bound(frame));  // frames passed: nothing more to fail
  auto it = left.find(frame);
  if (it == left.end()) {
    uint64_t n = 0;
    for (const auto& f : faults)
      if (f.kind == kind && f.starts_at(frame)) n += f.count;
    it = left.emplace(frame, n).first;
  }
  if (it->second == 0) return false;
  --it->second;
  return true;
}

bool FakeV4l2Device::Impl::timed_fault_due(FakeFault::Kind kind, uint64_t frame,
                                           uint64_t* ms) const {
  // Fired at this frame already (the frame stays pending through the fault): not again.
  if (kind == FakeFault::Kind::kUnplug && unplug_taken && unplug_frame == frame) return false;
  if (kind == FakeFault::Kind::kStall && stall_taken && stall_frame == frame) return false;
  for (const auto& f : faults)
    if (f.kind == kind && f.starts_at(frame)) {
      *ms = f.count;
      return true;
    }
  return false;
}

void FakeV4l2Device::Impl::come_back() {
  // Every fd of the vanished node was closed or is dead: the driver probes afresh. The feed's
  // position (the pending frame), sequences and the loop offsets go on, as the world does.
  gone = false;
  replug = false;
  streaming = false;
  queued.clear();
  done.clear();
  last_produced = last_dequeued = false;
  have_ts0 = false;
}

bool FakeV4l2Device::Impl::fault_covers(FakeFault::Kind kind, uint64_t frame) const {
  for (const auto& f : faults) {
    if (f.kind != kind) continue;
    if (kind == FakeFault::Kind::kEnodev || kind == FakeFault::Kind::kEio ||
        kind == FakeFault::Kind::kEnd) {
      if (frame >= f.frame) return true;
    } else if (f.covers(frame)) {
      return true;
    }
  }
  return false;
}

uint64_t FakeV4l2Device::Impl::next_dequeue_index() const {
  return done.empty() ? produced : bufs[done.front()].frame_index;
}

bool FakeV4l2Device::Impl::load_pending() {
  if (have_pending || feed_ended) return true;
  Status s = feed->read(&pending);
  if (s.is_end() && config.loop && pass_frames > 0) {
    Status r = feed->rewind();
    if (!r.ok()) {
      queue_error = true;
      return false;
    }
    const int64_t step_us = int64_t(1e6 / format.fps);
    loop_ts_offset += last_ts - first_ts + step_us;
    loop_seq_offset += last_seq - first_seq + 1;
    first_pass = false;
    pass_frames = 0;
    s = feed->read(&pending);
  }
  if (s.is_end()) {
    feed_ended = true;
    return true;
  }
  if (!s.ok()) {  // a damaged recording: the driver's queue goes into its error state
    queue_error = true;
    return false;
  }
  if (first_pass) {
    if (pass_frames == 0) {
      first_ts = pending.timestamp_us;
      first_seq = pending.sequence;
    }
    last_ts = pending.timestamp_us;
    last_seq = pending.sequence;
  }
  ++pass_frames;
  pending.timestamp_us += loop_ts_offset;
  pending.sequence += loop_seq_offset;
  have_pending = true;
  return true;
}

FakeV4l2Device::Impl::Clock::time_point FakeV4l2Device::Impl::due_time() const {
  if (!have_ts0 || !have_pending) return Clock::now();
  return stream_start + std::chrono::microseconds(pending.timestamp_us - ts0);
}

void FakeV4l2Device::Impl::advance(Clock::time_point now) {
  if (!streaming || gone || queue_error) return;
  for (;;) {
    if (last_produced) return;
    if (now < hold_until) return;  // a stall: the camera is silent
    if (!feed_ended && fault_covers(FakeFault::Kind::kEnd, produced)) {
      feed_ended = true;  // as if the recording ended here; a frame read ahead is dropped
      have_pending = false;
    }
    if (!load_pending()) {
      cv.notify_all();
      return;
    }
    if (feed_ended) {
      if (queued.empty()) return;
      place_last();
      return;
    }
    if (config.paced) {
      if (!have_ts0) {
        ts0 = pending.timestamp_us;
        have_ts0 = true;
      }
      if (now < due_time()) return;
    } else if (queued.empty() || !done.empty()) {
      // Unpaced: a frame "arrives" when one is asked for and a buffer is free for it, never
      // ahead of the reader (so a fault at frame N comes after frames < N were all dequeued).
      return;
    }
    if (fault_covers(FakeFault::Kind::kEnodev, produced)) {
      gone = true;
      cv.notify_all();
      return;
    }
    if (uint64_t ms = 0; timed_fault_due(FakeFault::Kind::kStall, produced, &ms)) {
      stall_taken = true;
      stall_frame = produced;
      hold_until = now + std::chrono::milliseconds(ms);
      if (config.paced) stream_start += std::chrono::milliseconds(ms);  // all due that much later
      return;
    }
    if (uint64_t away_ms = 0; timed_fault_due(FakeFault::Kind::kUnplug, produced, &away_ms)) {
      gone = true;  // the pending frame stays pending: the first one after the return
      replug = true;
      replug_at = now + std::chrono::milliseconds(away_ms);
      unplug_taken = true;
      unplug_frame = produced;
      ++unplugs;
      cv.notify_all();
      return;
    }
    if (fault_covers(FakeFault::Kind::kEio, produced)) {
      queue_error = true;
      cv.notify_all();
      return;
    }
    if (queued.empty()) {  // paced and the application holds every buffer: the frame is lost
      ++paced_drops;
      have_pending = false;
      ++produced;
      continue;
    }
    place(pending);
    have_pending = false;
    ++produced;
    if (!config.paced) return;  // one frame per demand
  }
}

void FakeV4l2Device::Impl::place(const Frame& frame) {
  const uint64_t k = produced;
  for (const auto& f : faults)
    if (f.kind == FakeFault::Kind::kGap && f.starts_at(k)) gap_offset += f.count;
  const std::vector<uint8_t>* payload = &frame.payload;
  if (fault_covers(FakeFault::Kind::kBlack, k)) {
    if (black.empty()) black = make_black_payload(format);
    payload = &black;
  }
  size_t n = payload->size();
  bool error = frame.corrupt;
  if (fault_covers(FakeFault::Kind::kCorrupt, k)) n /= 2;
  if (fault_covers(FakeFault::Kind::kEmpty, k)) n = 0;
  if (fault_covers(FakeFault::Kind::kError, k)) error = true;
  if (n > buf_len) {  // the payload does not fit: a real driver cuts it and flags the buffer
    n = buf_len;
    error = true;
  }
  uint32_t i = queued.front();
  queued.pop_front();
  Buf& b = bufs[i];
  if (n > 0) std::memcpy(b.mem.get(), payload->data(), n);
  std::memset(&b.meta, 0, sizeof b.meta);
  b.meta.index = i;
  b.meta.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  b.meta.memory = V4L2_MEMORY_MMAP;
  b.meta.bytesused = uint32_t(n);
  b.meta.flags = V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC | V4L2_BUF_FLAG_TSTAMP_SRC_SOE |
                 (error ? V4L2_BUF_FLAG_ERROR : 0);
  b.meta.field = V4L2_FIELD_NONE;
  // Paced, the frame "arrives" at its due time and is stamped with it on CLOCK_MONOTONIC, as a
  // driver stamps a buffer (steady_clock is CLOCK_MONOTONIC on Linux): frame.timestamp_us − ts0
  // after STREAMON, so the stamps' differences are the recorded ones. Unpaced, a frame has no
  // arrival (it is made when asked for): the recorded timestamp, deterministic like a replay.
  int64_t ts = frame.timestamp_us;
  if (config.paced && have_ts0)
    ts = std::chrono::duration_cast<std::chrono::microseconds>(stream_start.time_since_epoch())
             .count() +
         (frame.timestamp_us - ts0);
  int64_t sec = ts >= 0 ? ts / 1000000 : -((-ts + 999999) / 1000000);
  b.meta.timestamp.tv_sec = sec;
  b.meta.timestamp.tv_usec = ts - sec * 1000000;
  out_ts = ts;
  out_seq = frame.sequence + gap_offset;
  b.meta.sequence = uint32_t(out_seq);
  b.state = Buf::kDone;
  b.frame_index = k;
  done.push_back(i);
  cv.notify_all();
}

void FakeV4l2Device::Impl::place_last() {
  uint32_t i = queued.front();
  queued.pop_front();
  Buf& b = bufs[i];
  std::memset(&b.meta, 0, sizeof b.meta);
  b.meta.index = i;
  b.meta.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  b.meta.memory = V4L2_MEMORY_MMAP;
  b.meta.bytesused = 0;
  b.meta.flags = V4L2_BUF_FLAG_LAST | V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC;
  b.meta.field = V4L2_FIELD_NONE;
  b.meta.timestamp.tv_sec = out_ts / 1000000;
  b.meta.timestamp.tv_usec = out_ts % 1000000;
  b.meta.sequence = uint32_t(out_seq + 1);
  b.state = Buf::kDone;
  b.frame_index = produced;
  done.push_back(i);
  last_produced = true;
  cv.notify_all();
}

}  // namespace mother::capture
