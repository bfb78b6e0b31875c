// `mother export MODEL.yaml --out head.glb [--params track.csv] [--no-parts] [--measured]`: the
// model as a glTF 2.0 binary (render/gltf_export.hpp): the neutral mesh — the avatar face (the
// symmetric face, beads and make-up cleaned from its texture, as `mother view` shows it), or
// with --measured the half face as measured — the six parameters as six morph
// targets named by model::parameter_names(), the neutral texture of <model>.textures/ (when
// `mother textures` made one; else a flat skin colour, said on stdout), the teeth and inner
// mouth; with --params, an animation of the morph weights and the head pose at the track's
// timestamps (seconds from its first row; rows whose status is "lost" are left out).
//
// The track CSV is `mother track`'s (speech/track.hpp reads it); the export also needs its
// timestamp_us and pose columns rx ry rz (deg, XYZ Euler of camera_from_head) tx ty tz (mm).
// Exit 2: a missing or bad model, textures or CSV (naming the file, and the line for a CSV),
// a CSV without those columns, --out not a .glb or in a directory that does not exist.
//
//   mother export model.yaml --out head.glb
//   mother export model.yaml --out apa.glb --params apa.track.csv
//   node scripts/gltf-validate.js apa.glb          # the Khronos validator: 0 errors, 0 warnings
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "apps/command.hpp"
#include "apps/out_path.hpp"
#include "model/face_model.hpp"
#include "render/gltf_export.hpp"
#include "render/texture.hpp"
#include "speech/track.hpp"

namespace {

using namespace mother;

struct Args {
  std::string model, out, params;
  bool no_parts = false;
  bool measured = false;
};

// The columns the animation needs beyond what speech::load_track_csv requires.
base::Status check_pose_columns(const std::string& path) {
  std::ifstream f(path);
  std::string line;
  if (!f || !std::getline(f, line))
    return base::Status::Error(base::Status::kBadInput, path + ": cannot read a CSV header");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  std::vector<std::string> cols;
  size_t start = 0;
  for (size_t i = 0; i <= line.size(); ++i)
    if (i == line.size() || line[i] == ',') {
      cols.push_back(line.substr(start, i - start));
      start = i + 1;
    }
  for (const char* need : {"timestamp_us", "rx", "ry", "rz", "tx", "ty", "tz"})
    if (std::find(cols.begin(), cols.end(), need) == cols.end())
      return base::Status::Error(base::Status::kBadInput,
                                 path + ": no column '" + need +
                                     "' (the animation needs the timestamps and the head pose of "
                                     "a `mother track` CSV)");
  return base::Status::Ok();
}

int run(const Args& a) {
  const std::string cmd = "export";
  if (base::Status s = apps::check_out_paths({{"--out", a.out}}); !s.ok())
    return apps::fail(s.exit_code(), cmd, s.message);
  if (std::filesystem::path(a.out).extension() != ".glb")
    return apps::fail(2, cmd, "--out " + a.out + ": must end in .glb (glTF binary)");
  model::FaceModel m;
  if (base::Status s = model::FaceModel::load(a.model, &m); !s.ok())
    return apps::fail(s.exit_code(), cmd, s.message);
  render::TextureSet set;
  const bool has_textures =
      std::filesystem::exists(render::textures_dir(a.model) + "/textures.yaml");
  if (has_textures) {
    if (base::Status s = render::TextureSet::load(a.model, &set); !s.ok())
      return apps::fail(s.exit_code(), cmd, s.message);
  } else {
    std::printf("no textures (%s): the face gets a flat skin colour\n",
                render::textures_dir(a.model).c_str());
  }

  std::vector<render::GltfKeyframe> keys;
  int lost = 0;
  if (!a.params.empty()) {
    if (base::Status s = check_pose_columns(a.params); !s.ok())
      return apps::fail(s.exit_code(), cmd, s.message);
    speech::Track track;
    if (base::Status s = speech::load_track_csv(a.params, &track); !s.ok())
      return apps::fail(s.exit_code(), cmd, s.message);
    for (const speech::TrackRow& r : track.rows) {
      if (r.lost()) {
        ++lost;
        continue;
      }
      render::GltfKeyframe k;
      k.time_s = double(r.timestamp_us) * 1e-6;
      k.params = r.params;
      const double d = M_PI / 180;
      const Eigen::Matrix3d R = (Eigen::AngleAxisd(r.rot_deg[0] * d, Eigen::Vector3d::UnitX()) *
                                 Eigen::AngleAxisd(r.rot_deg[1] * d, Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(r.rot_deg[2] * d, Eigen::Vector3d::UnitZ()))
                                    .toRotationMatrix();  // R = Rx·Ry·Rz, the tracker's convention
      k.camera_from_head.linear() = R;
      k.camera_from_head.translation() = Eigen::Vector3d(r.t_mm[0], r.t_mm[1], r.t_mm[2]);
      if (!keys.empty() && !(k.time_s > keys.back().time_s))
        return apps::fail(2, cmd,
                          a.params + ": sequence " + std::to_string(r.sequence) +
                              ": timestamp_us " + std::to_string(r.timestamp_us) +
                              " repeats the previous row's (keyframe times must increase)");
      keys.push_back(k);
    }
    if (keys.empty())
      return apps::fail(2, cmd, a.params + ": every row is lost: nothing to animate");
  }

  render::GltfExportOptions opt;
  opt.mouth_parts = !a.no_parts;
  opt.avatar_face = !a.measured;
  render::GltfExportReport rep;
  const base::Status s =
      render::export_glb(m, has_textures ? &set : nullptr, keys, opt, a.out, &rep);
  if (!s.ok()) return apps::fail(s.exit_code(), cmd, s.message);
  std::printf("wrote %s (%zu bytes): %s, %d vertices, %d face triangles", a.out.c_str(), rep.bytes,
              rep.avatar_face ? "the avatar face" : "the measured half face", rep.face_vertices,
              rep.face_triangles);
  if (rep.textured)
    std::printf(" (direct crop %d, mirror crop %d, unseen %d, left out %d)", rep.triangles_direct,
                rep.triangles_mirror, rep.triangles_unseen, rep.triangles_left_out);
  std::printf(", 6 morph targets\n");
  if (rep.textured)
    std::printf("texture: the neutral one (%s), its blending share at p = 0: %.3f\n",
                set.textures[0].posture.c_str(), rep.neutral_weight);
  if (opt.mouth_parts)
    std::printf("mouth parts: %d triangles; lower teeth linearised: max %.2f mm off at ±3\n",
                rep.part_triangles, rep.lower_teeth_linear_error_mm);
  if (rep.keyframes > 0)
    std::printf("animation: %d keyframes over %.3f s (%d lost rows left out)\n", rep.keyframes,
                rep.duration_s, lost);
  return 0;
}

void setup(CLI::App& root, apps::Runner* run_out) {
  auto* c =
      root.add_subcommand("export", "Write the model as glTF 2.0 (.glb), optionally animated");
  auto a = std::make_shared<Args>();
  c->add_option("model", a->model, "model.yaml")->required();
  c->add_option("--out", a->out, "Output .glb")->required();
  c->add_option("--params", a->params, "Track CSV (`mother track`): animate weights and head pose");
  c->add_flag("--no-parts", a->no_parts, "Leave out the teeth, tongue and inner mouth");
  c->add_flag("--measured", a->measured,
              "The half face as measured (beads and make-up in its texture), not the symmetric "
              "avatar face");
  *run_out = [a] { return run(*a); };
}
MOTHER_COMMAND(67, setup);

}  // namespace
