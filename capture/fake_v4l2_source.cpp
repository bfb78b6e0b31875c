// The fake V4L2 device's fault scripts, in-memory feed and FrameSource wrapper.
#include <algorithm>
#include <cctype>
#include <cstdlib>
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

class FakeSource final : public FrameSource {
 public:
  FakeSource(std::unique_ptr<FakeV4l2Device> device, std::unique_ptr<FrameSource> inner,
             SourceInfo info)
      : device_(std::move(device)), inner_(std::move(inner)), info_(std::move(info)) {}
  ~FakeSource() override { inner_.reset(); }  // the source closes its fd before the device goes
  Status start() override { return inner_->start(); }
  Status next(Frame* frame, int timeout_ms) override { return inner_->next(frame, timeout_ms); }
  Status stop() override { return inner_->stop(); }
  const SourceInfo& info() const override { return info_; }
  SourceStats stats() const override { return inner_->stats(); }

 private:
  std::unique_ptr<FakeV4l2Device> device_;
  std::unique_ptr<FrameSource> inner_;
  SourceInfo info_;
};

}  // namespace

Status parse_fake_faults(const std::string& script, std::vector<FakeFault>* out) {
  std::string s;
  for (char c : script)
    if (!std::isspace(static_cast<unsigned char>(c))) s += char(std::tolower((unsigned char)c));
  if (s.empty()) return Status::Ok();
  static const std::pair<const char*, FakeFault::Kind> kinds[] = {
      {"eagain", FakeFault::Kind::kEagain}, {"eintr", FakeFault::Kind::kEintr},
      {"gap", FakeFault::Kind::kGap},       {"error", FakeFault::Kind::kError},
      {"empty", FakeFault::Kind::kEmpty},   {"corrupt", FakeFault::Kind::kCorrupt},
      {"black", FakeFault::Kind::kBlack},   {"enodev", FakeFault::Kind::kEnodev},
      {"eio", FakeFault::Kind::kEio}};
  const std::string help =
      "expected ebusy or KIND@N[xCOUNT] with KIND one of eagain, eintr, gap, error, empty, "
      "corrupt, black, enodev, eio";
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
    size_t x = rest.find('x');
    if (!parse_u64(rest.substr(0, x), &f.frame)) return bad("N must be a frame index");
    if (x != std::string::npos) {
      if (f.kind == FakeFault::Kind::kEnodev || f.kind == FakeFault::Kind::kEio)
        return bad(name + " takes no count");
      if (!parse_u64(rest.substr(x + 1), &f.count) || f.count == 0)
        return bad("COUNT must be a number >= 1");
    }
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
  *out = std::make_unique<FakeSource>(std::move(device), std::move(inner), std::move(info));
  return Status::Ok();
}

Status open_fake_source_from_frames(std::vector<Frame> frames, const std::string& name,
                                    const SourceOptions& options,
                                    std::unique_ptr<FrameSource>* out) {
  const std::string path = "fake:" + name;
  std::unique_ptr<FakeV4l2Device> dev;
  Status s = FakeV4l2Device::from_frames(std::move(frames), fake_config_for(options, path), &dev);
  if (!s.ok()) return s;
  return wrap_fake_source(std::move(dev), path, path, options, out);
}

}  // namespace mother::capture
