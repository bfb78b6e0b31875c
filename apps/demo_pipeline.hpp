// apps/demo_pipeline.hpp — the demo's processing chain on the bundled fixtures: calibrate the rig,
// measure the corpus, build the model and its textures, track the [apa ipi upu] recording, and
// summarise every step's report in one table.
//
//   apps::PipelineOptions p;  p.fixtures = "fixtures";  p.out_dir = "demo-out";
//   std::string table;
//   int rc = apps::run_pipeline(p, &table);   // 0 when every step succeeded
//
// Each step is this same program run as a child process (`/proc/self/exe <command> …`), exactly
// as a user would type it, so the demo exercises the real commands and a failing step cannot take
// the demo down with it; its output goes to the terminal and the command line is printed first.
// Pitfall: later steps need earlier outputs, so the chain stops at the first failed step.
#pragma once

#include <string>

namespace mother::apps {

struct PipelineOptions {
  std::string fixtures;  // directory holding calib.mkv, corpus.mkv, apa-ipi-upu.mkv, labels,
                         // target.yaml (and, for figures only, the simulator's truth JSONs)
  std::string out_dir;   // where rig.yaml, model.yaml, track.csv, plots and reports go
  bool truth = true;     // evaluation: add figures against truth JSONs found beside the fixtures
                         // (no output but the reports changes; false: none is opened)
};

// Runs the chain; fills `table` with the summary (also written to out_dir/summary.txt).
int run_pipeline(const PipelineOptions& o, std::string* table);

}  // namespace mother::apps
