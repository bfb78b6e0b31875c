// model/points.hpp — the 64 facial points of one posture, and the files that carry them.
//
// A posture is 64 named 3D points in the head (occlusal) frame, mm: 32 beads B01..B32, 30 lip
// points L01..L30 and the incisors UT, LT, in that fixed order (the simulator's `point_names`).
// Any point may be missing (hidden in a view, not detected): it is then *absent*, never guessed.
//
//   model::PointsFile pf;
//   base::Status s = model::load_points("points.json", &pf);     // written by `mother measure`
//   Eigen::VectorXd x = pf.frames[0].points.flat();                 // 192 values, NaN = missing
//
//   model::Labels labels;                                           // its labels YAML
//   s = model::load_labels("fixtures/corpus.labels.yaml", &labels);
//
// points.json: {"format": "mother-points-1", "point_names": [64], "rigid": [64 bools],
//   "frames": [{"index", "label" | null, "points_in_head": [64 x ([x,y,z] | null)],
//               "camera_from_head": 4x4 row-major | null}]}
// load_points refuses (kBadInput, "FILE: 'frames[2].points_in_head[7][1]' must be a finite
// number"): a missing key, a wrong type, NaN/±inf, arrays of the wrong size (64 points of 3,
// 4×4 poses, 64 rigid flags), a negative or repeated frame index.
// Head frame: origin at the upper incisors' edge midpoint, +x forward, +y speaker's left, +z up.
//
// Pitfalls: the flat layout is point-major (x0 y0 z0 x1 …); NaN marks a missing coordinate and
// a point is missing as a whole. Truth files are big (every rendered frame): load once.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "base/status.hpp"
#include "calib/rig.hpp"

namespace mother::model {

// x_in_b = b_from_a · x_in_a for a 4×4 rigid transform (the poses points files carry).
inline Eigen::Vector3d apply_transform(const Eigen::Matrix4d& b_from_a,
                                       const Eigen::Vector3d& x_in_a) {
  return b_from_a.topLeftCorner<3, 3>() * x_in_a + b_from_a.topRightCorner<3, 1>();
}

inline constexpr int kPoints = 64, kBeads = 32, kLipPoints = 30, kDims = 3 * kPoints;
inline constexpr int kFirstLip = 32, kUT = 62, kLT = 63;

// "B01".."B32", "L01".."L30", "UT", "LT".
const std::vector<std::string>& point_names();
// Index of a point name, -1 when unknown.
int point_index(const std::string& name);
enum class PointGroup { kBead, kLip, kIncisor };
PointGroup point_group(int index);

struct PointSet {
  std::array<Eigen::Vector3d, kPoints> x;  // head frame, mm (meaningless where !valid)
  std::array<bool, kPoints> valid{};       // false: missing

  PointSet() { x.fill(Eigen::Vector3d::Zero()); }
  int count_valid() const;
  int count_valid(PointGroup g) const;
  Eigen::VectorXd flat() const;                         // 192 values, NaN where missing
  static PointSet from_flat(const Eigen::VectorXd& v);  // NaN → missing
  void set(int i, const Eigen::Vector3d& p) { x[i] = p, valid[i] = true; }
};

struct MeasuredFrame {
  int index = 0;                                    // frame index in the recording
  std::string label;                                // posture name ("" when unlabelled)
  PointSet points;                                  // head frame
  std::optional<Eigen::Matrix4d> camera_from_head;  // absent when the pose failed
};

struct PointsFile {
  std::vector<bool> rigid = std::vector<bool>(kPoints, false);  // beads rigid with the skull
  std::vector<MeasuredFrame> frames;
};

base::Status save_points(const std::string& path, const PointsFile& pf);
// Files `mother build-model` writes beside model.yaml: "<dir>/<stem>.points.json" (its measured
// points) and "<dir>/<stem>.beads.json" (the bead reference it measured with, model/measure.hpp).
std::string points_path_of(const std::string& model_path);
std::string beads_path_of(const std::string& model_path);
base::Status load_points(const std::string& path, PointsFile* pf);

// Labels YAML (simulator's layout, also written by `mother record-corpus`): segments are
// postures with inclusive frame ranges and an optional labelled central frame.
struct Segment {
  std::string name;
  int first_frame = 0, last_frame = 0;
  int center = -1;  // -1: none (use the middle of the range)
  int central_frame() const { return center >= 0 ? center : (first_frame + last_frame) / 2; }
};
struct Labels {
  std::string scene;
  double fps = 25;
  int frames = 0;
  std::vector<Segment> segments;
  // Non-empty names, first ≤ center ≤ last, ranges inside [0, frames) when frames > 0, no
  // overlaps, and — for a corpus, where each segment is a posture — no duplicate names
  // ("inconsistent labels" otherwise). Utterance labels repeat phonemes: unique_names = false.
  bool check(std::string* why, bool unique_names = true) const;
};
// Refuses (kBadInput, one line "FILE: 'segments[3].first_frame' must be an integer"): a value of
// the wrong type, fps not finite in (0, 10000], frames/first/last/center not integers in
// [0, 1e8], last < first, a range past `frames`, a center outside its range, a name that is not
// espeak-ng French mnemonics or '_', overlapping ranges and (unique_names) a repeated posture.
base::Status load_labels(const std::string& path, Labels* labels, bool unique_names = true);
base::Status save_labels(const std::string& path, const Labels& labels);

// RMS of 3D distances between a and b over points valid in both and selected by `group`
// (nullopt: all). *count receives the number of points used (0 → returns 0).
double rms_distance(const std::vector<PointSet>& a, const std::vector<PointSet>& b,
                    std::optional<PointGroup> group, int* count = nullptr);

// Beads of `measured` farther than gate_mm from the same bead of `truth`: a misnamed bead (or a
// ghost pair). A correctly named bead is within ~1 mm and its neighbours are ≥ 5.6 mm away on
// the simulator's face, so half that spacing separates the two cases.
int count_misnamed(const PointSet& measured, const PointSet& truth, double gate_mm = 2.5);

}  // namespace mother::model
