// Speed of the tracker's fit per frame (Gauss–Newton and the paper's dichotomic descent) beside
// the MJPEG decode of the same 640×480 frame, one thread. Inputs are made from the fixtures as
// the tests make them (truth-derived model, true rig, textures at the true poses).
// Counters: fps, x_decode (CPU per fitted frame / CPU per decode of the same frames, measured in
// the same run: 3 = three decodes), decode_ms, iters, synth (syntheses per frame), rms.
// gn against seed at equal error: BM_FitSeedToGnError's time (seed stopped at gn's RMS on each
// frame) over BM_FitGaussNewton's.
//   build-X/bin/mother_bench_tracker --benchmark_filter=.
#include <benchmark/benchmark.h>

#include <iostream>
#include <memory>

#include "bench/cpu_time.hpp"
#include "capture/decode.hpp"
#include "capture/source.hpp"
#include "model/eval_truth.hpp"
#include "model/build.hpp"
#include "render/blend.hpp"
#include "render/texture.hpp"
#include "tracker/evaluation.hpp"
#include "tracker/fitter.hpp"

namespace {

using namespace mother;

std::string fx(const std::string& n) { return std::string(MOTHER_SOURCE_DIR) + "/fixtures/" + n; }

struct Inputs {
  model::FaceModel model;
  render::FaceMesh mesh;
  render::TextureSet textures;
  calib::Rig rig;
  model::Truth truth;
  std::vector<capture::Frame> frames;  // apa-ipi-upu, MJPEG payloads
  std::vector<cv::Mat> bgr;
  double decode_s = 0;  // CPU seconds per MJPEG decode of these frames (the baseline)
};

const Inputs& inputs() {
  static std::unique_ptr<Inputs> in = [] {
    auto in = std::make_unique<Inputs>();
    model::Truth corpus;
    model::load_truth(fx("corpus.truth.json"), &corpus);
    model::Labels labels;
    model::load_labels(fx("corpus.labels.yaml"), &labels);
    model::PointsFile pf;
    pf.rigid = corpus.rigid;
    for (const auto& f : corpus.frames)
      pf.frames.push_back({f.index, "", f.points, f.camera_from_head});
    std::vector<model::Posture> postures;
    std::string why;
    model::select_postures(pf, &labels, &postures, &why);
    model::BuildOptions bo;
    bo.leave_one_out = false;
    model::BuildReport rep;
    if (!model::build_model(postures, pf.rigid, bo, &in->model, &rep, &why)) std::abort();
    in->rig = corpus.rig;
    in->mesh = render::FaceMesh::from_model(in->model);
    const std::vector<int> picks = render::pick_extremes(in->model, 5);
    std::vector<int> idx;
    for (int p : picks) idx.push_back(in->model.postures[size_t(p)].frame);
    std::vector<cv::Mat> bgr;
    render::read_frames(fx("corpus.mkv"), idx, &bgr);
    std::vector<render::CaptureFrame> cf;
    for (size_t i = 0; i < picks.size(); ++i) {
      render::CaptureFrame c;
      c.posture = picks[i];
      c.bgr = bgr[i];
      c.camera_from_head.matrix() = corpus.frame(idx[i])->camera_from_head;
      c.points = corpus.frame(idx[i])->points;
      cf.push_back(c);
    }
    render::capture_textures(in->model, in->mesh, in->rig, cf, &in->textures);
    render::fit_blending(in->model, in->mesh, &in->textures);
    model::load_truth(fx("apa-ipi-upu.truth.json"), &in->truth);
    std::unique_ptr<capture::FrameSource> src;
    capture::open_source("file:" + fx("apa-ipi-upu.mkv"), {}, &src);
    src->start();
    capture::Frame f;
    capture::Decoder dec;
    while (src->next(&f, 1000).ok() && in->frames.size() < 40) {
      cv::Mat m;
      dec.to_bgr(f, &m);
      in->frames.push_back(f);
      in->bgr.push_back(m.clone());
    }
    // The baseline every fit is reported against: decoding the same frames, same thread.
    cv::Mat m;
    const int reps = 10;
    const double t0 = bench::thread_cpu_seconds();
    for (int r = 0; r < reps; ++r)
      for (const auto& fr : in->frames) dec.to_bgr(fr, &m);
    in->decode_s =
        (bench::thread_cpu_seconds() - t0) / double(reps * std::max<size_t>(in->frames.size(), 1));
    return in;
  }();
  return *in;
}

// One tracked frame: the fit from the previous frame's fit (as in tracking), over the first 40
// frames of the fixture again and again (restarting from frame 0's oracle state).
// Arguments (gn): finest sample spacing in tenths of a pixel, LM iterations per level, factor on
// the convergence thresholds (0: the defaults).
// to_gn (seed): each frame stops as soon as its RMS reaches what gn reaches from the same start
// on the same frame (gn's fit untimed): seed's time at gn's error.
void fit_bench(benchmark::State& state, tracker::Method method, bool args = false,
               void (*tweak)(benchmark::State&, tracker::TrackOptions*) = nullptr,
               bool to_gn = false) {
  const Inputs& in = inputs();
  tracker::TrackOptions opt;
  opt.method = method;
  if (tweak) tweak(state, &opt);
  std::unique_ptr<tracker::FrameFitter> gn;
  if (to_gn)
    gn = std::make_unique<tracker::FrameFitter>(in.model, in.mesh, in.textures, in.rig,
                                                tracker::TrackOptions{});
  if (args && state.range(0) > 0) opt.sample_spacing_px = 0.1 * double(state.range(0));
  if (args && state.range(1) > 0) opt.max_iterations = int(state.range(1));
  if (args && state.range(2) > 0) {
    opt.stop_param *= double(state.range(2));
    opt.stop_rot_deg *= double(state.range(2));
    opt.stop_trans_mm *= double(state.range(2));
  }
  tracker::FrameFitter fit(in.model, in.mesh, in.textures, in.rig, opt);
  size_t i = 0;
  double rms = 0, iters = 0, samples = 0, syntheses = 0, cpu = 0, gn_rms = 0;
  tracker::FitState s;
  for (auto _ : state) {
    const size_t k = 1 + (i++ % (in.bgr.size() - 1));
    if (k == 1) {
      // (Re)start the sequence as tracking does it: from frame 0's state (the oracle, with its
      // gain and offset), then each frame from the previous frame's fit.
      state.PauseTiming();
      s = tracker::oracle_state(in.model, *in.truth.frame(0));
      fit.set_frame(in.bgr[0]);
      fit.evaluate(&s, true);
      state.ResumeTiming();
    }
    if (gn) {
      state.PauseTiming();
      tracker::FitState g = s;
      gn->set_frame(in.bgr[k]);
      const double target = gn->fit_gn(&g).rms;
      fit.set_seed_target(target);
      gn_rms += target;
      state.ResumeTiming();
    }
    const double t0 = bench::thread_cpu_seconds();
    fit.set_frame(in.bgr[k]);
    const tracker::FitStats st =
        method == tracker::Method::kSeed ? fit.fit_seed(&s) : fit.fit_gn(&s);
    cpu += bench::thread_cpu_seconds() - t0;
    rms += st.rms;
    iters += st.iterations;
    syntheses += st.syntheses;
    samples += st.samples[0] + st.samples[1];
    benchmark::DoNotOptimize(s);
  }
  state.counters["rms"] = rms / double(state.iterations());
  if (gn) state.counters["gn_rms"] = gn_rms / double(state.iterations());
  state.counters["iters"] = iters / double(state.iterations());
  state.counters["samples"] = samples / double(state.iterations());
  state.counters["synth"] = syntheses / double(state.iterations());
  // CPU time per fitted frame (set_frame + fit) over one MJPEG decode of the same frames.
  const double per = cpu / double(std::max<benchmark::IterationCount>(state.iterations(), 1));
  state.counters["decode_ms"] = 1e3 * in.decode_s;
  state.counters["x_decode"] = per / in.decode_s;
  state.counters["fps"] =
      benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_FitGaussNewton(benchmark::State& s) { fit_bench(s, tracker::Method::kGaussNewton); }
void BM_FitGnOptions(benchmark::State& s) { fit_bench(s, tracker::Method::kGaussNewton, true); }
void BM_FitSeed(benchmark::State& s) { fit_bench(s, tracker::Method::kSeed); }
void BM_FitSeedToGnError(benchmark::State& s) {
  fit_bench(s, tracker::Method::kSeed, false, nullptr, true);
}
// gn with facing_power = arg / 10 (0: every sample weighs alike; the default 10 = 1): the
// grazing-sample weights cost one normalisation and a pow per sample and synthesis.
void BM_FitGnFacing(benchmark::State& s) {
  fit_bench(s, tracker::Method::kGaussNewton, false,
            [](benchmark::State& st, tracker::TrackOptions* o) {
              o->facing_power = 0.1 * double(st.range(0));
            });
}
// gn with each illumination model (0 gain + offset: 14 Jacobian columns; 1 gradient: 16;
// 2 normals: 17): the column count is specialised on the model.
void BM_FitGnIllumination(benchmark::State& s) {
  fit_bench(s, tracker::Method::kGaussNewton, false,
            [](benchmark::State& st, tracker::TrackOptions* o) {
              o->illumination = tracker::Illumination(st.range(0));
            });
}

void BM_DecodeMjpeg(benchmark::State& state) {
  const Inputs& in = inputs();
  capture::Decoder dec;
  cv::Mat bgr;
  size_t i = 0;
  for (auto _ : state) {
    dec.to_bgr(in.frames[i++ % in.frames.size()], &bgr);
    benchmark::DoNotOptimize(bgr.data);
  }
  state.counters["fps"] =
      benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}

// Parts of one gn frame: 0 set_frame (grey pyramid, gradients), 1 the finest level's synthesis
// alone, 2 a finest-level cost (synthesis + samples), 3 the same with its normal equations.
void BM_FitParts(benchmark::State& state) {
  const Inputs& in = inputs();
  tracker::TrackOptions opt;
  tracker::FrameFitter fit(in.model, in.mesh, in.textures, in.rig, opt);
  render::SynthOptions so;
  so.images = false;
  render::Synthesizer syn(in.model, in.mesh, in.textures, in.rig, so);
  render::Synthesis out;
  tracker::FitState s = tracker::oracle_state(in.model, *in.truth.frame(5));
  fit.set_frame(in.bgr[5]);
  Eigen::Matrix<double, tracker::FrameFitter::kUnknowns, 1> g;
  for (auto _ : state) {
    switch (state.range(0)) {
      case 0:
        fit.set_frame(in.bgr[5]);
        break;
      case 1:
        syn.run(s.params, s.camera_from_head, &out);
        break;
      case 2:
        benchmark::DoNotOptimize(fit.robust_cost(s, 0, nullptr));
        break;
      default:
        benchmark::DoNotOptimize(fit.robust_cost(s, 0, &g));
        break;
    }
  }
}
BENCHMARK(BM_FitParts)->Unit(benchmark::kMicrosecond)->DenseRange(0, 3);

BENCHMARK(BM_DecodeMjpeg)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FitGaussNewton)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FitGnOptions)
    ->Unit(benchmark::kMillisecond)
    ->ArgNames({"spacing10", "iters", "stopx"})
    ->Args({20, 8, 1})
    ->Args({30, 4, 1});
BENCHMARK(BM_FitGnFacing)->Unit(benchmark::kMillisecond)->ArgName("facing10")->Arg(0)->Arg(10);
BENCHMARK(BM_FitGnIllumination)->Unit(benchmark::kMillisecond)->ArgName("illum")->DenseRange(0, 2);
BENCHMARK(BM_FitSeed)->Unit(benchmark::kMillisecond)->Iterations(20);
BENCHMARK(BM_FitSeedToGnError)->Unit(benchmark::kMillisecond)->Iterations(20);

}  // namespace

BENCHMARK_MAIN();
