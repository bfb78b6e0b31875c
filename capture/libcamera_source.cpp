// libcamera backend: LibcameraSource and open_libcamera_source (helpers: libcamera_devices.cpp).
#include "capture/libcamera_source.hpp"

#include <sys/mman.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cctype>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <sstream>
#include <unordered_map>
#include <vector>

#include "capture/libcamera_compat.hpp"

namespace mother::capture {

namespace lc = libcamera;

namespace {

// One read-only mapping of a dmabuf; unmapped on destruction.
class MappedRegion {
 public:
  MappedRegion(void* addr, size_t length) : addr_(addr), length_(length) {}
  ~MappedRegion() { munmap(addr_, length_); }
  MappedRegion(const MappedRegion&) = delete;
  MappedRegion& operator=(const MappedRegion&) = delete;
  const uint8_t* data() const { return static_cast<const uint8_t*>(addr_); }

 private:
  void* addr_;
  size_t length_;
};

struct PlaneView {
  const uint8_t* data = nullptr;
  size_t length = 0;
};

std::string format_number(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

class LibcameraSource final : public FrameSource {
 public:
  LibcameraSource(std::shared_ptr<lc::CameraManager> manager, std::shared_ptr<lc::Camera> camera)
      : manager_(std::move(manager)),
        camera_(std::move(camera)),
        label_("libcamera:" + camera_->id()) {}
  ~LibcameraSource() override { stop(); }

  Status open(const SourceOptions& options);
  Status start() override;
  Status next(Frame* frame, int timeout_ms) override;
  Status stop() override;
  const SourceInfo& info() const override { return info_; }
  SourceStats stats() const override { return handoff_.stats(); }

 private:
  Status configure(const SourceOptions& options);
  Status map_buffers();
  Status build_start_controls(const SourceOptions& options);
  Status named_control(const std::string& name, int64_t value, lc::ControlList* list);
  void on_request_completed(lc::Request* request);
  void on_disconnected();
  void lock_exposure(lc::ControlList* controls, const compat::ExposureState& state);

  // Declared first so that they are destroyed last: everything below depends on them.
  std::shared_ptr<lc::CameraManager> manager_;
  std::shared_ptr<lc::Camera> camera_;
  std::string label_;  // "libcamera:ID", prefix of every message
  bool acquired_ = false, signals_connected_ = false, started_ = false, stopped_ = false;
  std::unique_ptr<lc::CameraConfiguration> config_;
  lc::Stream* stream_ = nullptr;
  std::unique_ptr<lc::FrameBufferAllocator> allocator_;
  std::vector<std::unique_ptr<MappedRegion>> mappings_;
  std::unordered_map<const lc::FrameBuffer*, std::vector<PlaneView>> planes_;
  std::vector<std::unique_ptr<lc::Request>> requests_;
  lc::ControlList start_controls_;
  SourceInfo info_;
  Frame format_;  // fourcc, size and stride shared by every frame
  bool lock_requested_ = false, user_exposure_ = false, user_gain_ = false;
  std::atomic<bool> stopping_{false}, disconnected_{false};
  FrameHandoff handoff_;  // to the consumer; thread-safe

  // libcamera's thread only.
  int settled_frames_ = 0;
  bool lock_done_ = false;
};

Status LibcameraSource::open(const SourceOptions& options) {
  int ret = camera_->acquire();
  if (ret < 0) return Status::Errno(-ret, label_ + ": acquire (used by another process?)");
  acquired_ = true;
  Status s = configure(options);
  if (s.ok()) s = map_buffers();
  if (s.ok()) s = build_start_controls(options);
  return s;
}

Status LibcameraSource::configure(const SourceOptions& options) {
  config_ = compat::generate_configuration(*camera_, lc::StreamRole::Viewfinder);
  if (!config_ || config_->empty())
    return Status::Error(Status::kUnsupported, label_ + ": camera offers no viewfinder stream");
  lc::StreamConfiguration& sc = config_->at(0);
  const std::vector<lc::PixelFormat> offered = sc.formats().pixelformats();
  auto offers = [&](lc::PixelFormat f) {
    return std::find(offered.begin(), offered.end(), f) != offered.end();
  };
  if (options.fourcc != 0) {
    uint32_t theirs = libcamera_fourcc_from_fourcc(options.fourcc);
    if (theirs == 0)
      return Status::Error(Status::kUnsupported, label_ + ": pixel format " +
                                                     fourcc_to_string(options.fourcc) +
                                                     " has no libcamera equivalent");
    sc.pixelFormat = lc::PixelFormat(theirs);
  } else if (offers(lc::formats::MJPEG)) {
    sc.pixelFormat = lc::formats::MJPEG;  // least USB bandwidth, highest frame rates
  } else if (!fourcc_from_libcamera_fourcc(sc.pixelFormat.fourcc(), sc.pixelFormat.modifier())) {
    for (const lc::PixelFormat& f : offered)
      if (fourcc_from_libcamera_fourcc(f.fourcc(), f.modifier())) {
        sc.pixelFormat = f;
        break;
      }
  }
  if (options.width > 0 && options.height > 0)
    sc.size = lc::Size(unsigned(options.width), unsigned(options.height));
  sc.bufferCount = unsigned(options.buffer_count);
  compat::set_no_transform(config_.get());
  const std::string requested = sc.toString() + " x" + std::to_string(sc.bufferCount);

  lc::CameraConfiguration::Status v = config_->validate();
  if (v == lc::CameraConfiguration::Invalid)
    return Status::Error(Status::kUnsupported,
                         label_ + ": the camera rejects configuration " + requested);
  const std::string chosen = sc.toString() + " x" + std::to_string(sc.bufferCount);
  info_.tags["libcamera_requested"] = requested;
  info_.tags["libcamera_configuration"] = chosen;
  info_.tags["libcamera_adjusted"] =
      v == lc::CameraConfiguration::Adjusted ? "asked " + requested + ", got " + chosen : "no";
  info_.tags["libcamera_transform"] = compat::transform_string(*config_);

  const uint32_t ours =
      fourcc_from_libcamera_fourcc(sc.pixelFormat.fourcc(), sc.pixelFormat.modifier());
  if (ours == 0)
    return Status::Error(Status::kUnsupported,
                         label_ + ": the camera chose " + sc.pixelFormat.toString() +
                             ", which mother cannot decode (ask for MJPG, YUYV or NV12)");
  int ret = camera_->configure(config_.get());
  if (ret < 0) return Status::Errno(-ret, label_ + ": configure " + chosen);
  stream_ = sc.stream();

  format_.fourcc = ours;
  format_.width = int(sc.size.width);
  format_.height = int(sc.size.height);
  format_.stride = ours == kFourccMJPG ? 0 : int(sc.stride);
  info_.kind = "libcamera";
  info_.name = camera_->id();
  info_.description = compat::camera_model(*camera_);
  if (info_.description.empty()) info_.description = camera_->id();
  info_.fourcc = format_.fourcc;
  info_.width = format_.width;
  info_.height = format_.height;
  info_.stride = format_.stride;
  info_.tags["libcamera_version"] = lc::CameraManager::version();
  info_.tags["camera_id"] = camera_->id();
  if (std::string loc = compat::camera_location(*camera_); !loc.empty())
    info_.tags["camera_location"] = loc;
  return Status::Ok();
}

Status LibcameraSource::map_buffers() {
  allocator_ = std::make_unique<lc::FrameBufferAllocator>(camera_);
  int ret = allocator_->allocate(stream_);
  if (ret < 0) return Status::Errno(-ret, label_ + ": allocating buffers");
  const auto& buffers = allocator_->buffers(stream_);
  if (buffers.empty()) return Status::Error(ENOMEM, label_ + ": libcamera allocated no buffers");
  info_.buffer_count = int(buffers.size());
  handoff_.set_capacity(std::max<size_t>(2, buffers.size()));

  for (const auto& buffer : buffers) {
    // Planes often share one dmabuf at different offsets: map each fd once, from 0 (mmap offsets
    // must be page-aligned, plane offsets need not be).
    std::map<int, size_t> extent;
    auto offset_of = [](const lc::FrameBuffer::Plane& p) {
      return p.offset == lc::FrameBuffer::Plane::kInvalidOffset ? 0u : p.offset;
    };
    for (const auto& p : buffer->planes()) {
      size_t& e = extent[p.fd.get()];
      e = std::max(e, size_t(offset_of(p)) + p.length);
    }
    std::map<int, const uint8_t*> base;
    for (const auto& [fd, length] : extent) {
      void* addr = mmap(nullptr, length, PROT_READ, MAP_SHARED, fd, 0);
      if (addr == MAP_FAILED) return Status::Errno(errno, label_ + ": mmap of a frame buffer");
      mappings_.push_back(std::make_unique<MappedRegion>(addr, length));
      base[fd] = mappings_.back()->data();
    }
    std::vector<PlaneView>& views = planes_[buffer.get()];
    for (const auto& p : buffer->planes())
      views.push_back({base[p.fd.get()] + offset_of(p), p.length});

    std::unique_ptr<lc::Request> request = camera_->createRequest(requests_.size());
    if (!request) return Status::Error(ENOMEM, label_ + ": createRequest failed");
    ret = request->addBuffer(stream_, buffer.get());
    if (ret < 0) return Status::Errno(-ret, label_ + ": Request::addBuffer");
    requests_.push_back(std::move(request));
  }
  return Status::Ok();
}

Status LibcameraSource::named_control(const std::string& name, int64_t value,
                                      lc::ControlList* list) {
  LibcameraControlName cn;
  Status s = parse_libcamera_control_name(name, &cn);
  if (!s.ok()) return Status::Error(s.code, label_ + ": " + s.message);
  const lc::ControlInfoMap& info = camera_->controls();
  auto it = info.find(cn.id);
  if (it == info.end()) {
    std::string have;
    for (const auto& [cid, ci] : info)
      have += (have.empty() ? "" : ", ") + normalise_libcamera_control_name(cid->name());
    return Status::Error(Status::kBadInput,
                         label_ + ": control '" + name + "' (" + cn.libcamera_name +
                             ") is not supported by this " +
                             "camera; it has: " + (have.empty() ? "none" : have));
  }
  auto bad = [&](const std::string& why) {
    return Status::Error(Status::kBadInput, label_ + ": control '" + name + "': " + why);
  };
  const double x = double(value) * cn.scale;
  auto lo = compat::control_value_number(it->second.min());
  auto hi = compat::control_value_number(it->second.max());
  if (lo && hi && *lo <= *hi && (x < *lo || x > *hi))
    return bad(format_number(x) + " is outside [" + format_number(*lo) + ", " + format_number(*hi) +
               "]");
  if (cn.id == lc::controls::FrameDurationLimits.id()) {
    const std::array<int64_t, 2> limits{value, value};
    list->set(cn.id, lc::ControlValue(lc::Span<const int64_t, 2>(limits)));
  } else if (cn.type == "bool") {
    if (value != 0 && value != 1) return bad("a bool takes 0 or 1");
    list->set(cn.id, lc::ControlValue(value != 0));
  } else if (cn.type == "byte") {
    if (value < 0 || value > 255) return bad("a byte takes 0..255");
    list->set(cn.id, lc::ControlValue(uint8_t(value)));
  } else if (cn.type == "int") {
    if (value < std::numeric_limits<int32_t>::min() || value > std::numeric_limits<int32_t>::max())
      return bad("value does not fit in 32 bits");
    list->set(cn.id, lc::ControlValue(int32_t(value)));
  } else if (cn.type == "int64") {
    list->set(cn.id, lc::ControlValue(int64_t(value)));
  } else if (cn.type == "float") {
    list->set(cn.id, lc::ControlValue(float(x)));
  } else {
    return bad(cn.type + " controls cannot be set by name");
  }
  return Status::Ok();
}

Status LibcameraSource::build_start_controls(const SourceOptions& options) {
  const lc::ControlInfoMap& info = camera_->controls();
  start_controls_ = lc::ControlList(info);
  bool ae_given = false, duration_given = false;
  int64_t duration_us = 0;
  std::string summary;
  for (const auto& [name, value] : options.controls) {
    Status s = named_control(name, value, &start_controls_);
    if (!s.ok()) return s;
    LibcameraControlName cn;
    parse_libcamera_control_name(name, &cn);
    ae_given |=
        compat::is_auto_exposure_control_name(normalise_libcamera_control_name(cn.libcamera_name));
    if (cn.id == lc::controls::FrameDurationLimits.id()) {
      duration_given = true;
      duration_us = value;
    }
    user_exposure_ |= cn.id == lc::controls::ExposureTime.id();
    user_gain_ |= cn.id == lc::controls::AnalogueGain.id();
    summary += (summary.empty() ? "" : " ") + name + "=" + std::to_string(value);
  }
  // A manual exposure or gain is ignored while auto exposure runs: switch it off first.
  if ((user_exposure_ || user_gain_) && !ae_given)
    compat::set_auto_exposure(&start_controls_, info, false);
  if (!summary.empty()) info_.tags["libcamera_controls"] = summary;

  auto limits = info.find(lc::controls::FrameDurationLimits.id());
  if (options.fps > 0 && !duration_given) {
    if (limits == info.end()) {
      info_.tags["libcamera_fps"] = "camera has no FrameDurationLimits; default rate";
    } else {
      int64_t d = std::llround(1e6 / options.fps);
      auto lo = compat::control_value_number(limits->second.min());
      auto hi = compat::control_value_number(limits->second.max());
      if (lo && *lo > 0) d = std::max(d, int64_t(*lo));
      if (hi && *hi > 0) d = std::min(d, int64_t(*hi));
      const std::array<int64_t, 2> both{d, d};
      start_controls_.set(lc::controls::FrameDurationLimits.id(),
                          lc::ControlValue(lc::Span<const int64_t, 2>(both)));
      info_.fps = 1e6 / double(d);
    }
  } else if (duration_given) {
    if (duration_us > 0) info_.fps = 1e6 / double(duration_us);
  } else if (limits != info.end()) {
    auto def = compat::control_value_number(limits->second.def());
    if (def && *def > 0) info_.fps = 1e6 / *def;
  }
  lock_requested_ = options.lock_exposure;
  if (lock_requested_) info_.tags["lock_exposure"] = "pending";
  return Status::Ok();
}

Status LibcameraSource::start() {
  if (stopped_)
    return Status::Error(Status::kUnsupported,
                         label_ + ": start() after stop(); open the camera again");
  if (started_) return Status::Ok();
  camera_->requestCompleted.connect(this, &LibcameraSource::on_request_completed);
  camera_->disconnected.connect(this, &LibcameraSource::on_disconnected);
  lc::Camera* self = camera_.get();
  manager_->cameraRemoved.connect(this, [this, self](std::shared_ptr<lc::Camera> gone) {
    if (gone.get() == self) on_disconnected();
  });
  signals_connected_ = true;
  int ret = camera_->start(start_controls_.empty() ? nullptr : &start_controls_);
  if (ret < 0) return Status::Errno(-ret, label_ + ": start");
  started_ = true;
  for (auto& request : requests_) {
    ret = camera_->queueRequest(request.get());
    if (ret < 0) {
      Status s = Status::Errno(-ret, label_ + ": queueRequest");
      stop();
      return s;
    }
  }
  return Status::Ok();
}

void LibcameraSource::on_disconnected() {
  disconnected_ = true;
  handoff_.fail(Status::Error(
      ENODEV, "libcamera camera '" + camera_->id() + "' (" + info_.description + ") disconnected"));
}

// Runs on libcamera's thread: copy, hand off, re-queue; never wait for the consumer.
void LibcameraSource::on_request_completed(lc::Request* request) {
  if (request->status() == lc::Request::RequestCancelled || stopping_) return;
  lc::FrameBuffer* buffer = request->findBuffer(stream_);
  if (!buffer) return;
  const lc::FrameMetadata& md = buffer->metadata();

  const uint64_t seq = handoff_.sequence(md.sequence);  // counts the driver's drops
  const bool good = md.status == lc::FrameMetadata::FrameSuccess;
  if (!good) {
    handoff_.count_corrupt();  // skipped: libcamera says the buffer holds no valid frame
  } else {
    const std::vector<PlaneView>& views = planes_.at(buffer);
    const auto used = md.planes();
    Frame f = format_;
    f.payload = handoff_.spare_buffer();
    size_t total = 0;
    for (size_t i = 0; i < views.size() && i < used.size(); ++i) {
      f.corrupt |= used[i].bytesused > views[i].length;
      total += std::min<size_t>(used[i].bytesused, views[i].length);
    }
    f.payload.resize(total);
    for (size_t i = 0, at = 0; i < views.size() && i < used.size(); ++i) {
      size_t n = std::min<size_t>(used[i].bytesused, views[i].length);
      std::memcpy(f.payload.data() + at, views[i].data, n);
      at += n;
    }
    f.sequence = seq;
    auto ts = compat::sensor_timestamp_ns(request->metadata());
    f.timestamp_us = (ts ? *ts : int64_t(md.timestamp)) / 1000;
    if (total == 0 || f.corrupt) handoff_.count_corrupt();
    if (total == 0)  // empty buffer: nothing to deliver
      handoff_.recycle(std::move(f.payload));
    else
      handoff_.push(std::move(f));
  }

  const bool lock_now =
      good && lock_requested_ && !lock_done_ && ++settled_frames_ >= kLockSettleFrames;
  compat::ExposureState state;
  if (lock_now) state = compat::exposure_state(request->metadata());  // before reuse() clears it
  request->reuse(lc::Request::ReuseBuffers);
  if (lock_now) {
    lock_exposure(&request->controls(), state);
    lock_done_ = true;
  }
  if (stopping_) return;
  int ret = camera_->queueRequest(request);
  if (ret < 0 && !stopping_ && !disconnected_)
    handoff_.fail(Status::Errno(-ret, label_ + ": re-queueing a request"));
}

void LibcameraSource::lock_exposure(lc::ControlList* c, const compat::ExposureState& state) {
  namespace cid = lc::controls;
  const lc::ControlInfoMap& info = camera_->controls();
  std::string what;  // for the lock_exposure tag
  auto say = [&](const std::string& part) { what += (what.empty() ? "" : ", ") + part; };
  if (compat::set_auto_exposure(c, info, false)) say("auto exposure off");
  if (!user_exposure_ && state.exposure_us && compat::has_control(info, cid::ExposureTime)) {
    c->set(cid::ExposureTime, *state.exposure_us);
    say("exposure " + std::to_string(*state.exposure_us) + " us");
  }
  if (!user_gain_ && state.analogue_gain && compat::has_control(info, cid::AnalogueGain)) {
    c->set(cid::AnalogueGain, *state.analogue_gain);
    say("gain " + format_number(*state.analogue_gain));
  }
  if (compat::has_control(info, cid::AwbEnable)) {
    c->set(cid::AwbEnable, false);
    say("auto white balance off");
  }
  if (state.red_gain && state.blue_gain && compat::has_control(info, cid::ColourGains)) {
    c->set(cid::ColourGains, {*state.red_gain, *state.blue_gain});
    say("colour gains " + format_number(*state.red_gain) + "/" + format_number(*state.blue_gain));
  }
  if (compat::has_control(info, cid::AfMode)) {
    c->set(cid::AfMode, int32_t(cid::AfModeManual));
    if (state.lens_position && compat::has_control(info, cid::LensPosition))
      c->set(cid::LensPosition, *state.lens_position);
    say("autofocus off");
  }
  if (what.empty()) what = "camera has no auto exposure / white balance / focus controls";
  handoff_.note("lock_exposure", what);
}

Status LibcameraSource::next(Frame* frame, int timeout_ms) {
  if (!started_) {
    if (stopped_) return Status::End(label_ + ": stopped");
    return Status::Error(EINVAL, label_ + ": next() before start()");
  }
  Status s = handoff_.pop(frame, timeout_ms, label_);
  for (auto& [k, v] : handoff_.take_notes()) info_.tags[k] = v;
  return s;
}

Status LibcameraSource::stop() {
  if (stopped_) return Status::Ok();
  stopped_ = true;
  stopping_ = true;
  Status result;
  if (started_) {
    int ret = camera_->stop();  // waits for in-flight requests: no callbacks after this
    if (ret < 0 && !disconnected_) result = Status::Errno(-ret, label_ + ": stop");
    started_ = false;
  }
  if (signals_connected_) {
    camera_->requestCompleted.disconnect(this);
    camera_->disconnected.disconnect(this);
    manager_->cameraRemoved.disconnect(this);
    signals_connected_ = false;
  }
  requests_.clear();
  planes_.clear();
  mappings_.clear();
  if (allocator_) {
    if (stream_) allocator_->free(stream_);
    allocator_.reset();
  }
  if (acquired_) {
    camera_->release();
    acquired_ = false;
  }
  return result;
}

}  // namespace

Status open_libcamera_source(const std::string& id, const SourceOptions& options,
                             std::unique_ptr<FrameSource>* out) {
  const std::string label = "libcamera:" + id;
  if (options.buffer_count < 1 || options.buffer_count > 32)
    return Status::Error(Status::kBadInput, label + ": buffer_count must be in 1..32, got " +
                                                std::to_string(options.buffer_count));
  if (options.width < 0 || options.height < 0 || options.fps < 0)
    return Status::Error(Status::kBadInput, label + ": negative size or frame rate");
  std::shared_ptr<lc::CameraManager> manager;
  Status s = shared_libcamera_manager(&manager);
  if (!s.ok()) return Status::Error(s.code, label + ": " + s.message);
  const auto cameras = manager->cameras();
  if (cameras.empty())
    return Status::Error(ENODEV, label + ": no libcamera cameras (libcamera " +
                                     lc::CameraManager::version() + " found none)");
  std::shared_ptr<lc::Camera> camera = manager->get(id);
  if (!camera && !id.empty() && id.size() < 4 &&
      std::all_of(id.begin(), id.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    size_t index = std::stoul(id);
    if (index < cameras.size()) camera = cameras[index];
  }
  if (!camera) {
    std::string have;
    for (size_t i = 0; i < cameras.size(); ++i)
      have += (i ? ", " : "") + std::to_string(i) + ": " + cameras[i]->id();
    return Status::Error(ENODEV, label + ": no such libcamera camera (cameras: " + have + ")");
  }
  auto source = std::make_unique<LibcameraSource>(manager, camera);
  s = source->open(options);
  if (!s.ok()) return s;
  *out = std::move(source);
  return Status::Ok();
}

}  // namespace mother::capture
