// apps/measure_flags.hpp — the flag groups `mother measure` and `mother build-model` (recording
// input) share: the bead-measurement options, bound to one model::MeasureOptions, and the bead
// reference the recording is measured with (--calib-rec + --layout, or --head-beads).
//
//   add_bead_reference_flags(cmd, &args->ref, {.calib_rec = "...", ...});  // the help texts
//   add_measure_flags(cmd, &args->measure);   // --bead-diameter, --mirror-weight, ...
//   ...
//   model::HeadBeads ref;  std::string log;
//   if (int rc = args.ref.load("measure", rig, args.measure, &ref, &log)) return rc;
//
// Each command words the reference flags' help for its own input, so the texts are the
// caller's; names, order and meaning are the group's.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "calib/rig.hpp"
#include "model/measure.hpp"

namespace mother::apps {

void add_measure_flags(CLI::App* cmd, model::MeasureOptions* m);

// Help texts of the bead-reference flags, and the error when neither source is given.
struct BeadReferenceHelp {
  const char* calib_rec;
  const char* layout;
  const char* head_beads;
  const char* missing;  // printed as "mother <cmd>: <missing>", exit 2
};

struct BeadReferenceFlags {
  std::string calib_rec, layout, head_beads;
  std::string missing;  // BeadReferenceHelp::missing, set by add_bead_reference_flags

  // The reference: loaded from --head-beads, else measured in the calibration session
  // --calib-rec (with the target --layout, which it needs). Returns 0, or the exit code after
  // printing the error (2 for a missing flag or a bad layout). The calibration's log is
  // appended to *log.
  int load(const std::string& cmd, const calib::Rig& rig, const model::MeasureOptions& m,
           model::HeadBeads* ref, std::string* log) const;
};

// Adds --calib-rec, --layout and --head-beads (in that order).
void add_bead_reference_flags(CLI::App* cmd, BeadReferenceFlags* f, const BeadReferenceHelp& help);

}  // namespace mother::apps
