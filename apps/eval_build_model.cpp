#include "apps/eval_build_model.hpp"

#include <cstdio>

#include "model/eval_points.hpp"
#include "model/eval_truth.hpp"

namespace mother::apps {

bool eval_build_model(const std::string& truth_path, const std::vector<model::Posture>& postures,
                      const std::vector<bool>& rigid, nlohmann::json* j, std::string* err) {
  model::Truth t;
  const base::Status s = model::load_truth(truth_path, &t);
  if (!s.ok()) return *err = s.message, false;
  std::vector<model::PointSet> meas, tru;
  std::vector<std::string> names;
  for (const auto& p : postures) {
    const model::TruthFrame* f = t.frame(p.frame);
    if (!f) return *err = truth_path + ": no frame " + std::to_string(p.frame), false;
    meas.push_back(p.points), tru.push_back(f->points), names.push_back(p.name);
  }
  const model::NameMatch match = model::match_bead_names(meas, tru);
  const nlohmann::json e = model::point_errors(meas, match.renamed(tru), names);
  for (const auto& [k, v] : e.items()) (*j)[k] = v;
  nlohmann::json m = nlohmann::json::object();
  for (int b = 0; b < model::kBeads; ++b)
    if (match.truth_of[b] >= 0)
      m[model::point_names()[b]] = t.point_names[size_t(match.truth_of[b])];
  (*j)["bead_names_to_truth"] = m;
  (*j)["rigid_agreement"] = model::rigid_agreement(rigid, match.renamed_rigid(t.rigid));
  return true;
}

bool eval_measure(const std::string& truth_path, const model::PointsFile& pf, std::string* err) {
  model::Truth t;
  const base::Status s = model::load_truth(truth_path, &t);
  if (!s.ok()) return *err = s.message, false;
  std::vector<model::PointSet> meas, tru;
  std::vector<std::string> names;
  for (const model::MeasuredFrame& f : pf.frames)
    if (const model::TruthFrame* tf = t.frame(f.index))
      meas.push_back(f.points), tru.push_back(tf->points), names.push_back(std::to_string(f.index));
  const model::NameMatch match = model::match_bead_names(meas, tru);
  std::printf("measured vs truth over %zu frames\n", meas.size());
  model::point_errors(meas, match.renamed(tru), names);
  return true;
}

}  // namespace mother::apps
