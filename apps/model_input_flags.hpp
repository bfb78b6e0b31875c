// apps/model_input_flags.hpp — the flag group `mother textures` and `mother resynth` share: a
// recording of the model's speaker (the positional), --model, --rig, --labels and --points; and
// the loading of what they name, with the exit codes those commands give.
//
//   apps::ModelInputFlags f;
//   apps::add_model_input_flags(cmd, &f, {.recording_name = "corpus", ...});  // the help texts
//   ...
//   apps::ModelInputs in;
//   if (int rc = f.load("textures", /*textures_needed=*/0, &in)) return rc;
//
// Each command words the help for its own use, so the texts (and the positional's name) are the
// caller's; flag names, order, required-ness and loading are the group's.
#pragma once

#include <CLI/CLI.hpp>
#include <map>
#include <string>

#include "calib/rig.hpp"
#include "model/face_model.hpp"
#include "model/points.hpp"
#include "render/inputs.hpp"
#include "render/texture.hpp"

namespace mother::apps {

// Help texts of the group's flags.
struct ModelInputHelp {
  const char* recording_name;  // the positional's name in the usage line
  const char* recording;
  const char* model;
  const char* labels;
  const char* points;
};

// What the flags name, loaded.
struct ModelInputs {
  model::FaceModel model;
  render::TextureSet textures;  // with textures_needed > 0 only
  calib::Rig rig;
  model::Labels labels;
  std::map<int, render::FramePoints> points;  // with --points only
};

struct ModelInputFlags {
  std::string recording, model, rig, labels, points;

  // Loads, in this order, the model; with textures_needed > 0 its textures (at least that many:
  // "--textures N asked" otherwise); the rig; the labels; the points when --points is given.
  // Returns 0, or the exit code after printing "mother <cmd>: ..." (2 for a bad rig, points or
  // textures; the loader's code for the model and the labels).
  int load(const std::string& cmd, int textures_needed, ModelInputs* out) const;
};

// Adds the positional recording and --model, --rig, --labels (all required), then --points.
void add_model_input_flags(CLI::App* cmd, ModelInputFlags* f, const ModelInputHelp& help);

}  // namespace mother::apps
