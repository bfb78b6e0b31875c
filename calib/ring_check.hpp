// calib/ring_check.hpp — is a detected tag's white ring (its one-cell quiet zone) clear all
// around, or is part of it hidden by something in front of the tag?
//
//   cv::Mat linear = calib::linearize(gray_view, 0);
//   calib::RingCheckStats st;
//   if (!calib::white_ring_clear(linear, {}, 8, corners, &st)) std::cout << st.why;
//
// Why: every corner measurement (apriltag's, refine_tag_corners', refine_tag_grid's) reads the
// black border against the white ring beside it. When an object in front of the target (on the
// bite-plane target: its own wing seen past the front panel at a large yaw; a finger, a lip)
// covers part of the ring, the tag still decodes, but the edge on that side is measured against
// the occluder: the fixture's flagged sightings are 0.47 px RMS from the truth, the rest 0.06.
// (A light occluder over the black border itself leaves the ring white: refine_tag_grid's border
// test catches that one; on a rendered session 9 such sightings among 1300 had moved the
// principal point 0.5 px, too few and too small for a reprojection-residual test to catch.)
// Here the ring is sampled through the tag's homography at several depths across its width,
// against black and white levels of the tag's own border and ring (the white one a plane,
// following a light gradient, fitted with the dark samples trimmed away), and a side with more
// than a few samples clearly darker than white is called hidden.
//
// Pitfalls: a tag printed with less than one cell of white margin, or pasted next to a dark
// edge, fails the test everywhere (that target breaks every corner measurement anyway); glare
// (a brighter ring) is not an occlusion; tags with cells under min_cell_px are not checked (the
// ring is too narrow to sample across) and count as clear, as do sides whose ring is narrower
// than min_clearance_px / depth_far in the image (a grazing view).
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <array>
#include <opencv2/core.hpp>
#include <string>

#include "calib/corner_refine.hpp"

namespace mother::calib {

struct RingCheckOptions {
  double depth_near = 0.3;        // 0.1..0.9: innermost sampled depth into the ring, cells
                                  // from the black border (nearer, the border's blur darkens it)
  double depth_far = 0.8;         // depth_near..0.95: outermost; the area window reaches half a
                                  // cell into the ring and the blur a little more, so an
                                  // occluder nearer than ~0.8 cell moves the edge
  double min_clearance_px = 1.5;  // 0..4: and at least this far from the border in the image
                                  // (the blur of the black border darkens nearer samples; on a
                                  // foreshortened side the depths shrink, or the side is skipped)
  double max_darkening = 0.25;    // 0.05..0.9: a sample is hidden when darker than the white
                                  // plane by more than this fraction of white − black
  double max_hidden_side = 0.04;  // 0..1: a side is hidden when more than this fraction of its
                                  // samples is (one stray sample is noise, not an occluder)
  double min_cell_px = 2;         // 1..8: tags with narrower cells are not checked

  bool check(std::string* why) const;
};

struct RingCheckStats {
  bool checked = false;            // false: cells too small (or outside the image), not judged
  int samples = 0;                 // ring samples taken
  int hidden = 0;                  // ... of them darker than white by more than max_darkening
  double worst_side_fraction = 0;  // largest hidden fraction of one side's samples
  std::string why;                 // when white_ring_clear() returned false
};

// `corners`: the black square's 4 corners in order around it (pixel centres at integers), as
// refine_tag_grid takes them; `cells`: cells across the black square (tag36h11: 8). With a lens
// the tag is taken as a homography in the undistorted image. Returns false when a side of the
// ring is hidden (stats->why says which and how much).
bool white_ring_clear(const cv::Mat& linear, const RingCheckOptions& options, int cells,
                      const std::array<cv::Point2f, 4>& corners, RingCheckStats* stats = nullptr,
                      const EdgeLens* lens = nullptr);

}  // namespace mother::calib
