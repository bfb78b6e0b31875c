// capture/split.hpp — the mirror split: one rig frame holds two views of the face.
//
// The camera sees the speaker directly (default: left half of the frame) and, in a mirror at
// about 45°, in profile (default: right half). The splitter cuts the frame into a direct view and
// a mirror view; the mirror view is flipped horizontally so it reads as an ordinary camera image
// (AprilTags, face detectors and people expect unmirrored pictures). ViewMap converts pixel
// coordinates between a view and the full frame, in both directions.
//
//   SplitGeometry g = SplitGeometry::halves(640, 480);
//   MirrorSplit split(g);
//   cv::Mat direct, mirror;
//   split.split(bgr, &direct, &mirror);       // direct: a no-copy ROI; mirror: flipped copy
//   cv::Point2d p_full = split.map(ViewKind::kMirror).to_full({10.5, 20.25});
//
// Without a mirror (an ordinary webcam: SplitGeometry::whole, has_mirror() false) the mirror
// rectangle is the empty {0, 0, 0, 0}: the whole frame is the direct view, MirrorSplit gives an
// empty mirror Mat and no mirror pixels exist (map(kMirror) must not be used).
//
//   MirrorSplit mono(SplitGeometry::whole(640, 480));
//   mono.split(bgr, &direct, &mirror);        // direct: the whole frame; mirror.empty()
//
// Conventions: pixel centres at integer coordinates (OpenCV's). A flipped view maps x_view to
// x_full = roi.x + roi.w − 1 − x_view, so view pixel (0, y) is the full-frame pixel at the ROI's
// right edge. Pitfalls: the direct view shares memory with the full frame (clone it to keep it
// past the next frame); geometry must be checked against the frame size (check()).
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <opencv2/core.hpp>
#include <string>

namespace mother::capture {

struct PixelRect {
  int x = 0, y = 0, w = 0, h = 0;            // top-left corner and size, full-frame pixels
  bool contains(double u, double v) const {  // pixel-centre convention: [x−½, x+w−½)
    return u >= x - 0.5 && u < x + w - 0.5 && v >= y - 0.5 && v < y + h - 0.5;
  }
  bool operator==(const PixelRect&) const = default;
};

enum class ViewKind { kDirect = 0, kMirror = 1 };
const char* view_name(ViewKind v);  // "direct", "mirror"

struct SplitGeometry {
  PixelRect direct;         // where the face is seen directly
  PixelRect mirror;         // where the mirror is seen
  bool flip_mirror = true;  // flip the mirror view horizontally (it is a reflection)

  // Left half direct, right half mirror (odd widths: the extra column goes to the mirror).
  static SplitGeometry halves(int width, int height);
  // No mirror: the whole frame direct, the mirror rectangle {0, 0, 0, 0}.
  static SplitGeometry whole(int width, int height);
  // False when the mirror rectangle is exactly {0, 0, 0, 0} (a monocular camera).
  bool has_mirror() const { return !(mirror == PixelRect{}); }
  // The direct rectangle non-empty and inside a width×height frame; so is the mirror one unless
  // it is {0, 0, 0, 0} (no mirror; any other empty rectangle is refused). They may overlap.
  bool check(int width, int height, std::string* why) const;
};

// Pixel mapping between one view and the full frame. Pure arithmetic, exactly invertible.
struct ViewMap {
  PixelRect roi;
  bool flipped = false;

  cv::Point2d to_full(cv::Point2d in_view) const {
    return {flipped ? roi.x + (roi.w - 1) - in_view.x : roi.x + in_view.x, roi.y + in_view.y};
  }
  cv::Point2d to_view(cv::Point2d in_full) const {
    return {flipped ? roi.x + (roi.w - 1) - in_full.x : in_full.x - roi.x, in_full.y - roi.y};
  }
  // d(x_full)/d(x_view): −1 for a flipped view (Jacobians of view coordinates need it).
  double x_sign() const { return flipped ? -1.0 : 1.0; }
};

class MirrorSplit {
 public:
  explicit MirrorSplit(const SplitGeometry& geometry);

  // *direct becomes an ROI header into `full` (no copy); *mirror is written into its own buffer
  // (allocated on the first call, reused after). `full` must contain both rectangles. Without
  // a mirror (has_mirror() false) *mirror is released: empty.
  void split(const cv::Mat& full, cv::Mat* direct, cv::Mat* mirror) const;
  // The mirror view only (e.g. for a detector), flipped as configured; empty without a mirror.
  void mirror_view(const cv::Mat& full, cv::Mat* mirror) const;

  const ViewMap& map(ViewKind v) const { return v == ViewKind::kDirect ? direct_ : mirror_; }
  const SplitGeometry& geometry() const { return geometry_; }

 private:
  SplitGeometry geometry_;
  ViewMap direct_, mirror_;
};

}  // namespace mother::capture
