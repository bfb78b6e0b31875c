// capture/libcamera_source.hpp — frames from a libcamera camera (Raspberry Pi cameras, UVC
// webcams through libcamera's uvcvideo pipeline, ...), behind the FrameSource interface.
//
// Usually reached through open_source("libcamera:ID", ...); the ID is what `mother devices`
// lists, or an index into that list ("libcamera:0").
//
//   SourceOptions opt;
//   opt.fourcc = kFourccYUYV; opt.width = 1280; opt.height = 720; opt.fps = 30;
//   opt.lock_exposure = true;                    // AE/AWB off once the first frames settled
//   opt.controls["brightness_milli"] = 200;      // float control Brightness = 0.2
//   std::unique_ptr<FrameSource> src;
//   Status s = open_libcamera_source("0", opt, &src);
//   if (!s.ok()) return s.exit_code();           // "libcamera:0: no libcamera cameras ..." → 2
//   std::cout << src->info().tags.at("libcamera_configuration");  // what the camera chose
//   s = src->start();
//   Frame f;
//   while ((s = src->next(&f, 1000)).ok() || s.is_timeout()) { ... }
//   src->stop();
//
// What it does: one process-wide libcamera CameraManager (started once, on first use, shared by
// every source and by list_libcamera_devices), camera acquired for the source's lifetime, a
// single Viewfinder stream, buffers allocated by libcamera and mapped read-only. Completed
// requests are handled on libcamera's own thread: the payload is copied into a FrameHandoff
// (below) and the request is re-queued at once, so a slow consumer never starves the camera.
// info().tags says what was asked and chosen: libcamera_requested, libcamera_configuration,
// libcamera_adjusted ("no" or "asked X, got Y"), libcamera_controls, lock_exposure.
//
// Pitfalls:
// - timestamp_us is CLOCK_BOOTTIME (libcamera's SensorTimestamp), not V4L2's CLOCK_MONOTONIC:
//   the two differ by the time the machine spent suspended.
// - The hand-off queue holds as many frames as libcamera granted buffers; when the consumer falls
// further behind, the
//   oldest frame is dropped and counted in SourceStats::driver_dropped together with the gaps in
//   the driver's own sequence numbers (both show up as gaps in Frame::sequence).
// - Frames libcamera flags as failed (FrameMetadata status) are counted as corrupt and skipped.
// - Controls by name use libcamera's names in lower case with '_' ("ExposureTime" →
//   "exposure_time", "AeEnable" → "ae_enable"). Values are integers: a float control takes the
//   integer value ("analogue_gain" = 2 → 2.0), or thousandths with the suffix "_milli"
//   ("brightness_milli" = -250 → -0.25). "frame_duration_limits" = D sets both limits to D µs.
//   Other array controls (colour_gains, ...) cannot be set by name. Setting exposure_time or
//   analogue_gain switches auto exposure off unless ae_enable is given too.
// - lock_exposure waits kLockSettleFrames frames for auto exposure / white balance to settle,
//   then switches AE, AWB and autofocus off, pinning the exposure, gain, colour gains and lens
//   position the camera last reported (cameras that report none keep what the driver holds).
// - After a hot-unplug next() returns ENODEV naming the camera; the source cannot be restarted.
// - start() after stop() is refused: stop() releases the camera; open a new source instead.
#pragma once

#include <chrono>
#include <condition_variable>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "capture/source.hpp"

#if MOTHER_HAVE_LIBCAMERA
namespace libcamera {
class CameraManager;
}
#endif

namespace mother::capture {

// Frames auto exposure gets before lock_exposure pins its values (≈0.3 s at 30 fps).
inline constexpr int kLockSettleFrames = 10;

// The hand-off from libcamera's completion thread (producer) to the capture thread (consumer):
// a short queue of frames, the SourceStats counters and the first error. Free of libcamera types
// so that tests can drive it without a camera.
//
//   FrameHandoff h(3);
//   uint64_t seq = h.sequence(md.sequence);         // producer, for every completed buffer
//   std::vector<uint8_t> buf = h.spare_buffer();     // reused storage: no allocation per frame
//   ...copy the planes into buf, build Frame f with seq...; h.push(std::move(f));
//   Status s = h.pop(&frame, 1000, "libcamera:0");  // consumer: Ok, ETIMEDOUT or the error
//
// Pitfalls: push() never waits; beyond `capacity` frames the oldest is dropped and counted in
// driver_dropped (the consumer sees it as a sequence gap). Call sequence() for failed buffers too,
// or their numbers would be counted as drops. After fail(), pop() still returns the frames
// already queued, then the error, forever.
class FrameHandoff {
 public:
  explicit FrameHandoff(size_t capacity = 3) { set_capacity(capacity); }
  void set_capacity(size_t capacity) {  // before streaming
    std::lock_guard lock(mu_);
    capacity_ = capacity < 1 ? 1 : capacity;
  }

  // Producer only. Extends the driver's 32-bit counter to 64 bits (wrap-around included) and
  // counts the gaps as drops. A repeated or backward number (the driver restarted its count)
  // continues our numbering without counting a drop.
  uint64_t sequence(uint32_t driver_sequence) {
    if (!have_sequence_) {
      have_sequence_ = true;
      last_driver_ = driver_sequence;
      return last_sequence_ = driver_sequence;
    }
    const uint32_t delta = driver_sequence - last_driver_;  // modulo 2^32
    last_driver_ = driver_sequence;
    if (delta == 0 || delta > 0x80000000u) return ++last_sequence_;
    if (delta > 1) {
      std::lock_guard lock(mu_);
      stats_.driver_dropped += delta - 1;
    }
    return last_sequence_ += delta;
  }
  void count_corrupt() {
    std::lock_guard lock(mu_);
    ++stats_.corrupt;
  }
  std::vector<uint8_t> spare_buffer() {
    std::lock_guard lock(mu_);
    if (spare_.empty()) return {};
    std::vector<uint8_t> b = std::move(spare_.back());
    spare_.pop_back();
    return b;
  }
  void recycle(std::vector<uint8_t> buffer) {
    std::lock_guard lock(mu_);
    if (spare_.size() < capacity_ + 2) spare_.push_back(std::move(buffer));
  }
  void push(Frame frame) {
    {
      std::lock_guard lock(mu_);
      ready_.push_back(std::move(frame));
      while (ready_.size() > capacity_) {
        if (spare_.size() < capacity_ + 2) spare_.push_back(std::move(ready_.front().payload));
        ready_.pop_front();
        ++stats_.driver_dropped;
      }
    }
    cv_.notify_one();
  }
  // The stream is over (device gone, re-queue failed); the first error wins.
  void fail(Status error) {
    {
      std::lock_guard lock(mu_);
      if (error_.ok()) error_ = std::move(error);
    }
    cv_.notify_all();
  }
  // Notes for SourceInfo::tags, set by the producer, collected by the consumer.
  void note(const std::string& key, const std::string& value) {
    std::lock_guard lock(mu_);
    notes_[key] = value;
  }
  std::map<std::string, std::string> take_notes() {
    std::lock_guard lock(mu_);
    return std::exchange(notes_, {});
  }

  // Consumer. Waits up to timeout_ms (< 0: forever). The caller's old payload becomes a spare.
  Status pop(Frame* frame, int timeout_ms, const std::string& label) {
    std::unique_lock lock(mu_);
    auto ready = [&] { return !ready_.empty() || !error_.ok(); };
    if (timeout_ms < 0)
      cv_.wait(lock, ready);
    else
      cv_.wait_for(lock, std::chrono::milliseconds(timeout_ms), ready);
    if (!ready_.empty()) {
      std::vector<uint8_t> old = std::move(frame->payload);
      *frame = std::move(ready_.front());
      ready_.pop_front();
      if (spare_.size() < capacity_ + 2) spare_.push_back(std::move(old));
      ++stats_.delivered;
      return Status::Ok();
    }
    if (!error_.ok()) return error_;
    return Status::Error(ETIMEDOUT,
                         label + ": no frame within " + std::to_string(timeout_ms) + " ms");
  }
  SourceStats stats() const {
    std::lock_guard lock(mu_);
    return stats_;
  }

 private:
  mutable std::mutex mu_;
  std::condition_variable cv_;
  size_t capacity_ = 3;
  std::deque<Frame> ready_;
  std::vector<std::vector<uint8_t>> spare_;
  SourceStats stats_;
  Status error_;
  std::map<std::string, std::string> notes_;
  bool have_sequence_ = false;  // producer only
  uint32_t last_driver_ = 0;
  uint64_t last_sequence_ = 0;
};

// Opens camera `id` (a libcamera camera id, or a decimal index into the cameras libcamera lists)
// and configures it from `options`; the camera is acquired until the source is stopped or
// destroyed. Errors: ENODEV naming the id when there is no such camera ("no libcamera cameras"
// when there are none), EBUSY when another process holds it, kBadInput for unknown or out-of-range
// controls, kUnsupported when built without libcamera or when the camera only offers formats
// mother cannot decode.
Status open_libcamera_source(const std::string& id, const SourceOptions& options,
                             std::unique_ptr<FrameSource>* out);

#if MOTHER_HAVE_LIBCAMERA
// The process-wide CameraManager, constructed and started on first use (thread-safe; libcamera
// allows only one per process). Holding the pointer keeps it alive. A failed start is reported
// (naming the error) and retried on the next call.
Status shared_libcamera_manager(std::shared_ptr<libcamera::CameraManager>* out);

// --- Helpers shared with list_libcamera_devices, exposed for tests -----------------------------

// Our fourcc (capture/frame.hpp) → libcamera's DRM fourcc: MJPG→MJPEG, YUYV→YUYV, NV12→NV12,
// BGR3→RGB888 (DRM names little-endian words, so its "RGB888" is B,G,R in memory), GREY→R8.
// Returns 0 for formats without a libcamera equivalent.
uint32_t libcamera_fourcc_from_fourcc(uint32_t fourcc);
// The inverse; 0 for libcamera formats mother cannot use (raw Bayer, modifiers, ...).
uint32_t fourcc_from_libcamera_fourcc(uint32_t drm_fourcc, uint64_t modifier = 0);

// "ExposureTime" → "exposure_time", "AeEnable" → "ae_enable", "HDRMode" → "hdr_mode".
std::string normalise_libcamera_control_name(const std::string& libcamera_name);

// A SourceOptions::controls entry resolved against libcamera's table of controls.
struct LibcameraControlName {
  unsigned int id = 0;         // libcamera control id
  std::string libcamera_name;  // "Brightness"
  std::string type;            // "bool", "int", "int64", "float", "array", "string", ...
  double scale = 1;            // value multiplier: 0.001 for the "_milli" suffix
};
// Resolves `name` (normalised, optionally with "_milli" for float controls). Returns kBadInput
// naming the control when libcamera has no such control, or when "_milli" is used on a control
// that is not a float.
Status parse_libcamera_control_name(const std::string& name, LibcameraControlName* out);
#endif

}  // namespace mother::capture
