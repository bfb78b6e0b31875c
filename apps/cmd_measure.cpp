// `mother measure REC.mkv --rig rig.yaml [--labels L] (--calib-rec C.mkv --layout T.yaml |
//  --head-beads F) --out points.json [--draw DIR] [--write-head-beads F]`: the beads of every
// (labelled) frame in both views, labelled, in the head frame, with the head pose (model/).
#include <cstdio>
#include <iostream>
#include <memory>

#include "apps/command.hpp"
#include "apps/eval_build_model.hpp"
#include "apps/measure_flags.hpp"
#include "apps/out_path.hpp"
#include "model/measure.hpp"

namespace {

using namespace mother;

struct Args {
  std::string rec, rig, labels, out, draw, write_head_beads, truth;
  apps::BeadReferenceFlags ref;   // --calib-rec + --layout, or --head-beads
  model::MeasureOptions measure;  // bead detection, matching and triangulation
};

int run(const Args& a) {
  const std::string cmd = "measure";
  if (const ::mother::base::Status out_ok =
          ::mother::apps::check_out_paths({{"--out", a.out}, {"--draw", a.draw}});
      !out_ok.ok())
    return ::mother::apps::fail(out_ok.exit_code(), cmd, out_ok.message);
  calib::Rig rig;
  base::Status s = calib::Rig::load(a.rig, &rig);
  if (!s.ok()) return apps::fail(2, cmd, s.message);
  model::Labels labels;
  if (!a.labels.empty()) {
    s = model::load_labels(a.labels, &labels);
    if (!s.ok()) return apps::fail(s.exit_code(), cmd, s.message);
  }
  model::HeadBeads ref;
  std::string log;
  if (int rc = a.ref.load(cmd, rig, a.measure, &ref, &log)) return rc;
  if (!a.write_head_beads.empty()) {
    s = ref.save(a.write_head_beads);
    if (!s.ok()) return apps::fail(1, cmd, s.message);
  }
  model::PointsFile pf;
  s = model::measure_recording(a.rec, rig, ref, a.labels.empty() ? nullptr : &labels, a.measure,
                               a.draw, &pf, &log);
  if (!s.ok()) return apps::fail(s.exit_code(), cmd, s.message);
  std::cerr << log;
  s = model::save_points(a.out, pf);
  if (!s.ok()) return apps::fail(1, cmd, s.message);
  if (!a.truth.empty()) {  // evaluation only: the measured points against the simulator's truth
    std::string err;
    if (!apps::eval_measure(a.truth, pf, &err)) return apps::fail(2, cmd, err);
  }
  return 0;
}

void setup(CLI::App& root, apps::Runner* run_out) {
  auto* c = root.add_subcommand("measure", "Measure the beads of training frames (head frame)");
  auto a = std::make_shared<Args>();
  c->add_option("recording", a->rec, "Corpus recording (.mkv)")->required();
  c->add_option("--rig", a->rig, "rig.yaml from `mother calibrate`")->required();
  c->add_option("--labels", a->labels, "Labels YAML: measure only the labelled segments");
  c->add_option("--out", a->out, "points.json to write")->required();
  c->add_option("--draw", a->draw, "Directory for overlay PNGs");
  apps::add_bead_reference_flags(
      c, &a->ref,
      {.calib_rec = "Calibration recording (speaker biting the target)",
       .layout = "Target layout YAML (with --calib-rec)",
       .head_beads = "Bead reference file (instead of --calib-rec)",
       .missing = "give --calib-rec REC --layout FILE or --head-beads FILE (bead reference)"});
  c->add_option("--write-head-beads", a->write_head_beads, "Save the bead reference found");
  c->add_option("--truth", a->truth,
                "Evaluation only: the simulator's truth JSON; prints the measured points' errors "
                "(our bead names matched to the truth's) and misnamed beads");
  apps::add_measure_flags(c, &a->measure);
  *run_out = [a] { return run(*a); };
}
MOTHER_COMMAND(61, setup);

}  // namespace
