// The fake V4L2 device over a recording (kept apart so that only users of recordings link
// RecordingReader).
#include "capture/fake_v4l2.hpp"
#include "capture/recording.hpp"

namespace mother::capture {
namespace {

class RecordingFeed final : public FakeFrameFeed {
 public:
  Status open(const std::string& path) { return reader_.open(path); }
  const SourceInfo& info() const { return reader_.info(); }
  Status read(Frame* frame) override { return reader_.read(frame); }
  Status rewind() override { return reader_.rewind(); }

 private:
  RecordingReader reader_;
};

}  // namespace

Status FakeV4l2Device::from_recording(const std::string& path, const FakeV4l2Config& config,
                                      std::unique_ptr<FakeV4l2Device>* out) {
  auto feed = std::make_unique<RecordingFeed>();
  Status s = feed->open(path);
  if (!s.ok()) return s;
  FakeStreamFormat fmt;
  fmt.fourcc = feed->info().fourcc;
  fmt.width = feed->info().width;
  fmt.height = feed->info().height;
  fmt.stride = feed->info().stride;
  fmt.fps = feed->info().fps > 0 ? feed->info().fps : 30;
  return create(std::move(feed), fmt, config, out);
}

Status open_fake_source(const std::string& recording_path, const SourceOptions& options,
                        std::unique_ptr<FrameSource>* out) {
  const std::string path = "fake:" + recording_path;
  bool parked = false;
  Status p = take_parked_fake(path, options, out, &parked);
  if (parked) return p;
  std::unique_ptr<FakeV4l2Device> dev;
  Status s = FakeV4l2Device::from_recording(recording_path, fake_config_for(options, path), &dev);
  if (!s.ok()) return s;
  return wrap_fake_source(std::move(dev), path, path, options, out);
}

}  // namespace mother::capture
