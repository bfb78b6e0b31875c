#include "apps/texture_capture.hpp"

#include <cstdio>
#include <vector>

#include "apps/command.hpp"
#include "render/blend.hpp"
#include "render/face_mesh.hpp"
#include "render/texture.hpp"

namespace mother::apps {

int capture_textures_for(const std::string& cmd, const std::string& corpus,
                         const std::string& model_path, const model::FaceModel& m,
                         const calib::Rig& rig, const model::Labels& labels,
                         const std::map<int, render::FramePoints>& pts, int count,
                         const std::string& uv_from, const std::string& points_source) {
  if (int(m.postures.size()) < count)
    return apps::fail(2, cmd, model_path + ": fewer training postures than the textures wanted");
  // The model's postures name their frames; the labels must agree (same corpus).
  for (const model::PostureRecord& p : m.postures) {
    bool found = false;
    for (const model::Segment& seg : labels.segments)
      found = found || (seg.name == p.name && seg.central_frame() == p.frame);
    if (!found)
      return apps::fail(2, cmd,
                        std::string("labels") + ": no segment '" + p.name + "' centred on frame " +
                            std::to_string(p.frame) + " (labels of another corpus?)");
  }
  // Only postures whose frame has a head pose can give a texture (a frame the measurement could
  // not pose is missing from the points, not an error).
  std::vector<bool> usable;
  int n_usable = 0;
  for (const model::PostureRecord& p : m.postures) {
    auto it = pts.find(p.frame);
    usable.push_back(it != pts.end() && it->second.camera_from_head.has_value());
    n_usable += usable.back();
  }
  if (n_usable < count)
    return apps::fail(2, cmd,
                      points_source + ": only " + std::to_string(n_usable) + " of the " +
                          std::to_string(m.postures.size()) +
                          " training postures have a head pose, fewer than the " +
                          std::to_string(count) + " textures wanted");
  const std::vector<int> picks = render::pick_extremes(m, count, usable);
  std::vector<int> frames;
  for (int p : picks) frames.push_back(m.postures[size_t(p)].frame);
  std::vector<cv::Mat> bgr;
  base::Status s = render::read_frames(corpus, frames, &bgr);
  if (!s.ok()) return apps::fail(s.exit_code(), cmd, s.message);
  std::vector<render::CaptureFrame> cf;
  for (size_t i = 0; i < picks.size(); ++i) {
    auto it = pts.find(frames[i]);
    if (it == pts.end() || !it->second.camera_from_head)
      return apps::fail(
          2, cmd,
          "frame " + std::to_string(frames[i]) + ": no points or head pose in " + points_source);
    render::CaptureFrame f;
    f.posture = picks[i];
    f.bgr = bgr[i];
    f.camera_from_head = *it->second.camera_from_head;
    // Texture coordinates from the measured points, or from the model's mesh at the
    // posture's parameters (then a texture reproduces its own frame exactly where the
    // synthesis draws the model, silhouettes included; the model's residual moves the texture
    // on the surface instead of moving the drawn surface off the image).
    f.points =
        uv_from == "model" ? m.points(m.postures[size_t(picks[i])].params) : it->second.points;
    cf.push_back(std::move(f));
  }
  const render::FaceMesh mesh = render::FaceMesh::from_model(m);
  render::TextureSet set;
  s = render::capture_textures(m, mesh, rig, cf, &set);
  if (!s.ok()) return apps::fail(s.exit_code(), cmd, s.message);
  const double err = render::fit_blending(m, mesh, &set);
  s = set.save(model_path);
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
  std::printf("wrote %s/\n", render::textures_dir(model_path).c_str());
  return 0;
}

}  // namespace mother::apps
