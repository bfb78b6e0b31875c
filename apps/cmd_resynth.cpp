// `mother resynth REC.mkv --model model.yaml --rig rig.yaml --labels LABELS
//  [--points P] [--textures 1|5] [--report FILE.json] [--out DIR]`: checks a model
// with its textures (paper Fig. 3): each labelled frame is synthesised at its measured posture
// (the model's fit of the frame's points) and head pose, and compared with the frame — the
// photometric RMS in 0–255 grey levels over the synthesis' face mask (both views), per frame
// and mean, and per region (lips, sewing, skin, teeth, inner mouth, silhouette edge; direct and
// mirror view) to show where the error comes from. --out writes frame | synthesis |
// difference (×2) | region map pictures (lips blue, sewing yellow, skin green, teeth white,
// inner mouth red, edge magenta; brighter = larger error).
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "apps/command.hpp"
#include "apps/model_input_flags.hpp"
#include "apps/out_path.hpp"
#include "model/face_model.hpp"
#include "model/measure.hpp"
#include "render/face_mesh.hpp"
#include "render/inputs.hpp"
#include "render/parts.hpp"
#include "render/raster.hpp"
#include "render/synth.hpp"
#include "render/texture.hpp"

namespace {

using namespace mother;

struct Args {
  apps::ModelInputFlags in;  // the recording, --model, --rig, --labels, --points
  std::string report, out;
  int textures = 5;
};

double grey(const uint8_t* p) { return 0.114 * p[0] + 0.587 * p[1] + 0.299 * p[2]; }

// Where the error comes from: each mask pixel is put in one region by what the synthesis drew
// there (a depth-tested labelling with the same mesh and parts), and pixels within kEdgePx of
// the mask's border are "edge" whatever they show (the silhouette mixes face and background).
enum Region { kLips, kSewing, kSkin, kTeeth, kInner, kEdge, kRegions };
const char* const kRegionName[kRegions] = {"lips", "sewing", "skin", "teeth", "inner", "edge"};
constexpr int kEdgePx = 2;
// Region colours of the error map (BGR), scaled by the error's size.
const uint8_t kRegionBgr[kRegions][3] = {{255, 60, 60},   {60, 255, 255}, {60, 200, 60},
                                         {255, 255, 255}, {60, 60, 255},  {255, 60, 255}};

// Labels (Region, or 255 for none) of one view's pixels, frame-sized.
void label_regions(const render::FaceMesh& mesh, const render::MouthParts& parts,
                   const std::vector<Eigen::Vector3f>& v, const render::ViewCamera& cam,
                   cv::Size size, cv::Mat* labels) {
  labels->create(size, CV_8U);
  labels->setTo(255);
  std::vector<float> z(size_t(size.area()), 0.f);
  cv::Mat cup(size, CV_8U, cv::Scalar(0));
  auto draw = [&](const Eigen::Vector3f* x, uint8_t label, bool stencil_only, bool need_cup) {
    Eigen::Vector3f xv[3];
    Eigen::Vector2f px[3];
    for (int k = 0; k < 3; ++k) {
      xv[k] = cam.to_view(x[k]);
      if (xv[k].z() <= 1e-3f) return;
      cam.project(xv[k], &px[k]);
    }
    const float iz[3] = {1 / xv[0].z(), 1 / xv[1].z(), 1 / xv[2].z()};
    render::raster_triangle(px[0], px[1], px[2], cam.clip,
                            [&](int xx, int yy, float l0, float l1, float l2) {
                              if (stencil_only) {
                                cup.at<uint8_t>(yy, xx) = 1;
                                return;
                              }
                              if (need_cup && !cup.at<uint8_t>(yy, xx)) return;
                              const float q = l0 * iz[0] + l1 * iz[1] + l2 * iz[2];
                              float& zb = z[size_t(yy) * size_t(size.width) + size_t(xx)];
                              if (q <= zb) return;
                              zb = q;
                              labels->at<uint8_t>(yy, xx) = label;
                            });
  };
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tr = mesh.triangles[t];
    const Eigen::Vector3f x[3] = {v[size_t(tr[0])], v[size_t(tr[1])], v[size_t(tr[2])]};
    if (!cam.faces(x[0], x[1], x[2])) continue;
    const uint8_t g = mesh.triangle_group[t];
    draw(x, g == 0 ? kLips : g == 1 ? kSewing : kSkin, false, false);
  }
  for (const auto& tr : parts.inner_mouth.triangles) {
    const Eigen::Vector3f x[3] = {parts.inner_mouth.vertices[size_t(tr[0])],
                                  parts.inner_mouth.vertices[size_t(tr[1])],
                                  parts.inner_mouth.vertices[size_t(tr[2])]};
    draw(x, 0, true, false);
  }
  for (const render::Part* part : parts.all()) {
    const uint8_t label = part == &parts.inner_mouth ? kInner : kTeeth;
    for (const auto& tr : part->triangles) {
      const Eigen::Vector3f x[3] = {part->vertices[size_t(tr[0])], part->vertices[size_t(tr[1])],
                                    part->vertices[size_t(tr[2])]};
      draw(x, label, false, true);
    }
  }
}

struct RegionError {
  double e[2][kRegions] = {};  // [view][region] sum of squared grey differences
  long n[2][kRegions] = {};
};

int run(const Args& a) {
  const std::string cmd = "resynth";
  if (const ::mother::base::Status out_ok =
          ::mother::apps::check_out_paths({{"--out", a.out}, {"--report", a.report}});
      !out_ok.ok())
    return ::mother::apps::fail(out_ok.exit_code(), cmd, out_ok.message);
  if (a.textures != 1 && a.textures != 5) return apps::fail(2, cmd, "--textures must be 1 or 5");
  apps::ModelInputs in;
  if (int rc = a.in.load(cmd, a.textures, &in)) return rc;
  const model::FaceModel& m = in.model;
  const render::TextureSet& set = in.textures;
  const calib::Rig& rig = in.rig;
  const model::Labels& labels = in.labels;
  std::map<int, render::FramePoints>& pts = in.points;
  if (a.in.points.empty()) {
    // No points given: this recording's own, measured with the model's bead reference (the
    // names, rigid beads, lip and jaw charts of its corpus), so held-out postures can be
    // resynthesised at what the camera saw.
    model::HeadBeads ref;
    base::Status s = model::HeadBeads::load(model::beads_path_of(a.in.model), &ref);
    if (!s.ok())
      return apps::fail(2, cmd,
                        s.message + " (give --points, or a model from `mother build-model`)");
    model::PointsFile pf;
    std::string log;
    s = model::measure_recording(a.in.recording, rig, ref, &labels, model::MeasureOptions{}, "",
                                 &pf, &log);
    std::fputs(log.c_str(), stderr);
    if (!s.ok()) return apps::fail(s.exit_code(), cmd, s.message);
    pts = render::frame_points(pf);
  }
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
  if (frames.empty())
    return apps::fail(2, cmd, a.in.labels + ": no labelled frame to resynthesise");
  std::vector<cv::Mat> bgr;
  const base::Status s = render::read_frames(a.in.recording, frames, &bgr);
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
  render::MouthParts parts = render::MouthParts::build(m, mesh);
  std::vector<Eigen::Vector3f> verts;
  RegionError total;
  nlohmann::json jf = nlohmann::json::array();
  double sum = 0;
  std::printf("%-6s %-8s %8s %8s %8s %8s\n", "frame", "label", "rms", "direct", "mirror", "pixels");
  for (size_t i = 0; i < frames.size(); ++i) {
    const render::FramePoints& fp = pts.at(frames[i]);
    const model::Params p = m.fit(fp.points);
    synth.run(p, *fp.camera_from_head, &out);
    const cv::Mat& img = bgr[i];
    cv::Mat syn(img.size(), CV_8UC3, cv::Scalar::all(0)), diff(img.size(), CV_8U, cv::Scalar(0));
    cv::Mat rmap(img.size(), CV_8UC3, cv::Scalar::all(0));
    double e[2] = {0, 0};
    long n[2] = {0, 0};
    mesh.vertices(p, &verts);
    parts.pose(m, p, verts);
    RegionError re;
    for (int v = 0; v < 2; ++v) {
      const render::ViewSynthesis& vs = out.view[size_t(v)];
      cv::Mat labels, inner;
      label_regions(mesh, parts, verts, render::ViewCamera::of(rig, v, *fp.camera_from_head),
                    img.size(), &labels);
      cv::erode(vs.mask, inner, cv::Mat(), cv::Point(-1, -1), kEdgePx, cv::BORDER_CONSTANT,
                cv::Scalar(0));
      for (int y = 0; y < img.rows; ++y) {
        const uint8_t* mk = vs.mask.ptr<uint8_t>(y);
        const uint8_t* lb = labels.ptr<uint8_t>(y);
        const uint8_t* in = inner.ptr<uint8_t>(y);
        const uint8_t* sp = vs.bgr.ptr<uint8_t>(y);
        const uint8_t* fr = img.ptr<uint8_t>(y);
        for (int x = 0; x < img.cols; ++x) {
          if (!mk[x]) continue;
          const double d = grey(sp + 3 * x) - grey(fr + 3 * x);
          e[v] += d * d;
          ++n[v];
          const int r = !in[x] ? int(kEdge) : lb[x] < kRegions ? int(lb[x]) : int(kSkin);
          re.e[v][r] += d * d;
          ++re.n[v][r];
          const float bright = 0.3f + 0.7f * std::min(1.f, float(std::abs(d)) / 40);
          for (int c = 0; c < 3; ++c)
            rmap.ptr<uint8_t>(y)[3 * x + c] = uint8_t(kRegionBgr[r][c] * bright);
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
    nlohmann::json jr;
    for (int v = 0; v < 2; ++v)
      for (int r = 0; r < kRegions; ++r) {
        total.e[v][r] += re.e[v][r];
        total.n[v][r] += re.n[v][r];
        jr[v ? "mirror" : "direct"][kRegionName[r]] = {
            {"rms", re.n[v][r] ? std::sqrt(re.e[v][r] / double(re.n[v][r])) : 0.0},
            {"pixels", re.n[v][r]}};
      }
    nlohmann::json alpha = out.alpha;
    jf.push_back({{"index", frames[i]},
                  {"label", names[i]},
                  {"rms", rms},
                  {"rms_direct", rd},
                  {"rms_mirror", rm},
                  {"pixels", N},
                  {"alpha", alpha},
                  {"regions", jr}});
    if (!a.out.empty()) {
      cv::Mat d3, row;
      cv::cvtColor(diff, d3, cv::COLOR_GRAY2BGR);
      cv::hconcat(std::vector<cv::Mat>{img, syn, d3, rmap}, row);
      char name[64];
      std::snprintf(name, sizeof name, "/%04d_%s.png", frames[i], names[i].c_str());
      if (!cv::imwrite(a.out + name, row))
        return apps::fail(1, cmd, a.out + name + ": cannot write");
    }
  }
  const double mean = sum / double(frames.size());
  std::printf("mean rms %.2f grey levels over %zu frames (%d texture%s)\n", mean, frames.size(),
              a.textures, a.textures > 1 ? "s" : "");
  // Per region over all frames: its RMS and its share of the total squared error.
  double all = 0;
  for (int v = 0; v < 2; ++v)
    for (int r = 0; r < kRegions; ++r) all += total.e[v][r];
  std::printf("%-7s %-7s %8s %9s %8s\n", "view", "region", "rms", "pixels", "share");
  nlohmann::json jt;
  for (int v = 0; v < 2; ++v)
    for (int r = 0; r < kRegions; ++r) {
      const double rr = total.n[v][r] ? std::sqrt(total.e[v][r] / double(total.n[v][r])) : 0;
      const double share = all > 0 ? total.e[v][r] / all : 0;
      std::printf("%-7s %-7s %8.2f %9ld %7.1f%%\n", v ? "mirror" : "direct", kRegionName[r], rr,
                  total.n[v][r], 100 * share);
      jt[v ? "mirror" : "direct"][kRegionName[r]] = {
          {"rms", rr}, {"pixels", total.n[v][r]}, {"share", share}};
    }
  // The textured surface alone (what blending acts on): lips, sewing and skin, both views,
  // silhouette edges and the flat-coloured mouth parts left out.
  double se = 0;
  long sn = 0;
  for (int v = 0; v < 2; ++v)
    for (int r : {kLips, kSewing, kSkin}) se += total.e[v][r], sn += total.n[v][r];
  const double surface = sn ? std::sqrt(se / double(sn)) : 0;
  std::printf("textured surface (lips, sewing, skin; both views; no edges) rms %.2f over %ld px\n",
              surface, sn);
  if (!a.report.empty()) {
    nlohmann::json j;
    j["regions"] = jt;
    j["surface_rms"] = surface;
    j["recording"] = a.in.recording;
    j["model"] = a.in.model;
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
  apps::add_model_input_flags(c, &a->in,
                              {.recording_name = "recording",
                               .recording = "Recording (.mkv)",
                               .model = "model.yaml with its <model>.textures/",
                               .labels = "Labels YAML: the frames to resynthesise",
                               .points = "points.json of the recording (default: measured here "
                                         "with the model's bead reference, <model>.beads.json)"});
  c->add_option("--textures", a->textures, "1 (neutral texture) or 5 (blended, default)");
  c->add_option("--report", a->report, "JSON report: rms per frame and mean");
  c->add_option("--out", a->out, "Directory for frame | synthesis | difference PNGs");
  *run_out = [a] { return run(*a); };
}
MOTHER_COMMAND(65, setup);

}  // namespace
