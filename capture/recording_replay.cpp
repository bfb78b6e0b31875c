// summarize_recording() and the replay FrameSource over a RecordingReader.
#include <chrono>
#include <cmath>
#include <thread>

#include "capture/recording.hpp"
#include "capture/replay_pacer.hpp"

namespace mother::capture {

namespace {
constexpr const char* kRecordedPrefix = "recording of ";
}

Status summarize_recording(const std::string& path, RecordingSummary* summary) {
  *summary = RecordingSummary{};
  RecordingReader reader;
  Status s = reader.open(path);
  if (!s.ok()) return s;
  const SourceInfo& info = reader.info();
  summary->fourcc = info.fourcc;
  summary->width = info.width;
  summary->height = info.height;
  summary->tags = info.tags;
  summary->description = info.description;
  summary->name = info.name;
  if (info.description.rfind(kRecordedPrefix, 0) == 0) {
    // "recording of NAME (DESCRIPTION)"
    std::string rest = info.description.substr(std::string(kRecordedPrefix).size());
    size_t paren = rest.find(" (");
    summary->name = rest.substr(0, paren);
    summary->description =
        paren == std::string::npos ? "" : rest.substr(paren + 2, rest.size() - paren - 3);
  }
  Frame f;
  int64_t first_ts = 0, last_ts = 0;
  uint64_t last_seq = 0;
  while ((s = reader.read(&f)).ok()) {
    if (summary->frames == 0) {
      first_ts = f.timestamp_us;
    } else if (f.sequence > last_seq + 1) {
      ++summary->gaps;
      summary->missing += f.sequence - last_seq - 1;
    }
    last_ts = f.timestamp_us;
    last_seq = f.sequence;
    if (f.corrupt) ++summary->corrupt;
    ++summary->frames;
  }
  if (summary->frames >= 2 && last_ts > first_ts) {
    double span = double(last_ts - first_ts) * 1e-6;
    summary->mean_fps = double(summary->frames - 1) / span;
    summary->duration_s = span + 1.0 / summary->mean_fps;
  } else if (summary->frames == 1 && info.fps > 0) {
    summary->mean_fps = info.fps;
    summary->duration_s = 1.0 / info.fps;
  }
  return s.is_end() ? Status::Ok() : s;
}

namespace {

// Replays a recording as a FrameSource. With `loop`, every pass shifts sequences and
// timestamps past the previous pass so consumers see one continuous stream.
class ReplaySource : public FrameSource {
 public:
  ReplaySource(std::string path, const SourceOptions& options)
      : path_(std::move(path)), options_(options) {}

  Status open() {
    Status s = reader_.open(path_);
    if (!s.ok()) return s;
    info_ = reader_.info();
    info_.kind = "file";
    info_.name = path_;
    info_.buffer_count = 0;
    return Status::Ok();
  }

  Status start() override {
    started_ = true;
    pacer_.restart();
    return Status::Ok();
  }

  Status next(Frame* frame, int timeout_ms) override {
    if (!started_) return Status::Error(EINVAL, path_ + ": next() before start()");
    if (!pending_valid_) {
      Status s = fetch();
      if (!s.ok()) return s;
    }
    if (options_.paced) {
      Status w = pacer_.wait(pending_.timestamp_us, timeout_ms, path_);
      if (!w.ok()) return w;
    }
    std::swap(*frame, pending_);
    pending_valid_ = false;
    ++stats_.delivered;
    if (have_last_ && frame->sequence > last_seq_ + 1)
      stats_.driver_dropped += frame->sequence - last_seq_ - 1;
    if (frame->corrupt) ++stats_.corrupt;
    have_last_ = true;
    last_seq_ = frame->sequence;
    last_ts_ = frame->timestamp_us;
    return Status::Ok();
  }

  Status stop() override {
    started_ = false;
    return Status::Ok();
  }
  const SourceInfo& info() const override { return info_; }
  SourceStats stats() const override { return stats_; }

 private:
  // Reads the next frame into pending_, applying the loop offsets.
  Status fetch() {
    Status s = reader_.read(&pending_);
    if (s.is_end() && options_.loop && frames_this_pass_ > 0) {
      s = reader_.rewind();
      if (!s.ok()) return s;
      // Next pass starts one mean frame interval after the last frame delivered.
      double fps = info_.fps > 0 ? info_.fps : 25.0;
      int64_t interval = std::max<int64_t>(1, std::llround(1e6 / fps));
      frames_this_pass_ = 0;
      s = reader_.read(&pending_);
      if (s.ok()) {
        seq_offset_ = int64_t(last_seq_ + 1) - int64_t(pending_.sequence);
        ts_offset_ = last_ts_ + interval - pending_.timestamp_us;
        seq_offset_ = std::max<int64_t>(seq_offset_, 0);
      }
      if (s.ok()) {
        apply_offsets();
        return s;
      }
    }
    if (!s.ok()) return s;
    apply_offsets();
    return s;
  }
  void apply_offsets() {
    pending_.sequence = uint64_t(int64_t(pending_.sequence) + seq_offset_);
    pending_.timestamp_us += ts_offset_;
    pending_valid_ = true;
    ++frames_this_pass_;
  }

  std::string path_;
  SourceOptions options_;
  RecordingReader reader_;
  SourceInfo info_;
  SourceStats stats_;
  Frame pending_;
  bool pending_valid_ = false;
  bool started_ = false;
  ReplayPacer pacer_;
  bool have_last_ = false;
  uint64_t last_seq_ = 0;
  int64_t last_ts_ = 0;
  int64_t seq_offset_ = 0, ts_offset_ = 0;
  uint64_t frames_this_pass_ = 0;
};

}  // namespace

Status open_replay_source(const std::string& path, const SourceOptions& options,
                          std::unique_ptr<FrameSource>* out) {
  auto src = std::make_unique<ReplaySource>(path, options);
  Status s = src->open();
  if (!s.ok()) return s;
  *out = std::move(src);
  return Status::Ok();
}

}  // namespace mother::capture
