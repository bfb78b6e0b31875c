#include "calib/frames.hpp"

#include <algorithm>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "capture/decode.hpp"
#include "capture/recording.hpp"

namespace mother::calib {

using base::Status;

namespace {

// One recording read in file order by whichever worker is free; frames are decoded under the
// reader's lock (≈1 ms, against ≈30 ms of detection) and detected outside it.
struct SharedReader {
  std::mutex m;
  capture::RecordingReader reader;
  capture::Decoder decoder;
  std::unique_ptr<capture::MirrorSplit> splitter;
  int index = 0, bad = 0;
  bool done = false;
  Status status = Status::Ok();  // the first error, from any worker
};

}  // namespace

Status detect_recording(const std::string& path, TagDetector* detector,
                        const capture::SplitGeometry* split, int first_index,
                        std::vector<FrameTags>* out, cv::Size* size, const Progress& progress,
                        int* skipped, int threads) {
  SharedReader sh;
  Status s = sh.reader.open(path);
  if (!s.ok()) return Status::Error(Status::kBadInput, s.message);
  threads = std::max(1, threads);
  // Several workers: each gets a detector of its own (a detector is not thread-safe) with the
  // same options and lens, and one apriltag thread each (the frames are the parallel work).
  // All alike, so that which worker takes which frame cannot change a result.
  std::vector<std::unique_ptr<TagDetector>> workers;
  if (threads > 1) {
    DetectorOptions o = detector->options();
    o.nthreads = 1;
    cv::Matx33d K;
    cv::Vec<double, 5> dist;
    const bool lens = detector->lens(&K, &dist);
    for (int k = 0; k < threads; ++k) {
      workers.push_back(std::make_unique<TagDetector>(o));
      if (lens) workers.back()->set_lens(K, dist);
    }
  }
  std::map<int, FrameTags> found;  // by frame in the file, merged in order at the end
  auto work = [&](TagDetector* det) {
    capture::Frame frame;
    cv::Mat gray;
    for (;;) {
      int i;
      {
        std::lock_guard<std::mutex> lock(sh.m);
        if (sh.done) return;
        const Status r = sh.reader.read(&frame);
        if (!r.ok()) {
          if (!r.is_end()) sh.status = Status::Error(Status::kBadInput, r.message);
          sh.done = true;
          return;
        }
        i = sh.index++;
        if (!sh.decoder.to_gray(frame, &gray).ok()) {
          ++sh.bad;
          continue;
        }
        if (!sh.splitter) {
          capture::SplitGeometry g =
              split ? *split : capture::SplitGeometry::halves(gray.cols, gray.rows);
          std::string why;
          if (!g.check(gray.cols, gray.rows, &why)) {
            sh.status = Status::Error(Status::kBadInput, path + ": " + why);
            sh.done = true;
            return;
          }
          // Calibration is two-view: the mirror plane comes from the tags seen in the mirror.
          if (!g.has_mirror()) {
            sh.status = Status::Error(Status::kBadInput,
                                      path +
                                          ": the split has no mirror view; a camera without a "
                                          "mirror needs its intrinsics only (calibrate "
                                          "--intrinsics-only on a grid), then track --no-mirror");
            sh.done = true;
            return;
          }
          sh.splitter = std::make_unique<capture::MirrorSplit>(g);
          *size = gray.size();
        }
        if (gray.size() != *size) {
          sh.status =
              Status::Error(Status::kBadInput, path + ": frame " + std::to_string(i) +
                                                   " changes size; recordings must keep one size");
          sh.done = true;
          return;
        }
        gray = gray.clone();  // the decoder's buffer is reused by the next read
      }
      FrameTags f;
      f.source = path;
      f.frame_in_source = i;
      try {
        f.tags = det->detect_views(gray, *sh.splitter);
      } catch (const std::exception& e) {  // OpenCV: never across the thread's edge
        std::lock_guard<std::mutex> lock(sh.m);
        sh.status = Status::Error(Status::kBadInput,
                                  path + ": frame " + std::to_string(i) + ": " + e.what());
        sh.done = true;
        return;
      }
      std::lock_guard<std::mutex> lock(sh.m);
      found.emplace(i, std::move(f));
      if (progress && found.size() % 10 == 0)
        progress(path + ": " + std::to_string(found.size()) + " frames read");
    }
  };
  if (workers.empty()) {
    work(detector);
  } else {
    std::vector<std::thread> pool;
    for (size_t k = 1; k < workers.size(); ++k) pool.emplace_back(work, workers[k].get());
    work(workers[0].get());
    for (std::thread& t : pool) t.join();
  }
  if (!sh.status.ok()) return sh.status;
  if (sh.index == 0)
    return Status::Error(Status::kBadInput, path + ": the recording has no frames");
  if (!sh.splitter) return Status::Error(Status::kBadInput, path + ": no frame could be decoded");
  for (auto& [i, f] : found) {
    f.index = first_index + int(out->size());
    out->push_back(std::move(f));
  }
  if (skipped) *skipped = sh.bad;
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
