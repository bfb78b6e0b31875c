// `mother textures CORPUS.mkv --model model.yaml --rig rig.yaml --labels LABELS
//  [--points points.json] [--count 1|5] [--uv-from measured|model]`:
// captures the textures the synthesis morphs and blends (paper §3): picks `count` extreme
// training postures by farthest-point selection (starting from the one nearest the mean),
// captures each one's frame in both views keyed to the mesh, fits the blending sharpness kᵢ by
// the paper's criterion and writes <model>.textures/ next to the model. Prints the picks and
// the kᵢ. (On the corpus fixture, uv from the model or the measured points give the same
// resynthesis error within 0.02 grey levels: the model's residual is well under a pixel.)
#include <cstdio>
#include <map>
#include <memory>

#include "apps/command.hpp"
#include "apps/texture_capture.hpp"
#include "model/face_model.hpp"
#include "render/blend.hpp"
#include "render/face_mesh.hpp"
#include "render/inputs.hpp"
#include "render/texture.hpp"

namespace {

using namespace mother;

struct Args {
  std::string corpus, model, rig, labels, points;
  int count = 5;
  std::string uv_from = "measured";
};

int run(const Args& a) {
  const std::string cmd = "textures";
  if (a.count != 1 && a.count != 5) return apps::fail(2, cmd, "--count must be 1 or 5");
  model::FaceModel m;
  capture::Status s = model::FaceModel::load(a.model, &m);
  if (!s.ok()) return apps::fail(s.exit_code(), cmd, s.message);
  calib::Rig rig;
  s = calib::Rig::load(a.rig, &rig);
  if (!s.ok()) return apps::fail(2, cmd, s.message);
  model::Labels labels;
  s = model::load_labels(a.labels, &labels);
  if (!s.ok()) return apps::fail(s.exit_code(), cmd, s.message);
  std::map<int, render::FramePoints> pts;
  s = render::load_frame_points(a.points, &pts);
  if (!s.ok()) return apps::fail(2, cmd, s.message);
  return apps::capture_textures_for(cmd, a.corpus, a.model, m, rig, labels, pts, a.count, a.uv_from,
                                    a.points);
}

void setup(CLI::App& root, apps::Runner* run_out) {
  auto* c = root.add_subcommand("textures", "Capture the model's textures from its corpus");
  auto a = std::make_shared<Args>();
  c->add_option("corpus", a->corpus, "Corpus recording (.mkv)")->required();
  c->add_option("--model", a->model, "model.yaml (textures go to <model>.textures/)")->required();
  c->add_option("--rig", a->rig, "rig.yaml from `mother calibrate`")->required();
  c->add_option("--labels", a->labels, "The corpus labels YAML")->required();
  c->add_option("--points", a->points,
                "Measured points: the model's own (<model>.points.json, the default) or a "
                "points.json from `mother measure`");
  c->add_option("--count", a->count, "Textures: 1 (neutral) or 5 (blended, default)");
  c->add_option("--uv-from", a->uv_from,
                "Texture coordinates from the 'measured' points (default) or the 'model' mesh "
                "of each posture")
      ->check(CLI::IsMember({"model", "measured"}));
  *run_out = [a] {
    if (a->points.empty()) a->points = model::points_path_of(a->model);
    return run(*a);
  };
}
MOTHER_COMMAND(64, setup);

}  // namespace
