// `mother textures CORPUS.mkv --model model.yaml --rig rig.yaml --labels LABELS
//  [--points points.json] [--count 1|5] [--uv-from measured|model]`:
// captures the textures the synthesis morphs and blends (paper §3): picks `count` extreme
// training postures by farthest-point selection (starting from the one nearest the mean),
// captures each one's frame in both views keyed to the mesh, fits the blending sharpness kᵢ by
// the paper's criterion and writes <model>.textures/ next to the model. Prints the picks and
// the kᵢ. (On the corpus fixture, uv from the model or the measured points give the same
// resynthesis error within 0.02 grey levels: the model's residual is well under a pixel.)
#include <memory>

#include "apps/command.hpp"
#include "apps/model_input_flags.hpp"
#include "apps/texture_capture.hpp"

namespace {

using namespace mother;

struct Args {
  apps::ModelInputFlags in;  // the corpus, --model, --rig, --labels, --points
  int count = 5;
  std::string uv_from = "measured";
};

int run(const Args& a) {
  const std::string cmd = "textures";
  if (a.count != 1 && a.count != 5) return apps::fail(2, cmd, "--count must be 1 or 5");
  apps::ModelInputs in;
  if (int rc = a.in.load(cmd, 0, &in)) return rc;
  return apps::capture_textures_for(cmd, a.in.recording, a.in.model, in.model, in.rig, in.labels,
                                    in.points, a.count, a.uv_from, a.in.points);
}

void setup(CLI::App& root, apps::Runner* run_out) {
  auto* c = root.add_subcommand("textures", "Capture the model's textures from its corpus");
  auto a = std::make_shared<Args>();
  apps::add_model_input_flags(c, &a->in,
                              {.recording_name = "corpus",
                               .recording = "Corpus recording (.mkv)",
                               .model = "model.yaml (textures go to <model>.textures/)",
                               .labels = "The corpus labels YAML",
                               .points = "Measured points: the model's own (<model>.points.json, "
                                         "the default) or a points.json from `mother measure`"});
  c->add_option("--count", a->count, "Textures: 1 (neutral) or 5 (blended, default)");
  c->add_option("--uv-from", a->uv_from,
                "Texture coordinates from the 'measured' points (default) or the 'model' mesh "
                "of each posture")
      ->check(CLI::IsMember({"model", "measured"}));
  *run_out = [a] {
    if (a->in.points.empty()) a->in.points = model::points_path_of(a->in.model);
    return run(*a);
  };
}
MOTHER_COMMAND(64, setup);

}  // namespace
