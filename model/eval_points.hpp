// model/eval_points.hpp — EVALUATION ONLY: measured points against the simulator's truth, for the
// figures of `mother measure --truth` and `mother build-model --truth`. It reads the truth and
// only adds to a report: nothing measured or built depends on it.
//
//   model::Truth t;  model::load_truth("corpus.truth.json", &t);
//   model::NameMatch names = model::match_bead_names(measured_postures, truth_postures);
//   nlohmann::json j = model::point_errors(measured_postures, names.renamed(truth_postures),
//                                          posture_names);
//   // j: errors_mm {beads, lips, incisors}, misnamed, per-point and per-bead detail
//
// Our bead names follow the naming convention (model/reference.hpp), the truth's are the
// simulator's: before any comparison each of our beads is matched one-to-one to a truth bead,
// greedily by the median of their distances over the postures where both are measured, within
// match_gate_mm (a name is an identity over the session: one posture's misname must not decide
// the match). A bead is then *misnamed* in a posture when it lies farther than 2.5 mm from its
// matched truth bead there (it took another bead's blob, or a ghost pair).
// Pitfalls: a bead never matched (farther than the gate from every truth bead at every posture)
// counts as misnamed in every posture it was measured in.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <array>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "model/eval_truth.hpp"
#include "model/points.hpp"

namespace mother::model {

struct NameMatch {
  std::array<int, kBeads> truth_of;  // our bead b ↔ truth bead truth_of[b] (−1: unmatched)
  NameMatch() { truth_of.fill(-1); }
  // The truth postures with their beads renamed to ours (unmatched beads of ours: missing).
  std::vector<PointSet> renamed(const std::vector<PointSet>& truth) const;
  std::vector<bool> renamed_rigid(const std::vector<bool>& truth_rigid) const;
};
NameMatch match_bead_names(const std::vector<PointSet>& measured,
                           const std::vector<PointSet>& truth, double match_gate_mm = 5.0);

// A truth's beads renamed to a model's (matched one-to-one against the truth's first frame, at
// the model's posture fitted to it; a bead not in the model is matched to none): every frame's
// points and pixels. Used where a tracked model is compared with a truth (`track --truth`).
struct FaceModel;
void rename_truth_to_model(const FaceModel& model, Truth* truth, double gate_mm = 5.0);

// errors_mm {beads, lips, incisors}, errors_per_point_mm (lips, LT), errors_per_bead_mm,
// misnamed_beads {total, per_posture}, bead_error_detail; prints the headline lines to stdout.
nlohmann::json point_errors(const std::vector<PointSet>& measured,
                            const std::vector<PointSet>& truth_renamed,
                            const std::vector<std::string>& posture_names);

// Our rigid flags against the truth's (renamed): agree, ours only, truth only.
nlohmann::json rigid_agreement(const std::vector<bool>& ours, const std::vector<bool>& truth);

}  // namespace mother::model
