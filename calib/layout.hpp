// calib/layout.hpp — the bite-plane target: which tags it carries and where their corners are.
//
//   calib::TargetLayout layout;
//   base::Status s = calib::TargetLayout::load("fixtures/target.yaml", &layout);
//   const calib::TagGeometry* g = layout.find(7);          // nullptr: not on this target
//   Eigen::Vector3d c0 = g->corners_in_target[0];           // mm
//   std::vector<calib::TagPlane> faces = layout.planes();   // coplanar groups (printing, init)
//
// The file is the simulator's `fixtures/target.yaml` (the same object the sim renders). Corner k
// of a tag is apriltag's p[k] (see detect.hpp): tag-image (−1,+1), (+1,+1), (+1,−1), (−1,−1),
// i.e. bottom-left, bottom-right, top-right, top-left of the printed tag seen from its front.
// `target_from_head` places the head (occlusal) frame on the target: the speaker bites it.
//
// Accepted YAML (mm):
//   family: tag36h11            # only tag36h11 is supported
//   tag_size_mm: 12             # black-square edge (default for tags without their own size)
//   target_from_head: [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]   # or 16 numbers, row-major
//   tags:
//     - id: 0
//       corners: [[x,y,z], [x,y,z], [x,y,z], [x,y,z]]           # in the target frame, or
//     - id: 1
//       center: [x,y,z]            # tag centre, and the tag's axes in the target frame:
//       x_axis: [1,0,0]            # tag-image +x (right on the print)
//       y_axis: [0,-1,0]           # tag-image +y (down on the print); normal = x × y (into it)
//       size_mm: 12                # optional per tag
//
// Pitfalls: a mirrored layout (corners listed clockwise seen from the front) still loads, but
// every pose then comes out reflected: check() verifies that corners form a square of the stated
// size and that ids are unique.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "base/status.hpp"

namespace mother::calib {

inline constexpr double kMaxTagMm = 1000;  // the largest tag edge a layout may give, mm

struct TagGeometry {
  int id = -1;
  double size_mm = 0;                                // black-square edge
  std::array<Eigen::Vector3d, 4> corners_in_target;  // apriltag p[k] order, mm
  Eigen::Vector3d center() const;
  // Outward normal (toward whoever can read the tag).
  Eigen::Vector3d normal() const;
};

// Tags sharing one plane: a face of the target.
struct TagPlane {
  std::vector<int> ids;
  Eigen::Matrix4d target_from_plane = Eigen::Matrix4d::Identity();  // plane z = 0, +z outward
};

struct TargetLayout {
  std::string family = "tag36h11";
  double tag_size_mm = 0;
  std::vector<TagGeometry> tags;
  Eigen::Matrix4d target_from_head = Eigen::Matrix4d::Identity();
  std::string source;  // file it was loaded from

  const TagGeometry* find(int id) const;
  std::vector<TagPlane> planes(double tol_mm = 0.05) const;
  // Finite numbers throughout, tag sizes in (0, kMaxTagMm], square tags of their size, unique
  // tag36h11 ids, a rigid target_from_head (orthonormal, det +1, last row 0 0 0 1).
  bool check(std::string* why) const;

  static base::Status load(const std::string& path, TargetLayout* layout);
  // A flat grid of tags (ids 0..rows*cols−1) in the plane z = 0, tag-image axes = target axes,
  // `gap_mm` between tags; used by `mother target --grid`.
  static TargetLayout grid(int rows, int cols, double tag_mm, double gap_mm, int first_id = 0);
};

}  // namespace mother::calib
