// The synthetic test-pattern camera (see test_pattern.hpp).
#include "capture/test_pattern.hpp"

#include <time.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <sstream>
#include <thread>

namespace mother::capture {

namespace {

// "10:11:30" → {10, 11, 30}; false on anything that is not a list of unsigned integers.
bool parse_list(const std::string& s, std::set<uint64_t>* out) {
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ':')) {
    if (item.empty() || item.find_first_not_of("0123456789") != std::string::npos) return false;
    out->insert(std::stoull(item));
  }
  return !out->empty();
}

int64_t monotonic_us() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return int64_t(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}

class PatternSource : public FrameSource {
 public:
  Status configure(const std::string& args, const SourceOptions& options) {
    options_ = options;
    std::string spec = args;
    for (char& c : spec)
      if (c == '&') c = ',';
    std::stringstream ss(spec);
    std::string kv;
    while (std::getline(ss, kv, ',')) {
      if (kv.empty()) continue;
      size_t eq = kv.find('=');
      std::string key = kv.substr(0, eq), value = eq == std::string::npos ? "" : kv.substr(eq + 1);
      auto bad = [&](const std::string& why) {
        return Status::Error(Status::kBadInput, "pattern:" + args + ": '" + kv + "': " + why);
      };
      if (key == "frames") {
        if (value.empty() || value.find_first_not_of("0123456789") != std::string::npos)
          return bad("frames must be a non-negative integer");
        frames_ = std::stoll(value);
      } else if (key == "drop") {
        if (!parse_list(value, &drop_)) return bad("drop must be sequence numbers like 10:11");
      } else if (key == "corrupt") {
        if (!parse_list(value, &corrupt_))
          return bad("corrupt must be sequence numbers like 20:21");
      } else {
        return bad("unknown key (use frames=N, drop=A:B, corrupt=A:B)");
      }
    }
    info_.kind = "pattern";
    info_.name = "pattern:" + args;
    info_.description = "synthetic test pattern (colour bars, moving box, frame counter)";
    info_.fourcc = options.fourcc ? options.fourcc : kFourccMJPG;
    info_.width = options.width ? options.width : 640;
    info_.height = options.height ? options.height : 480;
    info_.fps = options.fps > 0 ? options.fps : 25.0;
    info_.buffer_count = options.buffer_count;
    if ((info_.fourcc == kFourccYUYV || info_.fourcc == kFourccNV12) &&
        (info_.width % 2 != 0 || info_.height % 2 != 0))
      return Status::Error(
          Status::kUnsupported,
          info_.name + ": " + fourcc_to_string(info_.fourcc) + " needs an even width and height");
    info_.stride = default_stride(info_.fourcc, info_.width);
    info_.tags["pattern"] = args.empty() ? "default" : args;
    return Status::Ok();
  }

  Status start() override {
    started_ = true;
    wall0_ = std::chrono::steady_clock::now();
    wall_index0_ = next_seq_;
    return Status::Ok();
  }

  Status next(Frame* frame, int timeout_ms) override {
    if (!started_) return Status::Error(EINVAL, info_.name + ": next() before start()");
    if (frames_ >= 0 && int64_t(stats_.delivered) >= frames_)
      return Status::End(info_.name + ": " + std::to_string(frames_) + " frames delivered");
    while (drop_.count(next_seq_)) {
      ++next_seq_;
      ++stats_.driver_dropped;
    }
    const uint64_t seq = next_seq_;
    if (options_.paced) {
      auto due = wall0_ + std::chrono::microseconds(
                              std::llround(double(seq - wall_index0_) * 1e6 / info_.fps));
      auto limit = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
      if (due > limit) {
        std::this_thread::sleep_until(limit);
        return Status::Error(ETIMEDOUT, info_.name + ": no frame yet");
      }
      std::this_thread::sleep_until(due);
    }
    ++next_seq_;
    render(seq);
    frame->sequence = seq;
    frame->timestamp_us =
        options_.paced ? monotonic_us() : 1000000 + std::llround(double(seq) * 1e6 / info_.fps);
    frame->fourcc = info_.fourcc;
    frame->width = info_.width;
    frame->height = info_.height;
    frame->stride = info_.stride;
    frame->corrupt = corrupt_.count(seq) > 0;
    encode(frame);
    if (frame->corrupt) {
      ++stats_.corrupt;
      if (info_.fourcc == kFourccMJPG) frame->payload.resize(frame->payload.size() / 2);
    }
    ++stats_.delivered;
    return Status::Ok();
  }

  Status stop() override {
    started_ = false;
    return Status::Ok();
  }
  const SourceInfo& info() const override { return info_; }
  SourceStats stats() const override { return stats_; }

 private:
  // Draws frame `seq` into bgr_: bars (static, cached), a box bouncing left-right, the counter.
  void render(uint64_t seq) {
    const int w = info_.width, h = info_.height;
    if (bars_.empty()) {
      bars_.create(h, w, CV_8UC3);
      static const cv::Scalar kBars[8] = {{255, 255, 255}, {0, 255, 255}, {255, 255, 0},
                                          {0, 255, 0},     {255, 0, 255}, {0, 0, 255},
                                          {255, 0, 0},     {0, 0, 0}};
      for (int i = 0; i < 8; ++i)
        cv::rectangle(bars_, cv::Point(i * w / 8, 0), cv::Point((i + 1) * w / 8, h * 2 / 3),
                      kBars[i], cv::FILLED);
      for (int x = 0; x < w; ++x) {  // grey ramp below the bars
        uint8_t v = uint8_t(x * 255 / std::max(1, w - 1));
        cv::line(bars_, cv::Point(x, h * 2 / 3), cv::Point(x, h - 1), cv::Scalar(v, v, v));
      }
    }
    bars_.copyTo(bgr_);
    const int box = std::max(4, h / 6);
    const int travel = std::max(1, w - box);
    int64_t phase = int64_t(seq * 4) % (2 * travel);
    int x = int(phase < travel ? phase : 2 * travel - phase);
    int y = h / 3 - box / 2;
    cv::rectangle(bgr_, cv::Rect(x, y, box, box), cv::Scalar(40, 40, 40), cv::FILLED);
    cv::rectangle(bgr_, cv::Rect(x, y, box, box), cv::Scalar(255, 255, 255), 2);
    double scale = std::max(0.4, h / 480.0);
    cv::putText(bgr_, std::to_string(seq), cv::Point(8, h - 12), cv::FONT_HERSHEY_SIMPLEX,
                scale * 1.5, cv::Scalar(0, 0, 255), std::max(1, int(scale * 3)));
  }

  // bgr_ → frame->payload in the source's format.
  void encode(Frame* frame) {
    const int w = info_.width, h = info_.height;
    std::vector<uint8_t>& out = frame->payload;
    if (info_.fourcc == kFourccMJPG) {
      cv::imencode(".jpg", bgr_, out, {cv::IMWRITE_JPEG_QUALITY, 85});
    } else if (info_.fourcc == kFourccBGR3) {
      out.assign(bgr_.data, bgr_.data + bgr_.total() * bgr_.elemSize());
    } else if (info_.fourcc == kFourccGREY) {
      cv::cvtColor(bgr_, tmp_, cv::COLOR_BGR2GRAY);
      out.assign(tmp_.data, tmp_.data + tmp_.total());
    } else if (info_.fourcc == kFourccNV12) {
      cv::cvtColor(bgr_, tmp_, cv::COLOR_BGR2YUV_I420);  // Y plane, U plane, V plane
      out.resize(size_t(w) * h * 3 / 2);
      std::memcpy(out.data(), tmp_.data, size_t(w) * h);
      const uint8_t* u = tmp_.data + size_t(w) * h;
      const uint8_t* v = u + size_t(w / 2) * (h / 2);
      uint8_t* uv = out.data() + size_t(w) * h;
      for (size_t i = 0, n = size_t(w / 2) * (h / 2); i < n; ++i) {
        uv[2 * i] = u[i];
        uv[2 * i + 1] = v[i];
      }
    } else {  // YUYV: Y0 U Y1 V; chroma from the I420 conversion, the inverse OpenCV decodes
      cv::cvtColor(bgr_, tmp_, cv::COLOR_BGR2YUV_I420);
      out.resize(size_t(w) * h * 2);
      const uint8_t* y = tmp_.data;
      const uint8_t* u = y + size_t(w) * h;
      const uint8_t* v = u + size_t(w / 2) * (h / 2);
      for (int r = 0; r < h; ++r) {
        const uint8_t* yr = y + size_t(r) * w;
        const uint8_t* ur = u + size_t(r / 2) * (w / 2);
        const uint8_t* vr = v + size_t(r / 2) * (w / 2);
        uint8_t* o = out.data() + size_t(r) * w * 2;
        for (int c = 0; c < w; c += 2, o += 4) {
          o[0] = yr[c];
          o[1] = ur[c / 2];
          o[2] = yr[c + 1];
          o[3] = vr[c / 2];
        }
      }
    }
  }

  SourceOptions options_;
  SourceInfo info_;
  SourceStats stats_;
  int64_t frames_ = -1;
  std::set<uint64_t> drop_, corrupt_;
  uint64_t next_seq_ = 0;
  bool started_ = false;
  std::chrono::steady_clock::time_point wall0_;
  uint64_t wall_index0_ = 0;
  cv::Mat bars_, bgr_, tmp_;
};

}  // namespace

Status open_pattern_source(const std::string& args, const SourceOptions& options,
                           std::unique_ptr<FrameSource>* out) {
  auto src = std::make_unique<PatternSource>();
  Status s = src->configure(args, options);
  if (!s.ok()) return s;
  *out = std::move(src);
  return Status::Ok();
}

}  // namespace mother::capture
