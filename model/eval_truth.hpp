// model/eval_truth.hpp — EVALUATION ONLY: the simulator's truth JSON (what `mother simulate
// --truth` writes), loaded for figures. No step a user runs may depend on it: only evaluation
// units (`*/eval_*.{hpp,cpp}`), tests, benchmarks and sim/ include this header, and
// tests/apps/truth_fence_test.cpp fails when any other source does (docs/ARCHITECTURE.md).
//
//   model::Truth truth;
//   base::Status s = model::load_truth("fixtures/corpus.truth.json", &truth);
//   const model::TruthFrame* f = truth.frame(12);   // points in the truth's own bead names
//
// Pitfalls: the truth's bead names are the simulator's, not ours (ours follow the naming
// convention of model/reference.hpp): compare through eval_points.hpp's name matching. Truth
// files are big (every rendered frame): load once.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "calib/rig.hpp"
#include "base/status.hpp"
#include "model/points.hpp"

namespace mother::model {

// The simulator's truth JSON, the parts model/ compares against.
struct TruthFrame {
  int index = 0;
  std::string phoneme;  // "" when null
  Eigen::Matrix4d camera_from_head = Eigen::Matrix4d::Identity();
  std::optional<Eigen::Matrix4d> camera_from_target;
  PointSet points;  // all valid
  std::array<std::optional<Eigen::Vector2d>, kPoints> direct_px, mirror_px;
};
struct Truth {
  calib::Rig rig;  // the true rig (development only: real figures use the calibrated one)
  std::vector<std::string> point_names;
  std::vector<bool> rigid;
  std::optional<Eigen::Matrix4d> target_from_head;
  std::vector<TruthFrame> frames;
  const TruthFrame* frame(int index) const;  // by `index`, nullptr if absent
};
base::Status load_truth(const std::string& path, Truth* truth);

}  // namespace mother::model
