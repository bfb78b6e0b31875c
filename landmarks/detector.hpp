// landmarks/detector.hpp — faces and their 68 landmarks from dlib: the HOG frontal face
// detector, then the 68-point shape predictor (Kazemi & Sullivan's regression trees, trained on
// iBUG 300-W), behind one small class.
//
// What: detect() finds every face of an image (box, score) and its 68 points (shape.hpp's order
// and pixel convention: full image, 0-based, pixel centres at integers). track() is the video
// path: from the previous frame's face it re-runs only the shape predictor (≈1 ms) in a box
// derived from the previous landmarks, and calls the HOG detector (tens of ms) only at the
// start, after a loss, and every `redetect_every` frames around the previous box.
//
//   LandmarkOptions opt;                          // the Debian model, defaults for video
//   std::unique_ptr<LandmarkDetector> det;
//   Status s = LandmarkDetector::open(opt, &det); // loads ~100 MB once (≈0.5 s)
//   std::vector<Face> faces;
//   s = det->detect(bgr, &faces);                 // best score first
//   Face face;  bool have = false;                // video: the caller keeps the previous face
//   for (each frame) {
//     bool found = false;
//     s = det->track(frame, have ? &face : nullptr, &face, &found);
//     have = found;                               // a loss re-detects on the next frame
//   }
//
// Inputs: 8-bit BGR (CV_8UC3) or grey (CV_8UC1) images, any size; both models look at grey
// intensities only, so a BGR image is converted once per call. Outputs in full-image pixels.
// Ownership / threads: a LandmarkDetector is THREAD-CONFINED: dlib's object detector keeps
// per-image scratch state, so use one instance per thread (each loads its own model copy,
// ≈100 MB). Calls never throw: dlib's exceptions become a Status.
// Pitfalls:
//  - The HOG detector's window is 80×80 px: faces smaller than 80 / 2^upsample px in the
//    *detection* image are missed. The detection image is the input shrunk to `detect_width`
//    (when wider), so a small face in a wide frame needs upsample or detect_width = 0.
//  - The detector is frontal: beyond ~30° of yaw it loses the face; track() then reports it
//    lost at the next periodic re-detection even if the predictor still followed it.
//  - dlib returns integer landmark positions (its full_object_detection stores whole pixels):
//    ±0.5 px quantisation, ~0.005 of the eye distance on a 100 px face.
//  - The shape predictor always returns 68 points, face or not: only the detector (and the
//    plausibility checks of track()) decide whether a face is there.
// Why dlib: field-standard 68-point landmarks (the convention OpenFace and 300-W use), shipped
// by Debian (libdlib-dev, libdlib-data) with no network access or training.
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "base/status.hpp"
#include "landmarks/shape.hpp"

namespace mother::landmarks {

// Where Debian's libdlib-data installs the 68-point model (uncompressed, 99,693,937 bytes).
inline constexpr const char* kDefaultModelPath =
    "/usr/share/dlib/shape_predictor_68_face_landmarks.dat";

struct LandmarkOptions {
  // The dlib shape predictor file (a serialised dlib::shape_predictor with 68 parts).
  std::string model_path = kDefaultModelPath;
  // Pyramid-up steps before the HOG search, 0..3. Each step halves the smallest face found
  // (80 px → 40 → 20 in the detection image) and costs ~4× the detection time.
  int upsample = 0;
  // px; 0 = never shrink. Images wider than this are shrunk to this width for the HOG search
  // only (the shape predictor always runs at full resolution). Trade-off: time falls with the
  // pixel count (1280 → 640 is ~4× faster) but the smallest face found grows by the same factor
  // (80 px at 640 = 160 px in a 1280-wide frame).
  int detect_width = 640;
  // Added to the HOG detector's decision threshold (dlib's adjust_threshold), −1..1: negative
  // finds more faces (and more false ones), positive fewer.
  double threshold = 0.0;
  // px (full image): detections whose box is narrower than this are dropped, 0..10000.
  double min_face = 40;
  // track(): run the HOG detector again every this many frames, around the previous box, to
  // catch a drifting or vanished face; 0 = only at the start and after a loss. Small N costs
  // time (one local detection per N frames), large N reacts later to a face that left.
  int redetect_every = 10;
  // track(): the periodic re-detection searches only around the previous box (true: a region
  // of (1 + 2 × search_margin)² the box's area, a few ms) or the whole frame (false: the cost of
  // a detect(), but a second face entering elsewhere may win). When the local search finds
  // nothing the whole frame is searched before the face is declared lost.
  bool search_near_previous = true;
  // track(): the local search's region is the previous box grown by this fraction of its size
  // on each side, 0..4 (0.5 = twice the box's width and height).
  double search_margin = 0.5;
  // track(): the face is lost (and re-detected in the same call) when its landmarks' centre
  // moves more than this × 2σ between two frames (σ: the points' RMS distance from their centre,
  // about a third of the face's width), or σ changes by more than this fraction, 0.05..2. Real
  // motion at 25 fps stays well below 0.3.
  double max_step = 0.5;

  bool check(std::string* why) const;
};

struct Face {
  cv::Rect2d box;         // detector-style face box, full-image px (the predictor's input box)
  double score = 0;       // HOG detection score of the last detection (> −threshold when found)
  Shape points{};         // the 68 landmarks (shape.hpp), full-image px
  bool detected = false;  // this frame's box came from the HOG detector
  int frames_since_detection = 0;  // 0 on a detection frame; track() counts up
  // The box relative to the landmarks' centroid and RMS spread σ at the last detection:
  // (dx/σ, dy/σ, w/σ, h/σ) of the box centre and size. track() places the next box with it.
  cv::Vec4d box_in_shape{0, 0, 0, 0};
};

class LandmarkDetector {
 public:
  // Loads the model at options.model_path. Errors name the file: ENOENT/EACCES when it is
  // missing or unreadable, kBadInput when it is not a dlib shape predictor or not 68 points,
  // EINVAL for options that fail check().
  static Status open(const LandmarkOptions& options, std::unique_ptr<LandmarkDetector>* out);
  ~LandmarkDetector();
  LandmarkDetector(const LandmarkDetector&) = delete;
  LandmarkDetector& operator=(const LandmarkDetector&) = delete;

  // Every face of `image` with its landmarks, best HOG score first (empty: none found).
  Status detect(const cv::Mat& image, std::vector<Face>* faces);
  // Only the shape predictor, in a given box (full-image px): for callers with their own box.
  Status fit_in_box(const cv::Mat& image, const cv::Rect2d& box, Face* face);
  // One face through a video: see the top of this file. `previous` is the last frame's face
  // when it was found (nullptr at the start or after a loss: then the whole frame is searched
  // and the best-scoring face taken). *found = false when no face is there; *face is then
  // unchanged. `previous` may alias `face`.
  Status track(const cv::Mat& image, const Face* previous, Face* face, bool* found);

  const LandmarkOptions& options() const;
  // Work done so far (for the CLI's figures and the benchmarks).
  struct Counters {
    long hog_runs = 0;        // HOG searches (whole frame or region)
    long predictor_runs = 0;  // shape predictor calls
    long losses = 0;          // track(): calls that lost a held face (none found again)
  };
  Counters counters() const;

 private:
  struct Impl;
  explicit LandmarkDetector(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace mother::landmarks
