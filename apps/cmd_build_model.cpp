// `mother build-model CORPUS.mkv --rig rig.yaml --labels LABELS --calib-rec CALIB.mkv --layout
//  LAYOUT --out model.yaml [--report model.json] [--truth CORPUS.truth.json]`: the guided PCA
// over the training postures (model/), from the camera alone. The corpus is measured here (the
// bead reference from the calibration session, model/measure.hpp); beside model.yaml it writes
// model.points.json (the measured points), model.beads.json (the reference measured with: names,
// rigid beads, lip and jaw charts) and model.textures/. INPUT may also be a points.json from
// `mother measure`. --truth is evaluation only: it adds figures to the report.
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
#include "apps/eval_build_model.hpp"
#include "apps/measure_flags.hpp"
#include "apps/out_path.hpp"
#include "apps/texture_capture.hpp"
#include "model/build.hpp"
#include "model/measure.hpp"
#include "render/inputs.hpp"

namespace {

using namespace mother;

struct Args {
  std::string input, rig, labels, out, report, truth;
  bool no_loo = false;
  double misname_mm = model::BuildOptions{}.misname_mm;
  int textures = 5;               // recording input: textures captured beside the model (0 = none)
  apps::BeadReferenceFlags ref;   // recording input: --calib-rec + --layout, or --head-beads
  model::MeasureOptions measure;  // bead detection (recording input)
};

int run(const Args& a) {
  const std::string cmd = "build-model";
  if (const ::mother::base::Status out_ok =
          ::mother::apps::check_out_paths({{"--out", a.out}, {"--report", a.report}});
      !out_ok.ok())
    return ::mother::apps::fail(out_ok.exit_code(), cmd, out_ok.message);
  model::Labels labels;
  const bool have_labels = !a.labels.empty();
  if (have_labels) {
    base::Status s = model::load_labels(a.labels, &labels);
    if (!s.ok()) return apps::fail(s.exit_code(), cmd, s.message);
  }
  model::PointsFile pf;
  std::string source;
  std::optional<model::PointSet> ref_chart;  // fills points never measured (model/build.hpp)
  calib::Rig rig;
  model::HeadBeads used;  // the reference as measured: written beside the model
  const bool mkv = a.input.size() > 4 && a.input.substr(a.input.size() - 4) == ".mkv";
  if (mkv) {
    if (a.rig.empty()) return apps::fail(2, cmd, "a recording needs --rig rig.yaml");
    if (!have_labels) return apps::fail(2, cmd, "a recording needs --labels LABELS");
    base::Status s = calib::Rig::load(a.rig, &rig);
    if (!s.ok()) return apps::fail(2, cmd, s.message);
    model::HeadBeads ref;
    std::string log;
    if (int rc = a.ref.load(cmd, rig, a.measure, &ref, &log)) return rc;
    s = model::measure_recording(a.input, rig, ref, &labels, a.measure, "", &pf, &log, {}, {},
                                 &used);
    std::cerr << log;
    if (!s.ok()) return apps::fail(s.exit_code(), cmd, s.message);
    if (used.has_chart) ref_chart = used.chart;
    source = "measured";
  } else {
    base::Status s = model::load_points(a.input, &pf);
    if (!s.ok()) return apps::fail(s.exit_code(), cmd, s.message);
    source = "points";
  }
  std::vector<model::Posture> postures;
  std::string why;
  if (!model::select_postures(pf, have_labels ? &labels : nullptr, &postures, &why))
    return apps::fail(2, cmd, a.input + ": " + why);
  // Evaluation only: the measured points against the simulator's truth, first (the figure is
  // wanted even when the points cannot make a model, e.g. a point group not measured at all).
  nlohmann::json j;
  if (!a.truth.empty()) {
    std::string err;
    if (!apps::eval_build_model(a.truth, postures, pf.rigid, &j, &err))
      return apps::fail(2, cmd, err);
  }
  model::BuildOptions opt;
  opt.leave_one_out = !a.no_loo;
  opt.misname_mm = a.misname_mm;
  if (!opt.check(&why)) return apps::fail(2, cmd, why);
  // A posture whose frame got no head pose has no beads: left out (a few), named.
  const std::vector<std::string> dropped = model::drop_thin_postures(&postures, opt);
  for (const std::string& d : dropped)
    std::fprintf(stderr, "warning: posture %s left out: too few beads measured (no head pose?)\n",
                 d.c_str());
  j["dropped_postures"] = dropped;
  model::FaceModel m;
  model::BuildReport r;
  if (!model::build_model(postures, pf.rigid, opt, &m, &r, &why,
                          ref_chart ? &*ref_chart : nullptr)) {
    if (!a.report.empty() && j.contains("errors_mm")) {
      j["source"] = source, j["postures"] = int(postures.size()), j["error"] = why;
      std::ofstream o(a.report);
      o << j.dump(2) << "\n";
    }
    return apps::fail(2, cmd, a.input + ": " + why);
  }
  base::Status s = m.save(a.out);
  if (!s.ok()) return apps::fail(1, cmd, s.message);
  if (mkv) {
    // Everything `track`, `view`, `resynth` and `say` need, beside the model: its measured
    // points, the bead reference they were measured with, and the textures at those points.
    s = model::save_points(model::points_path_of(a.out), pf);
    if (s.ok()) s = used.save(model::beads_path_of(a.out));
    if (!s.ok()) return apps::fail(1, cmd, s.message);
    if (a.textures > 0) {
      const int rc =
          apps::capture_textures_for(cmd, a.input, a.out, m, rig, labels, render::frame_points(pf),
                                     a.textures, "measured", model::points_path_of(a.out));
      if (rc != 0) return rc;
    }
  }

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
  j["imputed_from_neighbours"] = r.imputed_from_neighbours;
  j["unused_beads"] = r.unused_beads;
  nlohmann::json md = nlohmann::json::array();
  for (const auto& d : r.misname_drops) {
    md.push_back({{"bead", d.bead}, {"posture", d.posture}, {"off_mm", d.off_mm}});
    std::fprintf(stderr,
                 "warning: %s left out of posture %s: %.1f mm from where the posture's other "
                 "points put it (a misname?)\n",
                 d.bead.c_str(), d.posture.c_str(), d.off_mm);
  }
  j["misname_drops"] = md;
  if (!a.truth.empty() && !r.misname_drops.empty()) {
    // Evaluation only: the figures again over the points the model was built from; the
    // measured points' own misnames stay in misnamed_measured.
    const nlohmann::json before = j["misnamed"];
    for (const auto& d : r.misname_drops)
      for (model::Posture& p : postures)
        if (p.name == d.posture) p.points.valid[size_t(model::point_index(d.bead))] = false;
    std::string err;
    if (!apps::eval_build_model(a.truth, postures, pf.rigid, &j, &err))
      return apps::fail(2, cmd, err);
    j["misnamed_measured"] = before;
  }
  if (!r.unused_beads.empty()) {
    std::string u;
    for (const std::string& n : r.unused_beads) u += " " + n;
    std::fprintf(stderr, "bead names measured in no posture, not in the model:%s\n", u.c_str());
  }
  for (const std::string& n : r.imputed_from_chart) {
    const bool moved = std::find(r.imputed_from_neighbours.begin(), r.imputed_from_neighbours.end(),
                                 n) != r.imputed_from_neighbours.end();
    std::fprintf(stderr, "warning: %s measured in no posture: %s\n", n.c_str(),
                 moved ? "moved with its nearest measured beads from the chart's position"
                       : "set to the chart's position");
  }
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
  c->add_option("input", a->input, "A corpus recording (.mkv), or a points.json")->required();
  c->add_option("--labels", a->labels, "Labels YAML: the postures' central frames");
  c->add_option("--out", a->out, "Model file to write (model.yaml)")->required();
  c->add_option("--report", a->report, "Report JSON (variance, loadings, leave-one-out, errors)");
  c->add_option("--truth", a->truth,
                "Evaluation only: the simulator's truth JSON of the corpus; adds the points' "
                "errors, misnamed beads and rigid flags against it to the report");
  c->add_option("--rig", a->rig, "rig.yaml (recording input)");
  apps::add_bead_reference_flags(
      c, &a->ref,
      {.calib_rec = "Calibration recording: bead reference (recording input)",
       .layout = "Target layout YAML (with --calib-rec)",
       .head_beads = "Bead reference in the head frame (recording input)",
       .missing = "a recording needs --calib-rec REC --layout FILE (or --head-beads FILE)"});
  c->add_flag("--no-loo", a->no_loo, "Skip the leave-one-out figure");
  c->add_option("--misname-mm", a->misname_mm,
                "A bead this far (mm) from where its posture's other points put it is left out "
                "of that posture (a misname); 0 = keep every bead")
      ->check(CLI::Range(0.0, 50.0));
  c->add_option("--textures", a->textures,
                "Recording input: textures captured into <model>.textures/: 5 (blended, the "
                "default), 1, or 0 (none)")
      ->check(CLI::IsMember({0, 1, 5}));
  apps::add_measure_flags(c, &a->measure);  // recording input
  *run_out = [a] { return run(*a); };
}
MOTHER_COMMAND(62, setup);

}  // namespace
