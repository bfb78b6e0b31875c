// capture/fake_v4l2_impl.hpp — internals of the fake V4L2 device (fake_v4l2*.cpp only).
#pragma once

#include <linux/videodev2.h>

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <numeric>
#include <set>
#include <string>
#include <vector>

#include "capture/fake_v4l2.hpp"

namespace mother::capture {

v4l2_fract fps_to_interval(double fps);
// A black image of the format, as a camera would send it.
std::vector<uint8_t> make_black_payload(const FakeStreamFormat& format);

struct FakeV4l2Device::Impl {
  using Clock = std::chrono::steady_clock;
  struct Buf {
    enum State { kDequeued, kQueued, kDone };
    std::unique_ptr<uint8_t[]> mem;
    State state = kDequeued;
    v4l2_buffer meta{};  // what DQBUF/QUERYBUF report once filled
    int maps = 0;        // live mmaps
    uint64_t frame_index = 0;
  };
  struct Control {
    v4l2_queryctrl q{};
    int64_t value = 0;
    std::vector<std::string> menu;  // by index; "" = not offered
  };

  // --- configuration
  FakeV4l2Config config;
  FakeStreamFormat format;
  std::unique_ptr<FakeFrameFeed> feed;
  std::vector<FakeFault> faults;
  // Frame index → calls left to fail, filled when that frame is first asked about (periodic
  // faults have no end); entries of frames already passed are dropped.
  std::map<uint64_t, uint64_t> eagain_left, eintr_left;
  v4l2_fract interval{1, 30};

  // --- state (guarded by mu)
  mutable std::mutex mu;
  std::condition_variable cv;
  std::set<int> fds;
  int next_fd = 0;
  int owner_fd = -1;
  std::vector<Buf> bufs;
  std::vector<Buf> orphans;  // freed while still mapped (fd closed): kept until munmap
  size_t buf_len = 0;
  std::deque<uint32_t> queued, done;
  bool streaming = false;
  bool last_produced = false;  // the LAST buffer is in the done queue or was dequeued
  bool last_dequeued = false;  // DQBUF now fails with EPIPE
  bool gone = false;           // enodev: the device vanished
  bool queue_error = false;    // eio / unreadable recording
  bool replug = false;         // gone by unplug: the node comes back at replug_at
  Clock::time_point replug_at;
  bool unplug_taken = false;  // the unplug at frame unplug_frame has fired (not again there)
  uint64_t unplug_frame = 0;
  uint64_t unplugs = 0;
  Clock::time_point hold_until{};  // stall: nothing is delivered before this
  bool stall_taken = false;        // the stall at frame stall_frame has fired
  uint64_t stall_frame = 0;
  Clock::time_point stream_start;
  bool have_ts0 = false;
  int64_t ts0 = 0;

  // --- position in the feed
  uint64_t produced = 0;  // index of the next frame to place (the pending one)
  uint64_t paced_drops = 0;
  Frame pending;
  bool have_pending = false;
  bool feed_ended = false;
  bool first_pass = true;
  uint64_t pass_frames = 0;  // frames read since the last rewind
  int64_t first_ts = 0, last_ts = 0;
  uint64_t first_seq = 0, last_seq = 0;
  int64_t loop_ts_offset = 0;
  uint64_t loop_seq_offset = 0;
  uint64_t gap_offset = 0;
  int64_t out_ts = 0;  // last placed timestamp and sequence (for the LAST buffer)
  uint64_t out_seq = 0;
  std::vector<uint8_t> black;

  std::vector<Control> controls;  // sorted by id

  // buffers and streaming (fake_v4l2.cpp)
  void fill_format(v4l2_format* f) const;
  size_t sizeimage() const;
  int reqbufs(int fd, v4l2_requestbuffers* r, uint32_t capture_type);
  void free_buffers_if_unmapped();
  void fill_buffer(uint32_t i, v4l2_buffer* b) const;
  int qbuf(int fd, v4l2_buffer* b, uint32_t capture_type);
  int dqbuf(int fd, v4l2_buffer* b, uint32_t capture_type);
  void stream_off();

  // frame production and faults (fake_v4l2_stream.cpp)
  bool take_fault(FakeFault::Kind kind, uint64_t frame);
  // A once-per-frame fault (unplug, stall) starting at `frame` that has not fired there yet.
  bool timed_fault_due(FakeFault::Kind kind, uint64_t frame, uint64_t* ms) const;
  void come_back();  // an unplugged node reappears: a fresh, idle device
  bool fault_covers(FakeFault::Kind kind, uint64_t frame) const;
  uint64_t next_dequeue_index() const;
  bool load_pending();
  void advance(Clock::time_point now);
  void place(const Frame& frame);
  void place_last();
  Clock::time_point due_time() const;

  // controls (fake_v4l2_controls.cpp)
  void init_controls();
  Control* find_control(uint32_t id);
  const Control* find_control(uint32_t id) const;
  void update_inactive();
  int queryctrl(v4l2_queryctrl* q);
  int querymenu(v4l2_querymenu* m);
  int g_ctrl(v4l2_control* c);
  int s_ctrl(v4l2_control* c);
};

}  // namespace mother::capture
