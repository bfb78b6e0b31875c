// apps/measure_flags.hpp — the bead-measurement flags `mother measure` and `mother build-model`
// (recording input) share, bound to one model::MeasureOptions.
//
//   add_measure_flags(cmd, &args->measure);   // --bead-diameter, --mirror-weight, ...
#pragma once

#include <CLI/CLI.hpp>

#include "model/measure.hpp"

namespace mother::apps {

void add_measure_flags(CLI::App* cmd, model::MeasureOptions* m);

}  // namespace mother::apps
