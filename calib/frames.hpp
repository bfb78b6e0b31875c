// calib/frames.hpp — pictures and detections from recordings and image files.
//
//   calib::TagDetector det;
//   std::vector<calib::FrameTags> frames;
//   cv::Size size;
//   base::Status s = calib::detect_recording("calib.mkv", &det, nullptr, 0, &frames, &size);
//   cv::Mat gray;
//   s = calib::load_gray("photo.jpg", 0, &gray);      // an image file, or frame 0 of a recording
//
// Pitfalls: recordings are read in file order; FrameTags::index continues from `first_index`
// so several recordings can be pooled. Corrupt frames are skipped (not detected), but counted.
// Threads: any thread, each with its own TagDetector (a detector is not thread-safe);
// detect_recording runs `threads` workers of its own and joins them before it returns.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "base/status.hpp"
#include "calib/calibrate.hpp"
#include "calib/detect.hpp"
#include "capture/split.hpp"

namespace mother::calib {

// Detects tags in every frame of a recording. `split`: nullptr → halves of the frame size.
// *skipped (optional) counts frames that could not be decoded. `threads` > 1 detects that many
// frames at once, on as many detectors of `detector`'s options and lens with one apriltag
// thread each (frames merged in file order, each frame's tags sorted). Results then agree with
// one worker's to the last bits of a double, not always bit for bit (2 of 9 runs of the fixture
// differed by 1e-15 relative in the rig; not traced). `progress` is called from any worker, one
// at a time.
base::Status detect_recording(const std::string& path, TagDetector* detector,
                              const capture::SplitGeometry* split, int first_index,
                              std::vector<FrameTags>* out, cv::Size* size,
                              const Progress& progress = {}, int* skipped = nullptr,
                              int threads = 1);

// Grey picture from an image file (PNG, JPEG, ...) or frame `frame` of a recording.
base::Status load_gray(const std::string& path, int frame, cv::Mat* gray);

}  // namespace mother::calib
