// `mother model show model.yaml [--out DIR] [--k 3]`: prints the variance table of a model and
// draws, like the paper's Figure 1, the mesh at −k and +k of each parameter in a front and a
// profile orthographic view (DIR/param_<name>.png, DIR/figure1.png). When the model has
// textures (<model>.textures/, `mother textures`), also the textured synthesis at −k and +k of
// each parameter in both views, at the neutral texture's head pose (DIR/textured_<name>.png,
// DIR/textured.png).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "apps/command.hpp"
#include "apps/out_path.hpp"
#include "model/draw.hpp"
#include "model/face_model.hpp"
#include "render/face_mesh.hpp"
#include "render/synth.hpp"
#include "render/texture.hpp"

namespace {

using namespace mother;

struct Args {
  std::string model, out;
  double k = 3;
  int size = 320;
};

// A view's synthesis cropped to `box` and letterboxed into a size × size panel.
cv::Mat panel(const render::ViewSynthesis& v, const cv::Rect& box, int size) {
  cv::Mat out(size, size, CV_8UC3, cv::Scalar::all(0));
  if (box.area() <= 0) return out;
  const double s = double(size) / std::max(box.width, box.height);
  cv::Mat r;
  cv::resize(v.bgr(box), r,
             cv::Size(std::max(1, int(box.width * s)), std::max(1, int(box.height * s))), 0, 0,
             cv::INTER_AREA);
  r.copyTo(out(cv::Rect((size - r.cols) / 2, (size - r.rows) / 2, r.cols, r.rows)));
  return out;
}

// Textured extremes of each parameter: [direct −k | direct +k | mirror −k | mirror +k].
int textured(const Args& a, const model::FaceModel& m) {
  const std::string cmd = "model show";
  render::TextureSet set;
  base::Status s = render::TextureSet::load(a.model, &set);
  if (!s.ok() || !set.has_rig) {
    std::printf("no textures (%s): textured pictures skipped\n",
                render::textures_dir(a.model).c_str());
    return 0;
  }
  const render::FaceMesh mesh = render::FaceMesh::from_model(m);
  render::SynthOptions opt;
  opt.textures = set.textures.size() >= 5 ? 5 : 1;
  render::Synthesizer synth(m, mesh, set, set.rig, opt);
  const Eigen::Isometry3d pose(set.textures[0].camera_from_head);
  std::vector<cv::Mat> rows;
  for (int k = 0; k < model::kParams; ++k) {
    render::Synthesis lo, hi;
    model::Params p = model::Params::Zero();
    p[k] = -a.k;
    synth.run(p, pose, &lo);
    p[k] = a.k;
    synth.run(p, pose, &hi);
    std::vector<cv::Mat> cells;
    for (int v = 0; v < 2; ++v) {
      cv::Rect box = lo.view[size_t(v)].roi | hi.view[size_t(v)].roi;
      const int pad = 4;
      box = cv::Rect(box.x - pad, box.y - pad, box.width + 2 * pad, box.height + 2 * pad) &
            cv::Rect(0, 0, lo.view[size_t(v)].bgr.cols, lo.view[size_t(v)].bgr.rows);
      cells.push_back(panel(lo.view[size_t(v)], box, a.size));
      cells.push_back(panel(hi.view[size_t(v)], box, a.size));
    }
    cv::Mat row;
    cv::hconcat(cells, row);
    const std::string name = model::parameter_names()[k];
    char cap[96];
    std::snprintf(cap, sizeof cap, "%s  -%.1f | +%.1f  (direct, mirror)", name.c_str(), a.k, a.k);
    cv::putText(row, cap, {6, 18}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 1,
                cv::LINE_AA);
    const std::string path = a.out + "/textured_" + name + ".png";
    if (!cv::imwrite(path, row)) return apps::fail(1, cmd, path + ": cannot write");
    rows.push_back(row);
  }
  cv::Mat fig;
  cv::vconcat(rows, fig);
  const std::string path = a.out + "/textured.png";
  if (!cv::imwrite(path, fig)) return apps::fail(1, cmd, path + ": cannot write");
  std::printf("wrote %s and 6 textured_*.png (%d textures)\n", path.c_str(), opt.textures);
  return 0;
}

int run(const Args& a) {
  const std::string cmd = "model show";
  if (const ::mother::base::Status out_ok = ::mother::apps::check_out_paths({{"--out", a.out}});
      !out_ok.ok())
    return ::mother::apps::fail(out_ok.exit_code(), cmd, out_ok.message);
  model::FaceModel m;
  base::Status s = model::FaceModel::load(a.model, &m);
  if (!s.ok()) return apps::fail(s.exit_code(), cmd, s.message);
  if (!(a.k > 0 && a.k <= 10)) return apps::fail(2, cmd, "--k must be in (0, 10]");
  if (a.size < 64 || a.size > 2048) return apps::fail(2, cmd, "--size must be in 64..2048");
  std::printf("%s: %zu training postures, %d imputed values\n", a.model.c_str(), m.postures.size(),
              m.imputed_values);
  std::printf("%-16s %9s %12s\n", "parameter", "variance", "scale (mm)");
  for (int k = 0; k < model::kParams; ++k)
    std::printf("%-16s %7.1f %% %12.3f\n", model::parameter_names()[k].c_str(), 100 * m.variance[k],
                m.scale[k]);
  std::printf("%-16s %7.1f %%\n", "total", 100 * m.variance_total);
  std::printf(
      "mesh: %zu lip quads, %zu sewing triangles, %zu skin triangles; jaw condyle (%.1f, %.1f, "
      "%.1f) mm\n",
      m.topology.quads.size(), m.topology.sewing.size(), m.topology.skin.size(),
      m.jaw.condyle_in_head.x(), m.jaw.condyle_in_head.y(), m.jaw.condyle_in_head.z());
  for (const auto& c : model::check_loadings(m.basis))
    std::printf("  %-16s %s  %s\n", c.name.c_str(), c.ok ? "ok  " : "MISMATCH", c.detail.c_str());
  if (a.out.empty()) return 0;
  std::error_code ec;
  std::filesystem::create_directories(a.out, ec);
  if (ec) return apps::fail(1, cmd, a.out + ": " + ec.message());
  std::vector<cv::Mat> rows;
  for (int k = 0; k < model::kParams; ++k) {
    cv::Mat img = model::draw_parameter_extremes(m, k, a.k, a.size);
    const std::string path = a.out + "/param_" + model::parameter_names()[k] + ".png";
    if (!cv::imwrite(path, img)) return apps::fail(1, cmd, path + ": cannot write");
    rows.push_back(img);
  }
  cv::Mat fig;
  cv::vconcat(rows, fig);
  const std::string path = a.out + "/figure1.png";
  if (!cv::imwrite(path, fig)) return apps::fail(1, cmd, path + ": cannot write");
  std::printf("wrote %s and 6 param_*.png\n", path.c_str());
  return textured(a, m);
}

void setup(CLI::App& root, apps::Runner* run_out) {
  // `mother model show`: a "model" group with one subcommand, so more can follow.
  auto* group = root.add_subcommand("model", "Inspect an articulatory model");
  auto* c = group->add_subcommand("show", "Variance table and Figure-1 style pictures");
  group->require_subcommand(1);
  auto a = std::make_shared<Args>();
  c->add_option("model", a->model, "model.yaml")->required();
  c->add_option("--out", a->out, "Directory for the PNGs");
  c->add_option("--k", a->k, "Parameter extremes drawn, in standard deviations (default 3)");
  c->add_option("--size", a->size, "Panel size in pixels (default 320)");
  *run_out = [a] { return run(*a); };
}
MOTHER_COMMAND(63, setup);

}  // namespace
