// sim/target.hpp — the bite-plane calibration target: a rigid plastic plate the speaker bites,
// reaching forward out of the mouth and carrying tag36h11 AprilTags on two panels, one facing
// the camera (front panel) and one facing the mirror (side wing on the speaker's left, +y), so
// that every frame shows tags in both views. Its layout (fixtures/target.yaml) is what calib/
// reads to match detections to 3D corners.
//
//   sim::TargetLayout layout = sim::TargetLayout::standard();
//   std::string why;
//   sim::save_layout("fixtures/target.yaml", layout, &why);
//   sim::TargetLayout back;
//   if (!sim::load_layout("fixtures/target.yaml", &back, &why)) die(why);
//   sim::Mesh plate = sim::build_target_mesh(back);     // in the target frame, mm
//
// Target frame (mm): origin at the front end of the bite plate, on the speaker's mid-sagittal
// plane and on the occlusal plane (the plate's upper surface, where the upper incisors rest);
// axes parallel to the head frame: +x forward (out of the mouth), +y to the speaker's left,
// +z up. target_from_head maps head-frame points to target-frame points (a pure translation in
// the standard layout: the head frame is defined by the bite plate).
//
// Tag corners are listed in the AprilTag library's detection order: p[0..3] wrap
// counter-clockwise in the tag's own upright image starting at its bottom-left corner
// (bottom-left, bottom-right, top-right, top-left of the black border square, whose side is
// tag_size_mm). Front-panel tags are upright in the direct view; wing tags are upright in the
// *horizontally flipped* mirror view (what a camera standing on the speaker's left would see).
//
// Pitfalls: the layout file, the rendered (or printed) target and calib/ must agree: calib/
// matches detections to 3D corners through the file alone; wing tags read upright only in the
// flipped mirror view.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "sim/mesh.hpp"

namespace mother::sim {

struct TargetTag {
  int id = 0;
  std::string panel;                       // "front" or "wing"
  std::array<Eigen::Vector3d, 4> corners;  // target frame, detection order (see above)
};

struct TargetBox {
  std::string name;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // target frame, mm
  Eigen::Vector3d size = Eigen::Vector3d::Ones();    // extents along x, y, z, mm
};

struct TargetLayout {
  std::string family = "tag36h11";  // the only family the simulator renders
  double tag_size_mm = 26;          // side of the black border square (8 of the 10 cells)
  Eigen::Matrix4d target_from_head = Eigen::Matrix4d::Identity();
  std::vector<TargetBox> plate;  // the plastic body
  std::vector<TargetTag> tags;

  // The default layout: 12 tags on the front panel (3 rows of 4), 4 on the wing.
  static TargetLayout standard();
  bool check(std::string* why) const;
};

std::string layout_to_yaml(const TargetLayout& layout);
bool save_layout(const std::string& path, const TargetLayout& layout, std::string* why);
// Reads a layout; *why names the file and the offending key.
bool load_layout(const std::string& path, TargetLayout* layout, std::string* why);

// The renderable plate (boxes) and tag quads (apriltag_to_image textures, sharp at
// `texels_per_cell`), in the target frame. With `paper` (the webcam presets; rig.hpp
// PaperOptions) the labels are real prints: fibre texture on the white, toner spread by the
// printer (a Gaussian of printer_blur_mm), a semi-gloss specular, and each label bowed
// (cylindrical, about its vertical axis, sag bend_mm at its centre: its corners then stand
// ~0.35 × bend_mm off the layout's plane, which calibration does not model — on purpose).
struct PaperOptions;
Mesh build_target_mesh(const TargetLayout& layout, int texels_per_cell = 16,
                       const PaperOptions* paper = nullptr);

}  // namespace mother::sim
