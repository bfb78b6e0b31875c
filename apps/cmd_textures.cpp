// `mother textures CORPUS.mkv --model model.yaml --rig rig.yaml --labels LABELS
//  (--points points.json | --truth corpus.truth.json) [--count 1|5] [--uv-from measured|model]`:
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
#include "model/face_model.hpp"
#include "render/blend.hpp"
#include "render/face_mesh.hpp"
#include "render/inputs.hpp"
#include "render/texture.hpp"

namespace {

using namespace mother;

struct Args {
  std::string corpus, model, rig, labels, points, truth;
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
  s = render::load_rig_any(a.rig, &rig);
  if (!s.ok()) return apps::fail(2, cmd, s.message);
  model::Labels labels;
  s = model::load_labels(a.labels, &labels);
  if (!s.ok()) return apps::fail(s.exit_code(), cmd, s.message);
  std::map<int, render::FramePoints> pts;
  s = render::load_frame_points(a.points, a.truth, &pts);
  if (!s.ok()) return apps::fail(2, cmd, s.message);
  if (int(m.postures.size()) < a.count)
    return apps::fail(2, cmd, a.model + ": fewer training postures than --count");
  // The model's postures name their frames; the labels must agree (same corpus).
  for (const model::PostureRecord& p : m.postures) {
    bool found = false;
    for (const model::Segment& seg : labels.segments)
      found = found || (seg.name == p.name && seg.central_frame() == p.frame);
    if (!found)
      return apps::fail(2, cmd,
                        a.labels + ": no segment '" + p.name + "' centred on frame " +
                            std::to_string(p.frame) + " (labels of another corpus?)");
  }
  const std::vector<int> picks = render::pick_extremes(m, a.count);
  std::vector<int> frames;
  for (int p : picks) frames.push_back(m.postures[size_t(p)].frame);
  std::vector<cv::Mat> bgr;
  s = render::read_frames(a.corpus, frames, &bgr);
  if (!s.ok()) return apps::fail(s.exit_code(), cmd, s.message);
  std::vector<render::CaptureFrame> cf;
  for (size_t i = 0; i < picks.size(); ++i) {
    auto it = pts.find(frames[i]);
    if (it == pts.end() || !it->second.camera_from_head)
      return apps::fail(2, cmd,
                        "frame " + std::to_string(frames[i]) + ": no points or head pose in " +
                            (a.points.empty() ? a.truth : a.points));
    render::CaptureFrame f;
    f.posture = picks[i];
    f.bgr = bgr[i];
    f.camera_from_head = *it->second.camera_from_head;
    // Texture coordinates from the measured points, or from the model's mesh at the
    // posture's parameters (then a texture reproduces its own frame exactly where the
    // synthesis draws the model, silhouettes included; the model's residual moves the texture
    // on the surface instead of moving the drawn surface off the image).
    f.points =
        a.uv_from == "model" ? m.points(m.postures[size_t(picks[i])].params) : it->second.points;
    cf.push_back(std::move(f));
  }
  const render::FaceMesh mesh = render::FaceMesh::from_model(m);
  render::TextureSet set;
  s = render::capture_textures(m, mesh, rig, cf, &set);
  if (!s.ok()) return apps::fail(s.exit_code(), cmd, s.message);
  const double err = render::fit_blending(m, mesh, &set);
  s = set.save(a.model);
  if (!s.ok()) return apps::fail(1, cmd, s.message);
  std::printf("%-4s %-10s %6s %10s %12s %12s\n", "tex", "posture", "frame", "k (1/mm)",
              "seen direct", "seen mirror");
  for (size_t i = 0; i < set.textures.size(); ++i) {
    const render::Texture& t = set.textures[i];
    int seen[2] = {0, 0};
    for (int v = 0; v < 2; ++v)
      for (uint8_t x : t.views[size_t(v)].triangle_seen) seen[v] += x;
    std::printf("%-4zu %-10s %6d %10.4f %8d/%zu %8d/%zu\n", i, t.posture.c_str(), t.frame, set.k[i],
                seen[0], mesh.triangles.size(), seen[1], mesh.triangles.size());
  }
  std::printf("blending criterion: %.3f mm mean over %zu training meshes\n", err,
              m.postures.size());
  std::printf(
      "part colours (BGR): teeth %.0f %.0f %.0f, gums %.0f %.0f %.0f, mouth %.0f %.0f %.0f\n",
      set.teeth_bgr[0], set.teeth_bgr[1], set.teeth_bgr[2], set.gums_bgr[0], set.gums_bgr[1],
      set.gums_bgr[2], set.mouth_bgr[0], set.mouth_bgr[1], set.mouth_bgr[2]);
  std::printf("wrote %s/\n", render::textures_dir(a.model).c_str());
  return 0;
}

void setup(CLI::App& root, apps::Runner* run_out) {
  auto* c = root.add_subcommand("textures", "Capture the model's textures from its corpus");
  auto a = std::make_shared<Args>();
  c->add_option("corpus", a->corpus, "Corpus recording (.mkv)")->required();
  c->add_option("--model", a->model, "model.yaml (textures go to <model>.textures/)")->required();
  c->add_option("--rig", a->rig, "rig.yaml, or a truth JSON (its true rig)")->required();
  c->add_option("--labels", a->labels, "The corpus labels YAML")->required();
  auto* p = c->add_option("--points", a->points, "points.json from `mother measure`");
  auto* t = c->add_option("--truth", a->truth, "Simulator truth JSON (points and poses)");
  p->excludes(t);
  c->add_option("--count", a->count, "Textures: 1 (neutral) or 5 (blended, default)");
  c->add_option("--uv-from", a->uv_from,
                "Texture coordinates from the 'measured' points (default) or the 'model' mesh "
                "of each posture")
      ->check(CLI::IsMember({"model", "measured"}));
  *run_out = [a] {
    if (a->points.empty() && a->truth.empty())
      return apps::fail(2, "textures", "give --points or --truth");
    return run(*a);
  };
}
MOTHER_COMMAND(64, setup);

}  // namespace
