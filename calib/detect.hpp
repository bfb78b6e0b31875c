// calib/detect.hpp — AprilTag 3.3 (tag36h11) detection on both views of a mirror-rig frame.
//
//   calib::DetectorOptions opt;            // defaults suit calibration (full resolution)
//   std::string why;
//   if (!opt.check(&why)) die(why);
//   calib::TagDetector det(opt);
//   capture::MirrorSplit split(capture::SplitGeometry::halves(gray.cols, gray.rows));
//   std::vector<calib::TagDetection> tags = det.detect_views(gray, split);   // both views
//   std::vector<calib::TagDetection> photo = det.detect_whole(gray);         // a plain photo
//
// Corner order: corners[k] is apriltag's p[k], i.e. the same *physical* corner of the tag in
// every view: k = 0..3 ↔ tag-image coordinates (−1,+1), (+1,+1), (+1,−1), (−1,−1) (x right,
// y down in the picture `apriltag_to_image` draws: bottom-left, bottom-right, top-right,
// top-left). A tag seen in the mirror is mirrored and does not decode, so the mirror view is
// flipped back first; reflection + flip is a proper view, so corner identities survive, and the
// corners are then mapped to full-frame pixels with ViewMap::to_full — where their winding is
// reversed relative to the direct view (clockwise instead of counter-clockwise). Layouts must
// list corners in this identity order.
//
// What is found: apriltag's quad search at full resolution (quad_decimate 1: small tags) and a
// second one at apriltag's default decimation 2 on the same raw grey levels (it finds some
// blurred, noisy or large tags the first fragments); the second adds the tags the first missed.
// Decodes are accepted as apriltag accepts them (≤ 2 corrected bits, no margin threshold), so
// with the defaults every tag apriltag's own defaults find is found, and more
// (tests/calib/tag_differential_test.cpp: fixture renders, photo-like pictures, real photos).
// Quads are searched on the plain grey levels: the camera's gamma is undone only where it
// matters, in the corner refinement below (refine_gamma); mapping the image before the search
// (linearize_gamma) loses tags on real photos.
//
// AprilTag reports pixel-edge coordinates; they are shifted by −½ px to OpenCV's pixel-centre
// convention here. Then (refine_corners) each corner is re-measured from the tag's outer edges on
// the full-resolution view — the flipped mirror view too, before its corners are mapped back —
// and (refine_grid) from all its black/white edges as one homography, where its cells are wide
// enough (grid_refine.hpp). Last (check_occlusion) a tag partly hidden by something in front of
// it is flagged `occluded`, with the reason: it still decodes, but its corners are tenths of a
// px off (on the simulator's sessions, the target's wing past the front panel: flagged corners
// 0.3–1.0 px RMS from the truth, the rest 0.05; `mother calibrate --truth` prints both).
//
// Pitfalls: a detector is not thread-safe (one per thread; nthreads parallelises inside);
// quad_decimate > 1 is faster but costs corner accuracy; tags need a white margin.
#pragma once

#include <array>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "calib/corner_refine.hpp"
#include "calib/grid_refine.hpp"
#include "calib/ring_check.hpp"
#include "capture/split.hpp"

namespace mother::calib {

struct DetectorOptions {
  double quad_decimate = 1.0;       // 1..4: detect quads on a decimated image; 2 ≈ 2.7× faster,
                                    // less accurate and misses small tags
  double second_pass_decimate = 2;  // 0 = off, else 1..4: a second quad search at this
                                    // decimation (apriltag's default), adding the tags the first
                                    // missed: decimation smooths, and finds some blurred, noisy or
                                    // large tags full resolution fragments. With it the detector
                                    // finds every tag apriltag's defaults find (differential
                                    // test); costs ~+30 % of the detection
  double quad_sigma = 0.0;          // 0..2 px: Gaussian blur before quad detection (noisy images)
  bool refine_edges = true;         // snap quad edges to strong gradients (keep on)
  double decode_sharpening = 0.25;  // 0..1: sharpen the decoded bits (helps blurry small tags)
  int nthreads = 2;                 // 1..64 worker threads inside the detector
  int max_hamming = 2;              // 0..2: accepted bit errors (apriltag's default, 2; tag36h11
                                    // codes are ≥ 11 bits apart)
  double min_decision_margin = 0;   // 0..255: reject weaker decodes. apriltag applies none;
                                    // true tags decode at 13–30 on blurred, dim photos, renders
                                    // at 40+; no false decode in the differential test at 0
  double linearize_gamma = 1.0;     // 1..3, 1 = off; grey levels mapped v ↦ 255 (v/255)^γ before
                                    // quad detection and decoding only (the corner refinement
                                    // works in linear light anyway, refine_gamma). Above 1 it
                                    // loses small and shadowed tags on photos (differential test,
                                    // docs/notes/calib.md)
  // 0 = off; else cornerSubPix half-window in px (capped to 1/10 of the tag side). Off: on
  // L-shaped tag corners cornerSubPix is biased ~0.2–0.4 px inward (measured), apriltag's edge
  // fit is not.
  int subpix_half_window = 0;
  bool refine_corners = true;   // re-measure the four corners from the black border's edges on
                                // the full-resolution, linearised view (corner_refine.hpp):
                                // apriltag's own corners carry ~0.1 px pose-dependent errors.
                                // Off (`--no-refine`) for comparison
  double refine_gamma = 0;      // 0 or 1..3: grey-level response undone for that refinement:
                                // 0 = the sRGB curve (webcams, the simulator), else a power law
                                // (1: linear images). Wrong by ±0.5 of gamma moves edges ±0.1 px
                                // (squares grow or shrink); check a camera with a printed target
  EdgeRefineOptions refine;     // the refinement's settings
  bool refine_grid = true;      // then fit the corners to every black/white boundary of the tag
                                // as one homography (grid_refine.hpp; needs refine_corners)
  GridRefineOptions grid;       // its settings
  bool check_occlusion = true;  // flag tags partly hidden by something in front of them
                                // (TagDetection::occluded): a dark occluder over the white ring
                                // (ring_check.hpp), or a border side off where the rest of the
                                // tag puts it (grid refinement, max_border_offset_px); the tag
                                // still decodes but its corners are 0.3-1.3 px off (measured).
                                // Calibration leaves flagged sightings out
  RingCheckOptions ring;        // the ring test's settings

  bool check(std::string* why) const;
};

enum class TagView { kDirect = 0, kMirror = 1, kWhole = 2 };
const char* tag_view_name(TagView v);  // "direct", "mirror", "whole"

struct TagDetection {
  TagView view = TagView::kDirect;
  int id = -1;
  std::array<cv::Point2d, 4> corners;  // full-frame pixels, apriltag p[k] identity (see above)
  cv::Point2d center;                  // full-frame pixels
  double decision_margin = 0;          // apriltag's decode confidence
  int hamming = 0;                     // corrected bit errors
  double sharpness = 0;                // mean |Laplacian|² inside the tag (blur indicator)
  bool refined = false;                // corners re-measured from the edges (refine_corners)
  bool grid_refined = false;           // ... and from all the tag's edges (refine_grid)
  double edge_width_px = 0;            // widest side's step width (px, refine_corners): blur
                                       // across it (EdgeRefineStats::edge_width_px)
  bool occluded = false;               // partly hidden (check_occlusion): corners unreliable
  std::string occluded_why;            // which side and what showed it, when occluded
};

class TagDetector {
 public:
  explicit TagDetector(const DetectorOptions& options = {});
  ~TagDetector();
  TagDetector(const TagDetector&) = delete;
  TagDetector& operator=(const TagDetector&) = delete;

  // `gray`: 8-bit single channel (BGR is converted). Direct view as is, mirror view flipped as
  // the split says; both mapped to full-frame pixels. Sorted by (view, id).
  std::vector<TagDetection> detect_views(const cv::Mat& gray, const capture::MirrorSplit& split);
  // The unsplit image (an ordinary photograph of printed tags).
  std::vector<TagDetection> detect_whole(const cv::Mat& gray);
  const DetectorOptions& options() const { return options_; }
  // The camera's lens (full-frame K and distortion, e.g. from a first calibration): from now on
  // the corner refinement fits edges in the undistorted image, where they are straight
  // (corner_refine.hpp). clear_lens() goes back to straight edges in the image.
  void set_lens(const cv::Matx33d& K, const cv::Vec<double, 5>& dist);
  void clear_lens();
  bool has_lens() const { return has_lens_; }
  // The lens set_lens gave (false, and K and dist untouched, without one): to give other
  // detectors (one per thread) the same state.
  bool lens(cv::Matx33d* K, cv::Vec<double, 5>* dist) const;

 private:
  std::vector<TagDetection> detect_image(const cv::Mat& gray_view, TagView view,
                                         const capture::ViewMap& map);
  struct Impl;
  std::unique_ptr<Impl> impl_;
  DetectorOptions options_;
  bool has_lens_ = false;
  double intr_[4] = {0, 0, 0, 0}, dist_[5] = {0, 0, 0, 0, 0};
};

}  // namespace mother::calib
