// apps/eval_build_model.hpp — EVALUATION ONLY: `mother build-model --truth`'s figures. Reads the
// simulator's truth and adds to the report; the model, its points and textures do not depend on
// it (tests/apps/camera_only_test.cpp checks they are byte-identical with and without).
//
//   nlohmann::json j;
//   std::string err;
//   if (!apps::eval_build_model("corpus.truth.json", postures, rigid, &j, &err)) fail(err);
//   // j: errors_mm {beads, lips, incisors}, misnamed, rigid_agreement, per-point detail
//
// Our bead names (model/reference.hpp) are matched to the truth's one-to-one at the chart
// posture first (model/eval_points.hpp).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "model/build.hpp"

namespace mother::apps {

bool eval_build_model(const std::string& truth_path, const std::vector<model::Posture>& postures,
                      const std::vector<bool>& rigid, nlohmann::json* report, std::string* err);

// `mother measure --truth`: prints the errors of every measured frame's points.
bool eval_measure(const std::string& truth_path, const model::PointsFile& points, std::string* err);

}  // namespace mother::apps
