// `mother model show model.yaml [--out DIR] [--k 3]`: prints the variance table of a model and
// draws, like the paper's Figure 1, the mesh at −k and +k of each parameter in a front and a
// profile orthographic view (DIR/param_<name>.png, DIR/figure1.png).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <opencv2/imgcodecs.hpp>

#include "apps/command.hpp"
#include "model/draw.hpp"
#include "model/face_model.hpp"

namespace {

using namespace mother;

struct Args {
  std::string model, out;
  double k = 3;
  int size = 320;
};

int run(const Args& a) {
  const std::string cmd = "model show";
  model::FaceModel m;
  capture::Status s = model::FaceModel::load(a.model, &m);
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
  return 0;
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
