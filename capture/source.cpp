// open_source(): the one place that turns a --source spec into a FrameSource.
#include "capture/source.hpp"

#include <sys/stat.h>

#include "capture/fake_v4l2.hpp"
#include "capture/libcamera_source.hpp"
#include "capture/recording.hpp"
#include "capture/test_pattern.hpp"
#include "capture/v4l2_source.hpp"
#include "capture/video_file.hpp"

namespace mother::capture {

bool SourceOptions::check(std::string* why) const {
  auto bad = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (fourcc != 0 && fourcc != kFourccMJPG && fourcc != kFourccYUYV && fourcc != kFourccNV12 &&
      fourcc != kFourccGREY && fourcc != kFourccBGR3)
    return bad("format " + fourcc_to_string(fourcc) + " is not one of MJPG, YUYV, NV12");
  if (width < 0 || height < 0 || (width == 0) != (height == 0))
    return bad("size must be WxH with both positive (got " + std::to_string(width) + "x" +
               std::to_string(height) + ")");
  if (width > 16384 || height > 16384) return bad("size is larger than 16384 pixels");
  if (fps < 0 || fps > 1000) return bad("fps must be in 0..1000 (0 = device default)");
  if (buffer_count < 2 || buffer_count > 32)
    return bad("buffer count must be in 2..32 (got " + std::to_string(buffer_count) + ")");
  for (const auto& [name, value] : controls)
    if (name.empty()) return bad("a control has an empty name");
  return true;
}

namespace {

bool starts_with(const std::string& s, const std::string& p) { return s.rfind(p, 0) == 0; }

bool is_regular_file(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

// Recordings, MJPEG and raw files replay bit-exact; other videos (H.264, ...) are decoded.
Status open_file_source(const std::string& path, const SourceOptions& options,
                        std::unique_ptr<FrameSource>* out) {
  if (is_decoded_video_file(path)) return open_video_file_source(path, options, out);
  return open_replay_source(path, options, out);
}

}  // namespace

Status open_source(const std::string& spec, const SourceOptions& options,
                   std::unique_ptr<FrameSource>* out) {
  std::string why;
  if (!options.check(&why)) return Status::Error(Status::kBadInput, "source options: " + why);
  if (spec.empty()) return Status::Error(Status::kBadInput, "empty source spec");
  if (starts_with(spec, "v4l2:")) return open_v4l2_source(spec.substr(5), options, out);
  if (starts_with(spec, "/dev/")) return open_v4l2_source(spec, options, out);
  if (starts_with(spec, "libcamera:")) return open_libcamera_source(spec.substr(10), options, out);
  if (starts_with(spec, "file:")) return open_file_source(spec.substr(5), options, out);
  if (starts_with(spec, "pattern:")) return open_pattern_source(spec.substr(8), options, out);
  if (starts_with(spec, "fake:")) {
    std::string rest = spec.substr(5);
    SourceOptions opt = options;
    size_t q = rest.find("?faults=");
    if (q == std::string::npos && rest.find('?') != std::string::npos)
      return Status::Error(Status::kBadInput,
                           "source '" + spec + "': only '?faults=SCRIPT' may follow the path");
    if (q != std::string::npos) {
      std::string faults = rest.substr(q + 8);
      opt.faults = opt.faults.empty() ? faults : opt.faults + "," + faults;
      rest = rest.substr(0, q);
    }
    return open_fake_source(rest, opt, out);
  }
  if (is_regular_file(spec)) return open_file_source(spec, options, out);
  return Status::Error(Status::kBadInput,
                       "source '" + spec +
                           "': not a known kind (use /dev/videoN, v4l2:/dev/videoN, "
                           "libcamera:ID, file:PATH, fake:PATH[?faults=...] or pattern:[ARGS]) "
                           "and no such file");
}

}  // namespace mother::capture
