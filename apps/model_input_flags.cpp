#include "apps/model_input_flags.hpp"

#include "apps/command.hpp"

namespace mother::apps {

void add_model_input_flags(CLI::App* c, ModelInputFlags* f, const ModelInputHelp& h) {
  c->add_option(h.recording_name, f->recording, h.recording)->required();
  c->add_option("--model", f->model, h.model)->required();
  c->add_option("--rig", f->rig, "rig.yaml from `mother calibrate`")->required();
  c->add_option("--labels", f->labels, h.labels)->required();
  c->add_option("--points", f->points, h.points);
}

int ModelInputFlags::load(const std::string& cmd, int textures_needed, ModelInputs* out) const {
  base::Status s = model::FaceModel::load(model, &out->model);
  if (!s.ok()) return apps::fail(s.exit_code(), cmd, s.message);
  if (textures_needed > 0) {
    s = render::TextureSet::load(model, &out->textures);
    if (!s.ok()) return apps::fail(2, cmd, s.message);
    if (int(out->textures.textures.size()) < textures_needed)
      return apps::fail(2, cmd,
                        render::textures_dir(model) + ": has " +
                            std::to_string(out->textures.textures.size()) +
                            " textures, --textures " + std::to_string(textures_needed) + " asked");
  }
  s = calib::Rig::load(rig, &out->rig);
  if (!s.ok()) return apps::fail(2, cmd, s.message);
  s = model::load_labels(labels, &out->labels);
  if (!s.ok()) return apps::fail(s.exit_code(), cmd, s.message);
  if (!points.empty()) {
    s = render::load_frame_points(points, &out->points);
    if (!s.ok()) return apps::fail(2, cmd, s.message);
  }
  return 0;
}

}  // namespace mother::apps
