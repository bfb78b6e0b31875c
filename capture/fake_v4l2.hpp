// capture/fake_v4l2.hpp — a fake V4L2 capture device behind the syscall seam (v4l2_sys.hpp).
//
// No camera and no kernel modules (vivid, v4l2loopback) are available where tests run, so the
// V4L2 backend is exercised against this: a V4l2Sys that behaves like a uvcvideo-style driver and
// plays a sequence of frames (a recording, or in-memory frames), with faults injected on demand.
// The real V4L2 source code (v4l2_source.hpp) runs unchanged on top of it.
//
//   std::unique_ptr<FrameSource> src;
//   SourceOptions opt;
//   opt.faults = "eagain@10x5,gap@20x3,enodev@40";
//   Status s = open_fake_source("rec.mkv", opt, &src);   // info().kind "fake", name "fake:rec.mkv"
//   // ... src->start(), src->next() exactly as for a camera.
//
//   // Lower level, for tests: the device itself, to hand to open_v4l2_source().
//   FakeV4l2Config cfg;                                  // cfg.device_path = "/dev/video0"
//   std::unique_ptr<FakeV4l2Device> dev;
//   s = FakeV4l2Device::from_frames(frames, cfg, &dev);
//   s = open_v4l2_source(cfg.device_path, opt, &src, dev.get());   // dev must outlive src
//
// What the device does (each as a real driver, per the V4L2 spec):
// - open(): only cfg.device_path opens (others: ENOENT); any number of fds; the fd that called
//   REQBUFS owns the buffers, other fds get EBUSY for streaming ioctls.
// - QUERYCAP: driver "mother-fake", card "mother fake V4L2", bus "platform:mother-fake", caps
//   VIDEO_CAPTURE | STREAMING (META_CAPTURE instead when cfg.capture_node is false, like the
//   metadata node uvcvideo adds per camera).
// - ENUM_FMT / ENUM_FRAMESIZES / ENUM_FRAMEINTERVALS: exactly the frames' format, size and rate
//   (it offers only what it can deliver). S_FMT/TRY_FMT snap any request to it, S_FMT while
//   buffers exist is EBUSY. S_PARM snaps to the one frame interval; G_PARM reads it back.
// - REQBUFS (MMAP only): grants clamp(count, cfg.min_buffers, cfg.max_buffers); 0 frees, EBUSY
//   while streaming or while buffers are still mapped. QUERYBUF, mmap (memory the fake owns,
//   MAP_SHARED, offset from QUERYBUF), munmap. QBUF of a queued buffer: EINVAL.
// - STREAMON/STREAMOFF; DQBUF always non-blocking (EAGAIN when nothing is ready); poll() sleeps
//   until a frame is ready or the timeout. Unpaced (default): a frame is made ready when none
//   is and a buffer is queued (never ahead of the reader). Paced: frame i is due at STREAMON +
//   (ts_i − ts_first); a due frame finding no queued buffer is dropped, as a driver drops it (a
//   gap in `sequence`); frames done but not yet dequeued when the device vanishes are lost.
// - Unpaced, buffers carry the frames' own timestamps; paced, each buffer is stamped with its
//   delivery (due) time on CLOCK_MONOTONIC, spaced as recorded, like a driver's
//   (V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC | TSTAMP_SRC_SOE)
//   and sequences; frames recorded as corrupt come back with V4L2_BUF_FLAG_ERROR; payloads
//   larger than the buffer are cut and flagged ERROR.
// - End of the frames: one empty buffer with V4L2_BUF_FLAG_LAST, then DQBUF fails with EPIPE and
//   poll() reports POLLIN (as vb2 does after the last buffer). With cfg.loop it starts again,
//   sequences and timestamps still increasing.
// - Controls (QUERYCTRL with NEXT_CTRL, QUERYMENU, G_CTRL, S_CTRL), uvcvideo-like:
//     brightness int 0..255 (128); white_balance_automatic bool (1);
//     white_balance_temperature int 2800..6500 step 10 (4600, inactive while automatic);
//     auto_exposure menu {1 "Manual Mode", 3 "Aperture Priority Mode"} (3);
//     exposure_time_absolute int 3..2047, 100 µs units (current 156, default 250, inactive unless
//     auto_exposure is manual); focus_absolute int 0..250 (30, inactive while automatic);
//     focus_automatic_continuous bool (1); plus the "User Controls"/"Camera Controls" classes.
//   Unknown id: EINVAL. Setting an inactive or read-only control: EACCES (spec of VIDIOC_S_CTRL).
//   Out of range: ERANGE; a menu index the menu lacks: EINVAL; ints rounded to the step.
//   G/S_EXT_CTRLS and other ioctls: ENOTTY.
// - Once the device is gone (fault enodev or unplug): every ioctl fails with ENODEV, poll()
//   reports POLLERR | POLLHUP | POLLPRI, open() fails with ENOENT (the node vanished); close and
//   munmap still work. After unplug the node comes back (a cable pulled and pushed back in):
//   open() succeeds again once its time has passed, on a fresh stream (no buffers, not
//   streaming) that goes on at the frame that was due when it vanished, sequences and
//   timestamps still increasing. A source made by open_fake_source*() whose device vanished
//   this way parks the device when it is destroyed; the next open_fake_source*() with the same
//   name and fault script takes it back (ENOENT until the node is back), as a reopen of the same
//   /dev/videoN finds the same camera — that is how CaptureThread's reopen meets it again.
// - After fault eio: DQBUF fails with EIO and poll() reports POLLERR (vb2's queue error state). A
//   recording that cannot be read further behaves like eio.
//
// Fault script grammar (SourceOptions::faults; whitespace ignored, case-insensitive):
//   script := "" | fault { "," fault }
//   fault  := "ebusy"                       open() fails with EBUSY
//           | kind "@" N [ "x" COUNT ] [ "/" PERIOD ]
//                                           N: 0-based index of the frame in the fake's stream
//                                           (counted across loops and unplugs); COUNT ≥ 1,
//                                           default 1; PERIOD ≥ 1: the fault repeats at
//                                           N + k·PERIOD for every k ≥ 0 (a soak's steady
//                                           faults), e.g. corrupt@100x2/150 = frames 100, 101,
//                                           250, 251, 400, …; for the frame ranges (error,
//                                           empty, corrupt, black) COUNT ≤ PERIOD
//   kind   := "eagain"   COUNT DQBUF calls fail with EAGAIN just before frame N is dequeued
//           | "eintr"    COUNT poll() calls fail with EINTR just before frame N
//           | "gap"      sequence numbers jump by COUNT before frame N (no frame lost)
//           | "error"    frames N..N+COUNT−1 come with V4L2_BUF_FLAG_ERROR
//           | "empty"    frames N..N+COUNT−1 come with bytesused 0
//           | "corrupt"  frames N..N+COUNT−1 cut to half their size (a truncated MJPEG)
//           | "black"    frames N..N+COUNT−1 replaced by black frames of the same format
//                        (a JPEG of zeros for MJPG, Y 0 / chroma 128 for YUYV and NV12)
//           | "enodev"   the device vanishes for good when frame N is due (no COUNT, no
//                        PERIOD)
//           | "eio"      the queue enters the error state when frame N is due (no COUNT, no
//                        PERIOD)
//           | "unplug"   the device vanishes when frame N is due and its node comes back
//                        COUNT ms later (default 1000; here COUNT is a time): see above
//           | "stall"    the camera delivers nothing for COUNT ms (default 1000; a time)
//                        from when frame N is due; N and the frames behind it come that much
//                        later (paced: the timeline shifts, nothing is dropped)
//           | "end"      the stream ends before frame N (the LAST buffer, as at a recording's
//                        end), even with loop: a soak of a given length (no COUNT, no PERIOD)
//   e.g. "eagain@10x5,gap@20x3,error@30,empty@31,corrupt@32,black@50x12,enodev@40",
//   "corrupt@100/150,eagain@130x3/150,stall@600x2000,unplug@900x1500".
//   A bad script is kBadInput naming the offending item. Pitfall: the faults count the fake's
//   frames, not the reader's: paced, frames dropped for want of a buffer count too.
//
// Pitfalls: the device must outlive every source and fd made on it. It is thread-safe (one mutex;
// poll() waits without holding it), but the V4L2 source over it is single-threaded, as always.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "capture/frame.hpp"
#include "capture/source.hpp"
#include "base/status.hpp"
#include "capture/v4l2_sys.hpp"

namespace mother::capture {

using base::Status;  // the one error type of every room (base/status.hpp)

struct FakeFault {
  enum class Kind {
    kEbusy,
    kEagain,
    kEintr,
    kGap,
    kError,
    kEmpty,
    kCorrupt,
    kBlack,
    kEnodev,
    kEio,
    kUnplug,
    kStall,
    kEnd
  };
  Kind kind = Kind::kEbusy;
  uint64_t frame = 0;   // N
  uint64_t count = 1;   // COUNT (unplug: ms until the node comes back; stall: ms of silence)
  uint64_t period = 0;  // PERIOD: repeats every PERIOD frames; 0 = once

  // Whether an occurrence of the fault starts at frame k (N, N + PERIOD, …).
  bool starts_at(uint64_t k) const;
  // Whether frame k lies in an occurrence's COUNT frames (the frame-range kinds).
  bool covers(uint64_t k) const;
};
// Parses the grammar above; appends to *out.
Status parse_fake_faults(const std::string& script, std::vector<FakeFault>* out);

// Where the fake's frames come from (all of one fourcc and size).
class FakeFrameFeed {
 public:
  virtual ~FakeFrameFeed() = default;
  virtual Status read(Frame* frame) = 0;  // Ok, kEnd at the end, or an error (damaged file)
  virtual Status rewind() = 0;
};

struct FakeStreamFormat {
  uint32_t fourcc = 0;
  int width = 0, height = 0;
  int stride = 0;   // bytes per row; 0 = default for the format (0 for MJPG)
  double fps = 30;  // what ENUM_FRAMEINTERVALS and G_PARM report; pacing uses the timestamps
};

struct FakeV4l2Config {
  std::string device_path = "/dev/video0";  // the one path open() accepts
  std::string faults;                       // fault script, grammar above
  int min_buffers = 2;  // REQBUFS grants clamp(count, min_buffers, max_buffers), 1..32
  int max_buffers = 8;
  bool paced = false;        // deliver at the frames' timestamps (else as fast as asked)
  bool loop = false;         // start again at the end instead of signalling end of stream
  bool capture_node = true;  // false: a metadata node (no VIDEO_CAPTURE), skipped by listings
  int first_fd = 1000;       // fds handed out from here: give two fakes disjoint ranges

  bool check(std::string* why) const;
};

class FakeV4l2Device final : public V4l2Sys {
 public:
  static Status create(std::unique_ptr<FakeFrameFeed> feed, const FakeStreamFormat& format,
                       const FakeV4l2Config& config, std::unique_ptr<FakeV4l2Device>* out);
  // In-memory frames; format from the first frame, fps from the mean timestamp step.
  static Status from_frames(std::vector<Frame> frames, const FakeV4l2Config& config,
                            std::unique_ptr<FakeV4l2Device>* out);
  // A recording read with RecordingReader (capture/recording.hpp).
  static Status from_recording(const std::string& path, const FakeV4l2Config& config,
                               std::unique_ptr<FakeV4l2Device>* out);
  ~FakeV4l2Device() override;

  int open(const char* path, int flags) override;
  int close(int fd) override;
  int ioctl(int fd, unsigned long request, void* arg) override;
  void* mmap(void* addr, size_t length, int prot, int flags, int fd, off_t offset) override;
  int munmap(void* addr, size_t length) override;
  int poll(pollfd* fds, nfds_t nfds, int timeout_ms) override;

  // What tests look at.
  struct Counters {
    int open_fds = 0;
    int buffers = 0;  // allocated by REQBUFS
    int mapped = 0;   // live mmaps
    bool streaming = false;
    uint64_t produced = 0;     // frames taken from the feed (index of the next one)
    uint64_t paced_drops = 0;  // due frames dropped for want of a queued buffer (paced only)
    uint64_t unplugs = 0;      // times the device vanished by an unplug fault
    bool gone = false;         // the node is away (enodev, or unplug until it comes back)
  };
  // unplug: the device is away and will come back (and so is worth keeping for a reopen).
  bool replug_pending() const;
  // Whether open() would find the node now (not gone, or an unplug whose time has passed).
  bool node_present() const;
  Counters counters() const;
  // Current value of a control by CID; 0 when the fake has no such control.
  int64_t control_value(uint32_t id) const;

 private:
  FakeV4l2Device();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The real V4L2 source over a fake device playing `recording_path` (options.faults, paced, loop
// apply to the device). info().kind = "fake", info().name = "fake:" + recording_path; errors name
// "fake:PATH" as the device.
Status open_fake_source(const std::string& recording_path, const SourceOptions& options,
                        std::unique_ptr<FrameSource>* out);
// Same over in-memory frames; `name` appears as "fake:NAME" (for tests and benchmarks).
Status open_fake_source_from_frames(std::vector<Frame> frames, const std::string& name,
                                    const SourceOptions& options,
                                    std::unique_ptr<FrameSource>* out);
// The building block of both: opens the V4L2 source at `device_path` (the path `device` was
// configured with) over `device`, and returns a FrameSource owning both that reports kind "fake"
// and `name`.
Status wrap_fake_source(std::unique_ptr<FakeV4l2Device> device, const std::string& device_path,
                        const std::string& name, const SourceOptions& options,
                        std::unique_ptr<FrameSource>* out);
// The device parked under `name` (and options' faults, paced, loop) by a source destroyed while
// its device was unplugged (fault unplug): *found tells whether there was one; then Ok with *out
// over it, or ENOENT while its node is still away. Used by open_fake_source*().
Status take_parked_fake(const std::string& name, const SourceOptions& options,
                        std::unique_ptr<FrameSource>* out, bool* found);
// The device settings a SourceOptions asks for (faults, paced, loop), at `device_path`.
FakeV4l2Config fake_config_for(const SourceOptions& options, const std::string& device_path);

}  // namespace mother::capture
