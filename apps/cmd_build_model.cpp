// `mother build-model INPUT --labels LABELS --out model.yaml [--report model.json] [--truth T]`:
// the guided PCA over the training postures (model/). INPUT is a points file written by
// `mother measure`, a simulator truth JSON (its points_in_head: the truth-derived model), or a
// corpus recording (.mkv, measured here: needs --rig and a bead reference, see `measure`).
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "apps/command.hpp"
#include "apps/measure_flags.hpp"
#include "model/build.hpp"
#include "model/measure.hpp"

namespace {

using namespace mother;

struct Args {
  std::string input, rig, labels, out, report, truth, head_beads, calib_rec, layout, names_from;
  bool no_loo = false;
  model::MeasureOptions measure;  // bead detection (recording input)
};

bool is_truth_json(const std::string& path) {
  std::ifstream f(path);
  char buf[4096] = {};
  f.read(buf, sizeof buf - 1);
  const std::string head(buf);
  return head.find("\"rig\"") != std::string::npos ||
         head.find("\"articulator_names\"") != std::string::npos;
}

// Per bead: RMS over the postures, the mean error vector (bias, head frame) and the count;
// then the decomposition of all bead errors: the share explained by the beads' biases, the
// rest (noise), and the per-posture mean error (common to a posture's beads: a head pose error).
nlohmann::json bead_errors(const std::vector<model::PointSet>& meas,
                           const std::vector<model::PointSet>& tru) {
  nlohmann::json per = nlohmann::json::object();
  std::array<Eigen::Vector3d, model::kBeads> bias;
  std::array<int, model::kBeads> count{};
  double s_bias = 0, s_noise = 0;
  int n_all = 0;
  for (int q = 0; q < model::kBeads; ++q) {
    bias[q].setZero();
    double s2 = 0;
    for (size_t k = 0; k < meas.size(); ++k)
      if (meas[k].valid[q] && tru[k].valid[q])
        bias[q] += meas[k].x[q] - tru[k].x[q], s2 += (meas[k].x[q] - tru[k].x[q]).squaredNorm(),
            ++count[q];
    if (count[q] == 0) continue;
    bias[q] /= count[q];
    per[model::point_names()[q]] = {{"rms", std::sqrt(s2 / count[q])},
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
    for (int q = 0; q < model::kBeads; ++q)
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

int run(const Args& a) {
  const std::string cmd = "build-model";
  model::Labels labels;
  const bool have_labels = !a.labels.empty();
  if (have_labels) {
    capture::Status s = model::load_labels(a.labels, &labels);
    if (!s.ok()) return apps::fail(s.exit_code(), cmd, s.message);
  }
  model::PointsFile pf;
  std::string source;
  std::optional<model::PointSet> chart;  // fills points never measured (model/build.hpp)
  const bool mkv = a.input.size() > 4 && a.input.substr(a.input.size() - 4) == ".mkv";
  if (mkv) {
    if (a.rig.empty()) return apps::fail(2, cmd, "a recording needs --rig rig.yaml");
    if (!have_labels) return apps::fail(2, cmd, "a recording needs --labels LABELS");
    calib::Rig rig;
    // Development only: a simulator truth JSON's true rig stands in for a calibrated rig.yaml.
    const bool truth_rig = a.rig.size() > 5 && a.rig.substr(a.rig.size() - 5) == ".json";
    model::Truth rig_truth;
    capture::Status s =
        truth_rig ? model::load_truth(a.rig, &rig_truth) : calib::Rig::load(a.rig, &rig);
    if (!s.ok()) return apps::fail(2, cmd, s.message);
    if (truth_rig) rig = rig_truth.rig, rig_truth.frames.clear();
    model::HeadBeads ref;
    std::string log;
    if (!a.head_beads.empty()) {
      s = model::HeadBeads::load(a.head_beads, &ref);
    } else if (!a.calib_rec.empty()) {
      calib::TargetLayout layout;
      s = calib::TargetLayout::load(a.layout, &layout);
      if (!s.ok()) return apps::fail(2, cmd, s.message);
      model::Truth names;
      if (!a.names_from.empty()) {
        s = model::load_truth(a.names_from, &names);
        if (!s.ok()) return apps::fail(2, cmd, s.message);
      }
      s = model::head_beads_from_calibration(a.calib_rec, rig, layout, a.measure,
                                             a.names_from.empty() ? nullptr : &names, &ref, &log);
    } else {
      return apps::fail(2, cmd,
                        "a recording needs --head-beads FILE or --calib-rec REC --layout FILE");
    }
    if (!s.ok()) return apps::fail(s.exit_code(), cmd, s.message);
    if (ref.has_chart) chart = ref.chart;
    s = model::measure_recording(a.input, rig, ref, &labels, a.measure, "", &pf, &log);
    if (!s.ok()) return apps::fail(s.exit_code(), cmd, s.message);
    std::cerr << log;
    source = "measured";
  } else if (is_truth_json(a.input)) {
    model::Truth t;
    capture::Status s = model::load_truth(a.input, &t);
    if (!s.ok()) return apps::fail(s.exit_code(), cmd, s.message);
    pf.rigid = t.rigid;
    for (const model::TruthFrame& f : t.frames)
      pf.frames.push_back({f.index, "", f.points, f.camera_from_head});
    source = "truth";
  } else {
    capture::Status s = model::load_points(a.input, &pf);
    if (!s.ok()) return apps::fail(s.exit_code(), cmd, s.message);
    source = "points";
    // The same chart as a recording's (the first posture of --names-from): it fills the points
    // `mother measure` never measured, as build-model on the recording itself does.
    if (!a.names_from.empty()) {
      model::Truth names;
      s = model::load_truth(a.names_from, &names);
      if (!s.ok()) return apps::fail(2, cmd, s.message);
      if (names.frames.empty()) return apps::fail(2, cmd, a.names_from + ": no frames");
      chart = names.frames[0].points;
    }
  }
  std::vector<model::Posture> postures;
  std::string why;
  if (!model::select_postures(pf, have_labels ? &labels : nullptr, &postures, &why))
    return apps::fail(2, cmd, a.input + ": " + why);
  // Measured points against the simulator's truth first: the figure is wanted even when the
  // points cannot make a model (e.g. a point group not measured at all).
  nlohmann::json j;
  if (!a.truth.empty()) {
    model::Truth t;
    capture::Status s = model::load_truth(a.truth, &t);
    if (!s.ok()) return apps::fail(s.exit_code(), cmd, s.message);
    std::vector<model::PointSet> meas, tru;
    for (const auto& p : postures) {
      const model::TruthFrame* f = t.frame(p.frame);
      if (!f) return apps::fail(2, cmd, a.truth + ": no frame " + std::to_string(p.frame));
      meas.push_back(p.points);
      tru.push_back(f->points);
    }
    nlohmann::json e;
    const char* names[3] = {"beads", "lips", "incisors"};
    for (int g = 0; g < 3; ++g) {
      int n = 0;
      const double v = model::rms_distance(meas, tru, model::PointGroup(g), &n);
      e[names[g]] = n ? nlohmann::json(v) : nlohmann::json(nullptr);
    }
    j["errors_mm"] = e;
    // Per lip point and LT: RMS over the postures and the mean error vector (bias), to tell a
    // systematic model error from noise.
    nlohmann::json pp = nlohmann::json::object();
    for (int q = model::kFirstLip; q < model::kPoints; ++q) {
      Eigen::Vector3d bias = Eigen::Vector3d::Zero();
      double s2 = 0;
      int n = 0;
      for (size_t k = 0; k < meas.size(); ++k)
        if (meas[k].valid[q] && tru[k].valid[q])
          bias += meas[k].x[q] - tru[k].x[q], s2 += (meas[k].x[q] - tru[k].x[q]).squaredNorm(), ++n;
      if (n == 0) continue;
      bias /= n;
      pp[model::point_names()[q]] = {{"rms", std::sqrt(s2 / n)},
                                     {"bias", {bias.x(), bias.y(), bias.z()}}};
    }
    j["errors_per_point_mm"] = pp;
    j["errors_per_bead_mm"] = bead_errors(meas, tru);
    if (j["errors_per_bead_mm"].contains("decomposition")) {
      const auto& dc = j["errors_per_bead_mm"]["decomposition"];
      std::printf("bead errors: per-bead bias %.3f mm RMS, noise %.3f, common to a posture %.3f\n",
                  dc["bias_rms"].get<double>(), dc["noise_rms"].get<double>(),
                  dc["posture_common_rms"].get<double>());
    }
    // Misnamed beads (farther than 2.5 mm from their truth) per posture and in all.
    nlohmann::json mis = nlohmann::json::object();
    int misnamed = 0;
    for (size_t k = 0; k < meas.size(); ++k) {
      const int n = model::count_misnamed(meas[k], tru[k]);
      misnamed += n;
      if (n == 0) continue;
      nlohmann::json which = nlohmann::json::array();
      for (int q = 0; q < model::kBeads; ++q)
        if (meas[k].valid[q] && tru[k].valid[q] && (meas[k].x[q] - tru[k].x[q]).norm() > 2.5)
          which.push_back(model::point_names()[q]);
      mis[postures[k].name] = {{"count", n}, {"beads", which}};
    }
    j["misnamed_beads"] = {{"total", misnamed}, {"per_posture", mis}};
    std::printf("misnamed beads (> 2.5 mm from truth): %d in %zu postures\n", misnamed,
                meas.size());
    // The bead RMS is dominated by a few misnamed beads: also the median and the RMS of the
    // others, with the number of misnamed (> 2 mm), to tell the error sources apart.
    std::vector<double> d;
    for (size_t k = 0; k < meas.size(); ++k)
      for (int p = 0; p < model::kBeads; ++p)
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
  }
  if (j.contains("errors_mm"))
    std::printf("measured vs truth (mm RMS): %s\n", j["errors_mm"].dump().c_str());
  model::BuildOptions opt;
  opt.leave_one_out = !a.no_loo;
  model::FaceModel m;
  model::BuildReport r;
  if (!model::build_model(postures, pf.rigid, opt, &m, &r, &why, chart ? &*chart : nullptr)) {
    if (!a.report.empty() && j.contains("errors_mm")) {
      j["source"] = source, j["postures"] = int(postures.size()), j["error"] = why;
      std::ofstream o(a.report);
      o << j.dump(2) << "\n";
    }
    return apps::fail(2, cmd, a.input + ": " + why);
  }
  capture::Status s = m.save(a.out);
  if (!s.ok()) return apps::fail(1, cmd, s.message);

  j["source"] = source;
  j["postures"] = int(postures.size());
  j["parameter_names"] = model::parameter_names();
  j["variance"] = {{"steps", r.variance},
                   {"total", r.variance_total},
                   {"imputed_values", r.imputed_values},
                   {"em_iterations", r.em_iterations}};
  nlohmann::json lc = nlohmann::json::array();
  for (const auto& c : r.loadings)
    lc.push_back({{"name", c.name}, {"ok", c.ok}, {"detail", c.detail}});
  j["loadings"] = lc;
  j["lip_rank"] = r.lip_rank;
  j["imputed_from_chart"] = r.imputed_from_chart;
  for (const std::string& n : r.imputed_from_chart)
    std::fprintf(stderr, "warning: %s measured in no posture: set to the chart's position\n",
                 n.c_str());
  if (r.loo_rmse_mm >= 0) {
    j["loo_rmse_mm"] = r.loo_rmse_mm;
    nlohmann::json per = nlohmann::json::object();
    for (size_t i = 0; i < postures.size(); ++i) per[postures[i].name] = r.loo_per_posture_mm[i];
    j["loo_per_posture_mm"] = per;
  }
  j["jaw"] = {{"condyle_in_head",
               {m.jaw.condyle_in_head.x(), m.jaw.condyle_in_head.y(), m.jaw.condyle_in_head.z()}},
              {"rms_mm", m.jaw.rms_mm}};
  int counts[3] = {0, 0, 0};
  for (const auto& p : postures)
    for (int g = 0; g < 3; ++g) counts[g] += p.points.count_valid(model::PointGroup(g));
  j["measured_points"] = {{"beads", counts[0]}, {"lips", counts[1]}, {"incisors", counts[2]}};
  std::printf("%-16s %8s\n", "parameter", "variance");
  for (int k = 0; k < model::kParams; ++k)
    std::printf("%-16s %7.1f %%%s\n", model::parameter_names()[k].c_str(), 100 * r.variance[k],
                r.loadings[k].ok ? "" : "   (loadings do not match the label)");
  std::printf("%-16s %7.1f %%\n", "total", 100 * r.variance_total);
  if (r.loo_rmse_mm >= 0) std::printf("leave-one-out reconstruction: %.3f mm RMS\n", r.loo_rmse_mm);
  if (!a.report.empty()) {
    std::ofstream o(a.report);
    o << j.dump(2) << "\n";
    if (!o) return apps::fail(1, cmd, a.report + ": cannot write");
  }
  return 0;
}

void setup(CLI::App& root, apps::Runner* run_out) {
  auto* c =
      root.add_subcommand("build-model", "Build the 6-parameter articulatory model (guided PCA)");
  auto a = std::make_shared<Args>();
  c->add_option("input", a->input,
                "points.json, a simulator truth JSON, or a corpus recording (.mkv)")
      ->required();
  c->add_option("--labels", a->labels, "Labels YAML: the postures' central frames");
  c->add_option("--out", a->out, "Model file to write (model.yaml)")->required();
  c->add_option("--report", a->report, "Report JSON (variance, loadings, leave-one-out, errors)");
  c->add_option("--truth", a->truth, "Truth JSON: adds errors_mm of the points against it");
  c->add_option("--rig", a->rig, "rig.yaml (recording input)");
  c->add_option("--head-beads", a->head_beads,
                "Bead reference in the head frame (recording input)");
  c->add_option("--calib-rec", a->calib_rec,
                "Calibration recording: bead reference (recording input)");
  c->add_option("--layout", a->layout, "Target layout YAML (with --calib-rec)");
  c->add_option("--names-from", a->names_from,
                "Truth JSON whose first posture names the beads and is the chart: generic lip "
                "shape, chin beads for LT, fill for points never measured");
  c->add_flag("--no-loo", a->no_loo, "Skip the leave-one-out figure");
  mother::apps::add_measure_flags(c, &a->measure);  // recording input
  *run_out = [a] { return run(*a); };
}
MOTHER_COMMAND(62, setup);

}  // namespace
