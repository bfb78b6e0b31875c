#include "calib/frames.hpp"

#include <filesystem>
#include <memory>
#include <opencv2/imgcodecs.hpp>

#include "capture/decode.hpp"
#include "capture/recording.hpp"

namespace mother::calib {

using base::Status;

Status detect_recording(const std::string& path, TagDetector* detector,
                        const capture::SplitGeometry* split, int first_index,
                        std::vector<FrameTags>* out, cv::Size* size, const Progress& progress,
                        int* skipped) {
  capture::RecordingReader reader;
  Status s = reader.open(path);
  if (!s.ok()) return Status::Error(Status::kBadInput, s.message);
  capture::Decoder decoder;
  capture::Frame frame;
  cv::Mat gray;
  int index = 0, bad = 0;
  std::unique_ptr<capture::MirrorSplit> splitter;
  while ((s = reader.read(&frame)).ok()) {
    const int i = index++;
    if (!decoder.to_gray(frame, &gray).ok()) {
      ++bad;
      continue;
    }
    if (!splitter) {
      capture::SplitGeometry g =
          split ? *split : capture::SplitGeometry::halves(gray.cols, gray.rows);
      std::string why;
      if (!g.check(gray.cols, gray.rows, &why))
        return Status::Error(Status::kBadInput, path + ": " + why);
      // Calibration is two-view: the mirror plane comes from the tags seen in the mirror.
      if (!g.has_mirror())
        return Status::Error(Status::kBadInput,
                             path +
                                 ": the split has no mirror view; a camera without a mirror "
                                 "needs its intrinsics only (calibrate --intrinsics-only on a "
                                 "grid), then track --no-mirror");
      splitter = std::make_unique<capture::MirrorSplit>(g);
      *size = gray.size();
    }
    if (gray.size() != *size)
      return Status::Error(Status::kBadInput, path + ": frame " + std::to_string(i) +
                                                  " changes size; recordings must keep one size");
    FrameTags f;
    f.index = first_index + int(out->size());
    f.source = path;
    f.frame_in_source = i;
    f.tags = detector->detect_views(gray, *splitter);
    out->push_back(std::move(f));
    if (progress && index % 10 == 0) progress(path + ": " + std::to_string(index) + " frames read");
  }
  if (!s.is_end()) return Status::Error(Status::kBadInput, s.message);
  if (index == 0) return Status::Error(Status::kBadInput, path + ": the recording has no frames");
  if (!splitter) return Status::Error(Status::kBadInput, path + ": no frame could be decoded");
  if (skipped) *skipped = bad;
  return Status::Ok();
}

Status load_gray(const std::string& path, int frame, cv::Mat* gray) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    return Status::Error(Status::kBadInput, path + ": no such file");
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext != ".mkv" && ext != ".webm" && ext != ".avi" && ext != ".mp4") {
    cv::Mat img = cv::imread(path, cv::IMREAD_GRAYSCALE);
    if (!img.empty()) {
      if (frame != 0) return Status::Error(Status::kBadInput, path + ": an image has only frame 0");
      *gray = img;
      return Status::Ok();
    }
  }
  capture::RecordingReader reader;
  Status s = reader.open(path);
  if (!s.ok())
    return Status::Error(Status::kBadInput,
                         path + ": neither an image nor a readable recording (" + s.message + ")");
  capture::Frame f;
  capture::Decoder dec;
  for (int i = 0; i <= frame; ++i) {
    s = reader.read(&f);
    if (s.is_end())
      return Status::Error(Status::kBadInput, path + ": has only " + std::to_string(i) +
                                                  " frames (asked for frame " +
                                                  std::to_string(frame) + ")");
    if (!s.ok()) return Status::Error(Status::kBadInput, s.message);
  }
  s = dec.to_gray(f, gray);
  if (!s.ok()) return Status::Error(Status::kBadInput, s.message);
  return Status::Ok();
}

}  // namespace mother::calib
