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
// Threads: any thread, each with its own TagDetector (a detector is not thread-safe).
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "calib/calibrate.hpp"
#include "calib/detect.hpp"
#include "capture/split.hpp"
#include "base/status.hpp"

namespace mother::calib {

// Detects tags in every frame of a recording. `split`: nullptr → halves of the frame size.
// *skipped (optional) counts frames that could not be decoded.
base::Status detect_recording(const std::string& path, TagDetector* detector,
                                 const capture::SplitGeometry* split, int first_index,
                                 std::vector<FrameTags>* out, cv::Size* size,
                                 const Progress& progress = {}, int* skipped = nullptr);

// Grey picture from an image file (PNG, JPEG, ...) or frame `frame` of a recording.
base::Status load_gray(const std::string& path, int frame, cv::Mat* gray);

}  // namespace mother::calib
