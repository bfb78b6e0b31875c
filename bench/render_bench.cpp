// CPU synthesis speed at 640×480 on one core (render/synth.hpp), each figure beside the MJPEG
// decode of the same corpus frame measured in the same process.
//
//   build-X/bin/mother_bench_render [--benchmark_filter=Samples]
//
// Set-up (once, a few seconds): the truth-derived model of fixtures/corpus.truth.json, its five
// textures captured from fixtures/corpus.mkv, the truth rig. Each benchmark synthesises the
// neutral posture at its pose, slightly perturbed per iteration (the tracker's inner loop), and
// reports `syntheses_per_s` (per CPU second of this thread) and `x_decode`: its CPU time per
// synthesis divided by one MJPEG decode of the corpus frame (so 0.5 = twice as fast as decoding).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>

#include "bench/cpu_time.hpp"
#include "capture/decode.hpp"
#include "capture/recording.hpp"
#include "model/eval_truth.hpp"
#include "model/build.hpp"
#include "render/blend.hpp"
#include "render/synth.hpp"
#include "render/texture.hpp"

namespace mother::render {
namespace {

struct Setup {
  model::FaceModel model;
  FaceMesh mesh;
  model::Truth truth;
  TextureSet set;
  capture::Frame jpeg;  // the neutral frame's MJPEG payload
  int neutral = 0;
  double decode_s = 0;  // CPU seconds per decode
};

const Setup& setup() {
  static Setup* s = [] {
    auto* s = new Setup;
    const std::string dir = std::string(MOTHER_SOURCE_DIR) + "/fixtures/";
    auto die = [](const std::string& m) {
      std::fprintf(stderr, "render bench: %s\n", m.c_str());
      std::exit(1);
    };
    base::Status st = model::load_truth(dir + "corpus.truth.json", &s->truth);
    if (!st.ok()) die(st.message);
    model::Labels labels;
    st = model::load_labels(dir + "corpus.labels.yaml", &labels);
    if (!st.ok()) die(st.message);
    model::PointsFile pf;
    pf.rigid = s->truth.rigid;
    for (const auto& f : s->truth.frames)
      pf.frames.push_back({f.index, "", f.points, f.camera_from_head});
    std::vector<model::Posture> postures;
    std::string why;
    if (!model::select_postures(pf, &labels, &postures, &why)) die(why);
    model::BuildOptions opt;
    opt.leave_one_out = false;
    model::BuildReport rep;
    if (!model::build_model(postures, pf.rigid, opt, &s->model, &rep, &why)) die(why);
    s->mesh = FaceMesh::from_model(s->model);
    const std::vector<int> picks = pick_extremes(s->model, 5);
    s->neutral = picks[0];
    std::vector<int> frames;
    for (int p : picks) frames.push_back(s->model.postures[size_t(p)].frame);
    std::vector<cv::Mat> bgr;
    st = read_frames(dir + "corpus.mkv", frames, &bgr);
    if (!st.ok()) die(st.message);
    std::vector<CaptureFrame> cf;
    for (size_t i = 0; i < picks.size(); ++i) {
      const model::TruthFrame* tf = s->truth.frame(frames[i]);
      CaptureFrame f;
      f.posture = picks[i];
      f.bgr = bgr[i];
      f.camera_from_head = Eigen::Isometry3d(tf->camera_from_head);
      f.points = tf->points;
      cf.push_back(f);
    }
    st = capture_textures(s->model, s->mesh, s->truth.rig, cf, &s->set);
    if (!st.ok()) die(st.message);
    fit_blending(s->model, s->mesh, &s->set);
    capture::RecordingReader r;
    st = r.open(dir + "corpus.mkv");
    if (!st.ok()) die(st.message);
    for (int i = 0; i <= frames[0]; ++i)
      if (!(st = r.read(&s->jpeg)).ok()) die(st.message);
    capture::Decoder dec;
    cv::Mat img;
    dec.to_bgr(s->jpeg, &img);
    const int n = 30;
    const double t0 = bench::thread_cpu_seconds();
    for (int i = 0; i < n; ++i) dec.to_bgr(s->jpeg, &img);
    s->decode_s = (bench::thread_cpu_seconds() - t0) / n;
    return s;
  }();
  return *s;
}

void run_synth(benchmark::State& state, bool images, int textures) {
  const Setup& s = setup();
  SynthOptions opt;
  opt.images = images;
  opt.textures = textures;
  Synthesizer synth(s.model, s.mesh, s.set, s.truth.rig, opt);
  Synthesis out;
  model::Params p = s.model.postures[size_t(s.neutral)].params;
  const Eigen::Isometry3d pose(
      s.truth.frame(s.model.postures[size_t(s.neutral)].frame)->camera_from_head);
  synth.run(p, pose, &out);
  long n = 0;
  const double t0 = bench::thread_cpu_seconds();
  for (auto _ : state) {
    p[model::kJawOpening] += (n & 1) ? 0.01 : -0.01;
    synth.run(p, pose, &out);
    benchmark::DoNotOptimize(out.view[0].samples.data());
    ++n;
  }
  const double per = (bench::thread_cpu_seconds() - t0) / double(std::max<long>(n, 1));
  state.counters["syntheses_per_s"] = 1 / per;
  state.counters["x_decode"] = per / s.decode_s;
  state.counters["decode_ms"] = 1e3 * s.decode_s;
  state.counters["samples"] = double(out.view[0].samples.size() + out.view[1].samples.size());
}

void BM_DecodeMjpeg(benchmark::State& state) {
  const Setup& s = setup();
  capture::Decoder dec;
  cv::Mat img;
  for (auto _ : state) {
    dec.to_bgr(s.jpeg, &img);
    benchmark::DoNotOptimize(img.data);
  }
}
BENCHMARK(BM_DecodeMjpeg)->Unit(benchmark::kMillisecond);

void BM_SynthSamples1(benchmark::State& st) { run_synth(st, false, 1); }
void BM_SynthSamples5(benchmark::State& st) { run_synth(st, false, 5); }
void BM_SynthImages1(benchmark::State& st) { run_synth(st, true, 1); }
void BM_SynthImages5(benchmark::State& st) { run_synth(st, true, 5); }
BENCHMARK(BM_SynthSamples1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SynthSamples5)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SynthImages1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SynthImages5)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace mother::render

BENCHMARK_MAIN();
