#include "model/eval_points.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "model/face_model.hpp"

namespace mother::model {

std::vector<PointSet> NameMatch::renamed(const std::vector<PointSet>& truth) const {
  std::vector<PointSet> out;
  for (const PointSet& t : truth) {
    PointSet r = t;
    for (int b = 0; b < kBeads; ++b) {
      r.valid[b] = truth_of[b] >= 0 && t.valid[truth_of[b]];
      if (r.valid[b]) r.x[b] = t.x[truth_of[b]];
    }
    out.push_back(r);
  }
  return out;
}

std::vector<bool> NameMatch::renamed_rigid(const std::vector<bool>& truth_rigid) const {
  std::vector<bool> r(kPoints, false);
  for (int b = 0; b < kBeads; ++b)
    r[b] = truth_of[b] >= 0 && truth_of[b] < int(truth_rigid.size()) && truth_rigid[truth_of[b]];
  return r;
}

NameMatch match_bead_names(const std::vector<PointSet>& meas, const std::vector<PointSet>& tru,
                           double gate_mm) {
  // A name is an identity over the session: each pair (ours, theirs) is scored by the median of
  // its distances over the postures where both are measured, so that one posture's misname
  // (a bead that took its neighbour's blob there) counts as one misname, not as a wrong match
  // that makes every other posture of that bead misnamed.
  struct Pair {
    double d;
    int ours, theirs;
  };
  std::vector<Pair> c;
  const size_t n = std::min(meas.size(), tru.size());
  std::vector<double> d;
  for (int b = 0; b < kBeads; ++b)
    for (int t = 0; t < kBeads; ++t) {
      d.clear();
      for (size_t k = 0; k < n; ++k)
        if (meas[k].valid[b] && tru[k].valid[t]) d.push_back((meas[k].x[b] - tru[k].x[t]).norm());
      if (d.empty()) continue;
      std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
      if (d[d.size() / 2] < gate_mm) c.push_back({d[d.size() / 2], b, t});
    }
  std::sort(c.begin(), c.end(), [](const Pair& a, const Pair& b) {
    return a.d != b.d ? a.d < b.d : a.ours != b.ours ? a.ours < b.ours : a.theirs < b.theirs;
  });
  NameMatch m;
  std::array<bool, kBeads> taken{};
  for (const Pair& p : c)
    if (m.truth_of[p.ours] < 0 && !taken[p.theirs])
      m.truth_of[p.ours] = p.theirs, taken[p.theirs] = true;
  return m;
}

void rename_truth_to_model(const FaceModel& model, Truth* truth, double gate_mm) {
  if (truth->frames.empty()) return;
  // Matched at the mean posture first (the lips and incisors carry the same names on both
  // sides), the model fitted to the first frame so renamed, then matched again at that posture:
  // the chin beads move by more than the gate between the mean and a closed-jaw frame.
  const PointSet& t0 = truth->frames[0].points;
  PointSet m = model.points(Params::Zero());
  NameMatch match;
  for (int round = 0; round < 2; ++round) {
    for (int b = 0; b < kBeads; ++b)
      if (model.mean.segment<3>(3 * b).isZero()) m.valid[b] = false;  // not in the model
    match = match_bead_names({m}, {t0}, gate_mm);
    m = model.points(model.fit(match.renamed({t0})[0]));
  }
  std::vector<bool> rigid(truth->rigid.size(), false);
  for (TruthFrame& f : truth->frames) {
    const TruthFrame old = f;
    for (int b = 0; b < kBeads; ++b) {
      const int t = match.truth_of[b];
      f.points.valid[b] = t >= 0;
      if (t >= 0) f.points.x[b] = old.points.x[t];
      f.direct_px[b] = t >= 0 ? old.direct_px[t] : std::nullopt;
      f.mirror_px[b] = t >= 0 ? old.mirror_px[t] : std::nullopt;
    }
  }
  truth->rigid = match.renamed_rigid(truth->rigid);
}

namespace {

// Per bead: RMS over the postures, the mean error vector (bias, head frame) and the count;
// then the decomposition of all bead errors: the share explained by the beads' biases, the
// rest (noise), and the per-posture mean error (common to a posture's beads: a head pose error).
nlohmann::json bead_errors(const std::vector<PointSet>& meas, const std::vector<PointSet>& tru) {
  nlohmann::json per = nlohmann::json::object();
  std::array<Eigen::Vector3d, kBeads> bias;
  std::array<int, kBeads> count{};
  double s_bias = 0, s_noise = 0;
  int n_all = 0;
  for (int q = 0; q < kBeads; ++q) {
    bias[q].setZero();
    double s2 = 0;
    for (size_t k = 0; k < meas.size(); ++k)
      if (meas[k].valid[q] && tru[k].valid[q])
        bias[q] += meas[k].x[q] - tru[k].x[q], s2 += (meas[k].x[q] - tru[k].x[q]).squaredNorm(),
            ++count[q];
    if (count[q] == 0) continue;
    bias[q] /= count[q];
    per[point_names()[q]] = {{"rms", std::sqrt(s2 / count[q])},
                             {"bias", {bias[q].x(), bias[q].y(), bias[q].z()}},
                             {"n", count[q]}};
    s_bias += count[q] * bias[q].squaredNorm();
    s_noise += s2 - count[q] * bias[q].squaredNorm();
    n_all += count[q];
  }
  double s_common = 0;
  int n_common = 0;
  for (size_t k = 0; k < meas.size(); ++k) {
    Eigen::Vector3d m = Eigen::Vector3d::Zero();
    int n = 0;
    for (int q = 0; q < kBeads; ++q)
      if (meas[k].valid[q] && tru[k].valid[q]) m += meas[k].x[q] - tru[k].x[q] - bias[q], ++n;
    if (n) s_common += n * (m / n).squaredNorm(), n_common += n;
  }
  nlohmann::json j;
  j["per_bead"] = per;
  if (n_all)
    j["decomposition"] = {{"bias_rms", std::sqrt(s_bias / n_all)},
                          {"noise_rms", std::sqrt(std::max(0.0, s_noise) / n_all)},
                          {"posture_common_rms", n_common ? std::sqrt(s_common / n_common) : 0.0}};
  return j;
}

}  // namespace

nlohmann::json point_errors(const std::vector<PointSet>& meas, const std::vector<PointSet>& tru,
                            const std::vector<std::string>& names) {
  nlohmann::json j;
  nlohmann::json e;
  const char* groups[3] = {"beads", "lips", "incisors"};
  for (int g = 0; g < 3; ++g) {
    int n = 0;
    const double v = rms_distance(meas, tru, PointGroup(g), &n);
    e[groups[g]] = n ? nlohmann::json(v) : nlohmann::json(nullptr);
  }
  j["errors_mm"] = e;
  // Per lip point and LT: RMS over the postures and the mean error vector (bias), to tell a
  // systematic model error from noise.
  nlohmann::json pp = nlohmann::json::object();
  for (int q = kFirstLip; q < kPoints; ++q) {
    Eigen::Vector3d bias = Eigen::Vector3d::Zero();
    double s2 = 0;
    int n = 0;
    for (size_t k = 0; k < meas.size(); ++k)
      if (meas[k].valid[q] && tru[k].valid[q])
        bias += meas[k].x[q] - tru[k].x[q], s2 += (meas[k].x[q] - tru[k].x[q]).squaredNorm(), ++n;
    if (n == 0) continue;
    bias /= n;
    pp[point_names()[q]] = {{"rms", std::sqrt(s2 / n)}, {"bias", {bias.x(), bias.y(), bias.z()}}};
  }
  j["errors_per_point_mm"] = pp;
  j["errors_per_bead_mm"] = bead_errors(meas, tru);
  if (j["errors_per_bead_mm"].contains("decomposition")) {
    const auto& dc = j["errors_per_bead_mm"]["decomposition"];
    std::printf("bead errors: per-bead bias %.3f mm RMS, noise %.3f, common to a posture %.3f\n",
                dc["bias_rms"].get<double>(), dc["noise_rms"].get<double>(),
                dc["posture_common_rms"].get<double>());
  }
  // Misnamed beads (farther than 2.5 mm from their matched truth bead, or matched to none) per
  // posture and in all.
  nlohmann::json mis = nlohmann::json::object();
  int misnamed = 0;
  for (size_t k = 0; k < meas.size(); ++k) {
    nlohmann::json which = nlohmann::json::array();
    for (int q = 0; q < kBeads; ++q)
      if (meas[k].valid[q] && (!tru[k].valid[q] || (meas[k].x[q] - tru[k].x[q]).norm() > 2.5))
        which.push_back(point_names()[q]);
    misnamed += int(which.size());
    if (!which.empty())
      mis[k < names.size() ? names[k] : std::to_string(k)] = {{"count", which.size()},
                                                              {"beads", which}};
  }
  j["misnamed"] = misnamed;
  j["misnamed_beads"] = {{"total", misnamed}, {"per_posture", mis}};
  std::printf("misnamed beads (> 2.5 mm from their matched truth bead): %d in %zu postures\n",
              misnamed, meas.size());
  // The bead RMS is dominated by a few misnamed beads: also the median and the RMS of the
  // others, with the number of misnamed (> 2 mm), to tell the error sources apart.
  std::vector<double> d;
  for (size_t k = 0; k < meas.size(); ++k)
    for (int p = 0; p < kBeads; ++p)
      if (meas[k].valid[p] && tru[k].valid[p]) d.push_back((meas[k].x[p] - tru[k].x[p]).norm());
  if (!d.empty()) {
    std::sort(d.begin(), d.end());
    double s2 = 0;
    int n = 0;
    for (double v : d)
      if (v <= 2.0) s2 += v * v, ++n;
    j["bead_error_detail"] = {{"median_mm", d[d.size() / 2]},
                              {"rms_within_2mm", n ? std::sqrt(s2 / n) : 0.0},
                              {"over_2mm", int(d.size()) - n},
                              {"measured", int(d.size())}};
    std::printf("beads: median %.3f mm, RMS of the %d within 2 mm %.3f mm, %d over 2 mm\n",
                d[d.size() / 2], n, n ? std::sqrt(s2 / n) : 0.0, int(d.size()) - n);
  }
  std::printf("measured vs truth (mm RMS): %s\n", e.dump().c_str());
  return j;
}

nlohmann::json rigid_agreement(const std::vector<bool>& ours, const std::vector<bool>& truth) {
  int agree = 0;
  nlohmann::json ours_only = nlohmann::json::array(), truth_only = nlohmann::json::array();
  for (int b = 0; b < kBeads; ++b) {
    const bool o = b < int(ours.size()) && ours[b], t = b < int(truth.size()) && truth[b];
    if (o == t)
      ++agree;
    else
      (o ? ours_only : truth_only).push_back(point_names()[b]);
  }
  std::printf(
      "rigid beads: %d of %d flags agree with the truth (rigid only here: %s; rigid only "
      "in the truth: %s)\n",
      agree, kBeads, ours_only.dump().c_str(), truth_only.dump().c_str());
  return {{"agree", agree}, {"ours_only", ours_only}, {"truth_only", truth_only}};
}

}  // namespace mother::model
