// The fake V4L2 device's fault scripts, in-memory feed and FrameSource wrapper.
#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <map>
#include <mutex>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "capture/fake_v4l2_impl.hpp"
#include "capture/v4l2_source.hpp"

namespace mother::capture {
namespace {

class MemoryFeed final : public FakeFrameFeed {
 public:
  explicit MemoryFeed(std::vector<Frame> frames) : frames_(std::move(frames)) {}
  Status read(Frame* frame) override {
    if (next_ >= frames_.size()) return Status::End();
    *frame = frames_[next_++];
    return Status::Ok();
  }
  Status rewind() override {
    next_ = 0;
    return Status::Ok();
  }

 private:
  std::vector<Frame> frames_;
  size_t next_ = 0;
};

bool parse_u64(const std::string& s, uint64_t* v) {
  if (s.empty() || s.size() > 12) return false;
  for (char c : s)
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
  *v = std::strtoull(s.c_str(), nullptr, 10);
  return true;
}

// Unplugged fake devices waiting to be opened again (fault unplug), by park_key(): the
// process-wide stand-in for the kernel keeping a camera's identity across a replug.
struct Parking {
  std::mutex mu;
  std::map<std::string, std::unique_ptr<FakeV4l2Device>> devices;
};
Parking& parking() {
  static Parking* p = new Parking();  // never destroyed: sources may park during exit
  return *p;
}

std::string park_key(const std::string& name, const SourceOptions& options) {
  return name + "?faults=" + options.faults + (options.paced ? "&paced" : "") +
         (options.loop ? "&loop" : "");
}

class FakeSource final : public FrameSource {
 public:
  FakeSource(std::unique_ptr<FakeV4l2Device> device, std::unique_ptr<FrameSource> inner,
             SourceInfo info, std::string key)
      : device_(std::move(device)),
        inner_(std::move(inner)),
        info_(std::move(info)),
        key_(std::move(key)) {}
  ~FakeSource() override {
    inner_.reset();                   // the source closes its fd before the device goes
    if (device_->replug_pending()) {  // unplugged: it comes back for the next open
      Parking& p = parking();
      std::lock_guard<std::mutex> lock(p.mu);
      p.devices[key_] = std::move(device_);
    }
  }
  Status start() override { return inner_->start(); }
  Status next(Frame* frame, int timeout_ms) override { return inner_->next(frame, timeout_ms); }
  Status stop() override { return inner_->stop(); }
  const SourceInfo& info() const override { return info_; }
  SourceStats stats() const override { return inner_->stats(); }

 private:
  std::unique_ptr<FakeV4l2Device> device_;
  std::unique_ptr<FrameSource> inner_;
  SourceInfo info_;
  std::string key_;
};

}  // namespace

Status take_parked_fake(const std::string& name, const SourceOptions& options,
                        std::unique_ptr<FrameSource>* out, bool* found) {
  *found = false;
  const std::string key = park_key(name, options);
  std::unique_ptr<FakeV4l2Device> dev;
  {
    Parking& p = parking();
    std::lock_guard<std::mutex> lock(p.mu);
    auto it = p.devices.find(key);
    if (it == p.devices.end()) return Status::Ok();
    *found = true;
    if (!it->second->node_present())  // still unplugged: like open() on a missing node
      return Status::Error(ENOENT, name + ": no such device (unplugged)");
    dev = std::move(it->second);
    p.devices.erase(it);
  }
  return wrap_fake_source(std::move(dev), name, name, options, out);
}

bool FakeFault::starts_at(uint64_t k) const {
  if (k < frame) return false;
  return period == 0 ? k == frame : (k - frame) % period == 0;
}

bool FakeFault::covers(uint64_t k) const {
  if (k < frame) return false;
  const uint64_t off = period == 0 ? k - frame : (k - frame) % period;
  return off < count;
}

Status parse_fake_faults(const std::string& script, std::vector<FakeFault>* out) {
  std::string s;
  for (char c : script)
    if (!std::isspace(static_cast<unsigned char>(c))) s += char(std::tolower((unsigned char)c));
  if (s.empty()) return Status::Ok();
  using K = FakeFault::Kind;
  static const std::pair<const char*, K> kinds[] = {
      {"eagain", K::kEagain}, {"eintr", K::kEintr},   {"gap", K::kGap},
      {"error", K::kError},   {"empty", K::kEmpty},   {"corrupt", K::kCorrupt},
      {"black", K::kBlack},   {"enodev", K::kEnodev}, {"eio", K::kEio},
      {"unplug", K::kUnplug}, {"stall", K::kStall},   {"end", K::kEnd}};
  const std::string help =
      "expected ebusy or KIND@N[xCOUNT][/PERIOD] with KIND one of eagain, eintr, gap, error, "
      "empty, corrupt, black, enodev, eio, unplug, stall, end";
  size_t start = 0;
  while (start <= s.size()) {
    size_t comma = s.find(',', start);
    std::string item =
        s.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    start = comma == std::string::npos ? s.size() + 1 : comma + 1;
    auto bad = [&](const std::string& why) {
      return Status::Error(Status::kBadInput,
                           "bad fault '" + item + "' in script '" + script + "': " + why);
    };
    if (item.empty()) return bad("empty item; " + help);
    FakeFault f;
    if (item == "ebusy") {
      out->push_back(f);
      continue;
    }
    size_t at = item.find('@');
    if (at == std::string::npos) return bad(help);
    std::string name = item.substr(0, at), rest = item.substr(at + 1);
    bool known = false;
    for (const auto& [n, k] : kinds)
      if (name == n) {
        f.kind = k;
        known = true;
      }
    if (!known) return bad("unknown kind '" + name + "'; " + help);
    const bool for_good = f.kind == K::kEnodev || f.kind == K::kEio || f.kind == K::kEnd;
    const bool timed = f.kind == K::kUnplug || f.kind == K::kStall;  // COUNT is ms
    if (timed) f.count = 1000;
    size_t slash = rest.find('/');
    if (slash != std::string::npos) {
      if (for_good) return bad(name + " takes no period (it happens once, for good)");
      if (!parse_u64(rest.substr(slash + 1), &f.period) || f.period == 0)
        return bad("PERIOD must be a number >= 1 (frames)");
      rest = rest.substr(0, slash);
    }
    size_t x = rest.find('x');
    if (!parse_u64(rest.substr(0, x), &f.frame)) return bad("N must be a frame index");
    if (x != std::string::npos) {
      if (for_good) return bad(name + " takes no count");
      if (!parse_u64(rest.substr(x + 1), &f.count) || f.count == 0)
        return bad(timed ? "COUNT (ms) must be a number >= 1" : "COUNT must be a number >= 1");
    }
    const bool range =
        f.kind == K::kError || f.kind == K::kEmpty || f.kind == K::kCorrupt || f.kind == K::kBlack;
    if (range && f.period > 0 && f.count > f.period)
      return bad("COUNT " + std::to_string(f.count) + " > PERIOD " + std::to_string(f.period) +
                 ": the occurrences would overlap");
    out->push_back(f);
  }
  return Status::Ok();
}

bool FakeV4l2Config::check(std::string* why) const {
  if (device_path.empty()) return *why = "device_path is empty", false;
  if (min_buffers < 1 || max_buffers > 32 || min_buffers > max_buffers)
    return *why = "buffer limits must satisfy 1 <= min_buffers <= max_buffers <= 32", false;
  if (first_fd < 3) return *why = "first_fd must be >= 3", false;
  std::vector<FakeFault> f;
  Status s = parse_fake_faults(faults, &f);
  if (!s.ok()) return *why = s.message, false;
  return true;
}

std::vector<uint8_t> make_black_payload(const FakeStreamFormat& format) {
  if (format.fourcc == kFourccMJPG) {
    std::vector<uint8_t> jpeg;
    cv::imencode(".jpg", cv::Mat(format.height, format.width, CV_8UC3, cv::Scalar::all(0)), jpeg);
    return jpeg;
  }
  size_t n = image_bytes(format.fourcc, format.width, format.height, format.stride);
  std::vector<uint8_t> p(n, 0);
  if (format.fourcc == kFourccYUYV) {
    for (size_t i = 1; i < n; i += 2) p[i] = 128;  // Y U Y V: chroma bytes at odd offsets
  } else if (format.fourcc == kFourccNV12) {
    size_t luma = size_t(format.stride) * format.height;
    std::fill(p.begin() + std::min(luma, n), p.end(), uint8_t(128));
  }
  return p;
}

Status FakeV4l2Device::from_frames(std::vector<Frame> frames, const FakeV4l2Config& config,
                                   std::unique_ptr<FakeV4l2Device>* out) {
  if (frames.empty())
    return Status::Error(Status::kBadInput, config.device_path + ": no frames to play");
  FakeStreamFormat fmt;
  fmt.fourcc = frames[0].fourcc;
  fmt.width = frames[0].width;
  fmt.height = frames[0].height;
  fmt.stride = frames[0].stride;
  for (size_t i = 0; i < frames.size(); ++i)
    if (frames[i].fourcc != fmt.fourcc || frames[i].width != fmt.width ||
        frames[i].height != fmt.height)
      return Status::Error(Status::kBadInput, config.device_path + ": frame " + std::to_string(i) +
                                                  " differs in format or size from frame 0");
  int64_t span = frames.back().timestamp_us - frames.front().timestamp_us;
  fmt.fps = frames.size() > 1 && span > 0 ? double(frames.size() - 1) * 1e6 / double(span) : 30;
  return create(std::make_unique<MemoryFeed>(std::move(frames)), fmt, config, out);
}

FakeV4l2Config fake_config_for(const SourceOptions& options, const std::string& device_path) {
  FakeV4l2Config c;
  c.device_path = device_path;
  c.faults = options.faults;
  c.paced = options.paced;
  c.loop = options.loop;
  return c;
}

Status wrap_fake_source(std::unique_ptr<FakeV4l2Device> device, const std::string& device_path,
                        const std::string& name, const SourceOptions& options,
                        std::unique_ptr<FrameSource>* out) {
  std::unique_ptr<FrameSource> inner;
  Status s = open_v4l2_source(device_path, options, &inner, device.get());
  if (!s.ok()) return s;
  SourceInfo info = inner->info();
  info.kind = "fake";
  info.name = name;
  if (!options.faults.empty()) info.tags["fake_faults"] = options.faults;
  *out = std::make_unique<FakeSource>(std::move(device), std::move(inner), std::move(info),
                                      park_key(name, options));
  return Status::Ok();
}

Status open_fake_source_from_frames(std::vector<Frame> frames, const std::string& name,
                                    const SourceOptions& options,
                                    std::unique_ptr<FrameSource>* out) {
  const std::string path = "fake:" + name;
  bool parked = false;
  Status p = take_parked_fake(path, options, out, &parked);
  if (parked) return p;
  std::unique_ptr<FakeV4l2Device> dev;
  Status s = FakeV4l2Device::from_frames(std::move(frames), fake_config_for(options, path), &dev);
  if (!s.ok()) return s;
  return wrap_fake_source(std::move(dev), path, path, options, out);
}

}  // namespace mother::capture
