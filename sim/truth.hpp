// sim/truth.hpp — what the simulator knows about each frame it renders, written as JSON (truth)
// and YAML (labels) for every later test to compare against.
//
//   sim::TruthWriter truth(scene.rig, "calib", seed, target_from_head);
//   truth.set_speaker(speaker);           // its point names, rigid flags and parameters
//   truth.add(frame);                     // one sim::TruthFrame per rendered frame
//   std::string why;
//   if (!truth.write("fixtures/calib.truth.json", &why)) ...
//
// Truth JSON (mm, pixels in the full frame, transforms b_from_a as 4x4 row-major arrays):
//   {"scene", "seed", "fps", "head_frame": "...", "rig": {image_size, K, dist, split, mirror},
//    "point_names": [P], "rigid": [P bools], "articulator_names": [...],
//    "beads_visible": false, "lip_makeup": false, "natural_lip_rgb": [r, g, b]  (each only when
//                false: no beads drawn / the lips' own colour; absent = true, older truths),
//    "target_from_head" (calibration scenes),
//    "speaker": {id, beads_count, bead_diameter_mm, shape: {...}, lips: {...}, jaw: {...},
//                articulation: {gain: {...}, offset: {...}}, look: {...}}  (absent for the
//                base speaker with 32 beads, whose truth is unchanged),
//    "frames": [{index, sequence, timestamp_us, phoneme | null, articulators {name: value},
//                camera_from_head, camera_from_target?, points_in_head [P x 3],
//                points_px {direct: [P x [u,v] | null], mirror: [...]}}]}
// P = beads + 32: 64 with the default 32 beads (B01..B32 L01..L30 UT LT, what model/ reads);
// with K beads the names are B01..BK, L01..L30, UT, LT.
// A point's mirror pixel is camera.project(reflect(camera_from_head · x)); null when hidden
// (outside the view's split rectangle, behind the camera, occluded, or outside the mirror).
// No mirror (Rig::has_mirror() false): "rig": {..., "split": {"direct": [0, 0, W, H] (the whole
// frame, or what the scene gave), "mirror": null}, "mirror": null}, and every frame's
// points_px.mirror is P nulls (the array stays, so a reader of points_px needs no change).
// A loader must take a null mirror as "monocular": no plane, no mirror view, no triangulation.
// Beads not drawn ("beads_visible": false): B01..BK are still where the bead centres would be
// (one bead radius off the skin) and their pixels are reported where the skin under them is seen.
// Numbers keep 4 decimals (pixels, mm) and 8 for rotations: far below any error we measure.
//
// Labels YAML: {scene, fps, frames, segments: [{name, first_frame, last_frame, center?}],
// words: [...]} — segments are phonemes (speech scenes) or postures (corpus; `center` is the
// labelled central frame). Frame ranges are inclusive.
//
// Pitfalls: the truth is for evaluation only (docs/ARCHITECTURE.md): outside sim/, only eval*
// units, tests and benchmarks may read it; a null pixel is a hidden point, not a zero.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "sim/rig.hpp"
#include "sim/speaker.hpp"

namespace mother::sim {

inline constexpr const char* kHeadFrameDoc =
    "occlusal frame, fixed to the skull and defined by the bite plate: origin at the midpoint of "
    "the upper incisors' cutting edge; +x forward (anterior, out of the face), +y to the "
    "speaker's left, +z up; the occlusal plane is z = 0; mm";

struct TruthFrame {
  int index = 0;
  uint64_t sequence = 0;
  int64_t timestamp_us = 0;
  std::optional<std::string> phoneme;
  Articulators articulators;
  Eigen::Matrix4d camera_from_head = Eigen::Matrix4d::Identity();
  std::optional<Eigen::Matrix4d> camera_from_target;
  // Occluder scenes only: indices of the points the occluder hides in either view, written as
  // the frame's "hidden": [names] (absent otherwise, so other truths are unchanged).
  std::optional<std::vector<int>> hidden;
  PointArray points_in_head;
  std::vector<std::optional<Eigen::Vector2d>> direct, mirror;  // points_in_head.size() each
};

class TruthWriter {
 public:
  TruthWriter(const Rig& rig, const std::string& scene, uint64_t seed,
              std::optional<Eigen::Matrix4d> target_from_head);
  // The speaker whose points the frames carry (default: the base speaker's 64 names and flags,
  // no `speaker` object).
  void set_speaker(const Speaker& speaker);
  void add(const TruthFrame& f);
  size_t frames() const { return frames_.size(); }
  std::string to_json() const;
  bool write(const std::string& path, std::string* why) const;

 private:
  Rig rig_;
  std::string scene_;
  uint64_t seed_;
  std::optional<Eigen::Matrix4d> target_from_head_;
  std::vector<std::string> names_ = Speaker::point_names();
  std::vector<bool> rigid_ = Speaker::rigid_points();
  bool described_ = false;  // write the `speaker` object
  bool beads_visible_ = true, lip_makeup_ = true;
  Eigen::Vector3f natural_lip_rgb_ = Eigen::Vector3f::Zero();
  int64_t speaker_id_ = 0;
  int beads_count_ = kDefaultBeads;
  double bead_diameter_mm_ = 0;
  std::vector<std::pair<std::string, double>> speaker_fields_;
  std::vector<TruthFrame> frames_;
};

struct LabelSegment {
  std::string name;
  int first_frame = 0, last_frame = 0;
  int center = -1;  // -1: none
};

std::string labels_to_yaml(const std::string& scene, double fps, int frames,
                           const std::vector<LabelSegment>& segments,
                           const std::vector<LabelSegment>& words);
bool write_text(const std::string& path, const std::string& text, std::string* why);

}  // namespace mother::sim
