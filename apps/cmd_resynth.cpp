// `mother resynth REC.mkv --model model.yaml --rig rig.yaml --labels LABELS
//  (--points P | --truth T) [--textures 1|5] [--report FILE.json] [--out DIR]`: checks a model
// with its textures (paper Fig. 3): each labelled frame is synthesised at its measured posture
// (the model's fit of the frame's points) and head pose, and compared with the frame — the
// photometric RMS in 0–255 grey levels over the synthesis' face mask (both views), per frame
// and mean. --out writes frame | synthesis | difference (×2) pictures.
#include <cmath>
#include <cstring>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "apps/command.hpp"
#include "model/face_model.hpp"
#include "render/face_mesh.hpp"
#include "render/inputs.hpp"
#include "render/synth.hpp"
#include "render/texture.hpp"

namespace {

using namespace mother;

struct Args {
  std::string rec, model, rig, labels, points, truth, report, out;
  int textures = 5;
};

double grey(const uint8_t* p) { return 0.114 * p[0] + 0.587 * p[1] + 0.299 * p[2]; }

int run(const Args& a) {
  const std::string cmd = "resynth";
  if (a.textures != 1 && a.textures != 5) return apps::fail(2, cmd, "--textures must be 1 or 5");
  model::FaceModel m;
  capture::Status s = model::FaceModel::load(a.model, &m);
  if (!s.ok()) return apps::fail(s.exit_code(), cmd, s.message);
  render::TextureSet set;
  s = render::TextureSet::load(a.model, &set);
  if (!s.ok()) return apps::fail(2, cmd, s.message);
  if (int(set.textures.size()) < a.textures)
    return apps::fail(2, cmd,
                      render::textures_dir(a.model) + ": has " +
                          std::to_string(set.textures.size()) + " textures, --textures " +
                          std::to_string(a.textures) + " asked");
  calib::Rig rig;
  s = render::load_rig_any(a.rig, &rig);
  if (!s.ok()) return apps::fail(2, cmd, s.message);
  model::Labels labels;
  s = model::load_labels(a.labels, &labels);
  if (!s.ok()) return apps::fail(s.exit_code(), cmd, s.message);
  std::map<int, render::FramePoints> pts;
  s = render::load_frame_points(a.points, a.truth, &pts);
  if (!s.ok()) return apps::fail(2, cmd, s.message);
  std::vector<int> frames;
  std::vector<std::string> names;
  for (const model::Segment& seg : labels.segments) {
    auto it = pts.find(seg.central_frame());
    if (it == pts.end() || !it->second.camera_from_head) {
      std::fprintf(stderr, "resynth: frame %d (%s): no points or pose, skipped\n",
                   seg.central_frame(), seg.name.c_str());
      continue;
    }
    frames.push_back(seg.central_frame());
    names.push_back(seg.name);
  }
  if (frames.empty()) return apps::fail(2, cmd, a.labels + ": no labelled frame to resynthesise");
  std::vector<cv::Mat> bgr;
  s = render::read_frames(a.rec, frames, &bgr);
  if (!s.ok()) return apps::fail(s.exit_code(), cmd, s.message);
  if (!a.out.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(a.out, ec);
    if (ec) return apps::fail(1, cmd, a.out + ": " + ec.message());
  }
  const render::FaceMesh mesh = render::FaceMesh::from_model(m);
  render::SynthOptions opt;
  opt.textures = a.textures;
  opt.images = true;
  render::Synthesizer synth(m, mesh, set, rig, opt);
  render::Synthesis out;
  nlohmann::json jf = nlohmann::json::array();
  double sum = 0;
  std::printf("%-6s %-8s %8s %8s %8s %8s\n", "frame", "label", "rms", "direct", "mirror", "pixels");
  for (size_t i = 0; i < frames.size(); ++i) {
    const render::FramePoints& fp = pts.at(frames[i]);
    const model::Params p = m.fit(fp.points);
    synth.run(p, *fp.camera_from_head, &out);
    const cv::Mat& img = bgr[i];
    cv::Mat syn(img.size(), CV_8UC3, cv::Scalar::all(0)), diff(img.size(), CV_8U, cv::Scalar(0));
    double e[2] = {0, 0};
    long n[2] = {0, 0};
    for (int v = 0; v < 2; ++v) {
      const render::ViewSynthesis& vs = out.view[size_t(v)];
      for (int y = 0; y < img.rows; ++y) {
        const uint8_t* mk = vs.mask.ptr<uint8_t>(y);
        const uint8_t* sp = vs.bgr.ptr<uint8_t>(y);
        const uint8_t* fr = img.ptr<uint8_t>(y);
        for (int x = 0; x < img.cols; ++x) {
          if (!mk[x]) continue;
          const double d = grey(sp + 3 * x) - grey(fr + 3 * x);
          e[v] += d * d;
          ++n[v];
          std::memcpy(syn.ptr<uint8_t>(y) + 3 * x, sp + 3 * x, 3);
          diff.ptr<uint8_t>(y)[x] = uint8_t(std::min(255.0, 2 * std::abs(d)));
        }
      }
    }
    const long N = n[0] + n[1];
    const double rms = N ? std::sqrt((e[0] + e[1]) / double(N)) : 0;
    const double rd = n[0] ? std::sqrt(e[0] / double(n[0])) : 0;
    const double rm = n[1] ? std::sqrt(e[1] / double(n[1])) : 0;
    sum += rms;
    std::printf("%-6d %-8s %8.2f %8.2f %8.2f %8ld\n", frames[i], names[i].c_str(), rms, rd, rm, N);
    nlohmann::json alpha = out.alpha;
    jf.push_back({{"index", frames[i]},
                  {"label", names[i]},
                  {"rms", rms},
                  {"rms_direct", rd},
                  {"rms_mirror", rm},
                  {"pixels", N},
                  {"alpha", alpha}});
    if (!a.out.empty()) {
      cv::Mat d3, row;
      cv::cvtColor(diff, d3, cv::COLOR_GRAY2BGR);
      cv::hconcat(std::vector<cv::Mat>{img, syn, d3}, row);
      char name[64];
      std::snprintf(name, sizeof name, "/%04d_%s.png", frames[i], names[i].c_str());
      if (!cv::imwrite(a.out + name, row))
        return apps::fail(1, cmd, a.out + name + ": cannot write");
    }
  }
  const double mean = sum / double(frames.size());
  std::printf("mean rms %.2f grey levels over %zu frames (%d texture%s)\n", mean, frames.size(),
              a.textures, a.textures > 1 ? "s" : "");
  if (!a.report.empty()) {
    nlohmann::json j;
    j["recording"] = a.rec;
    j["model"] = a.model;
    j["textures"] = a.textures;
    j["k"] = std::vector<double>(set.k.begin(), set.k.begin() + a.textures);
    j["frames"] = jf;
    j["mean"] = mean;
    std::ofstream f(a.report);
    f << j.dump(2) << "\n";
    if (!f) return apps::fail(1, cmd, a.report + ": cannot write");
  }
  return 0;
}

void setup(CLI::App& root, apps::Runner* run_out) {
  auto* c = root.add_subcommand("resynth", "Resynthesise labelled frames and compare (RMS)");
  auto a = std::make_shared<Args>();
  c->add_option("recording", a->rec, "Recording (.mkv)")->required();
  c->add_option("--model", a->model, "model.yaml with its <model>.textures/")->required();
  c->add_option("--rig", a->rig, "rig.yaml, or a truth JSON (its true rig)")->required();
  c->add_option("--labels", a->labels, "Labels YAML: the frames to resynthesise")->required();
  auto* p = c->add_option("--points", a->points, "points.json from `mother measure`");
  auto* t = c->add_option("--truth", a->truth, "Simulator truth JSON (points and poses)");
  p->excludes(t);
  c->add_option("--textures", a->textures, "1 (neutral texture) or 5 (blended, default)");
  c->add_option("--report", a->report, "JSON report: rms per frame and mean");
  c->add_option("--out", a->out, "Directory for frame | synthesis | difference PNGs");
  *run_out = [a] {
    if (a->points.empty() && a->truth.empty())
      return apps::fail(2, "resynth", "give --points or --truth");
    return run(*a);
  };
}
MOTHER_COMMAND(65, setup);

}  // namespace
