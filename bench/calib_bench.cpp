// Speed of AprilTag detection on both views of a calibration frame (fixtures/calib.mkv,
// 640×480, ~16 tags a frame) beside the MJPEG decode of the same frames, one thread each, by
// corner refinement: 0 apriltag's corners only, 1 + the border-edge refinement
// (corner_refine.hpp), 2 + the whole-tag grid fit (grid_refine.hpp), 3 + the partly-hidden
// checks (ring_check.hpp and the grid fit's border-vs-interior test; the default), 4 the default
// without the second quad search at decimation 2 (DetectorOptions::second_pass_decimate: its
// cost is 3 − 4).
// Counters: x_decode (CPU per detected frame / CPU per decode of the same frames, measured in the
// same run), tags (per frame), decode_ms.
// BM_CalibrateSession/T: a whole 60-frame session (the fixture's first 60 frames) as `mother
// calibrate` runs it: detection, calibration, detection again with the lens, calibration with
// its precision (no baseline), on T detection threads; wall time (the issue's "< 5 s on 2
// cores"), x_decode = that time ÷ the CPU of decoding the 60 frames, and the seconds per stage.
//   build/bin/mother_bench_calib --benchmark_filter=.
#include <benchmark/benchmark.h>

#include <chrono>
#include <filesystem>
#include <memory>

#include "bench/cpu_time.hpp"
#include "calib/detect.hpp"
#include "calib/frames.hpp"
#include "calib/layout.hpp"
#include "capture/decode.hpp"
#include "capture/recording.hpp"
#include "capture/source.hpp"
#include "capture/split.hpp"

namespace {

using namespace mother;

struct Inputs {
  std::vector<capture::Frame> frames;  // MJPEG payloads
  std::vector<cv::Mat> gray;
  double decode_s = 0;  // CPU seconds per decode of one of these frames (the baseline)
};

const Inputs& inputs() {
  static std::unique_ptr<Inputs> in = [] {
    auto in = std::make_unique<Inputs>();
    std::unique_ptr<capture::FrameSource> src;
    const std::string path = std::string(MOTHER_SOURCE_DIR) + "/fixtures/calib.mkv";
    if (!capture::open_source("file:" + path, {}, &src).ok() || !src->start().ok()) std::abort();
    capture::Frame f;
    capture::Decoder dec;
    int index = 0;
    while (src->next(&f, 1000).ok() && in->frames.size() < 12) {
      if (index++ % 8 != 0) continue;  // spread over the session's poses
      cv::Mat g;
      if (!dec.to_gray(f, &g).ok()) std::abort();
      in->frames.push_back(f);
      in->gray.push_back(g.clone());
    }
    cv::Mat m;
    const int reps = 10;
    const double t0 = bench::thread_cpu_seconds();
    for (int r = 0; r < reps; ++r)
      for (const auto& fr : in->frames) dec.to_gray(fr, &m);
    in->decode_s =
        (bench::thread_cpu_seconds() - t0) / double(reps * std::max<size_t>(in->frames.size(), 1));
    return in;
  }();
  return *in;
}

void BM_DetectViews(benchmark::State& state) {
  const Inputs& in = inputs();
  calib::DetectorOptions o;
  o.nthreads = 1;
  o.refine_corners = state.range(0) >= 1;
  o.refine_grid = state.range(0) >= 2;
  o.check_occlusion = state.range(0) >= 3;
  if (state.range(0) == 4) o.second_pass_decimate = 0;
  calib::TagDetector det(o);
  const capture::MirrorSplit split(
      capture::SplitGeometry::halves(in.gray[0].cols, in.gray[0].rows));
  size_t i = 0, tags = 0, frames = 0;
  const double t0 = bench::thread_cpu_seconds();
  for (auto _ : state) {
    const auto found = det.detect_views(in.gray[i], split);
    benchmark::DoNotOptimize(found.data());
    tags += found.size(), ++frames;
    i = (i + 1) % in.gray.size();
  }
  const double per_frame = (bench::thread_cpu_seconds() - t0) / double(std::max<size_t>(frames, 1));
  state.counters["x_decode"] = per_frame / in.decode_s;
  state.counters["tags"] = double(tags) / double(std::max<size_t>(frames, 1));
  state.counters["decode_ms"] = 1e3 * in.decode_s;
}
BENCHMARK(BM_DetectViews)->Arg(0)->Arg(1)->Arg(2)->Arg(3)->Arg(4)->Unit(benchmark::kMillisecond);

// The fixture's first 60 frames as a recording of their own (written once, in the temp folder).
const std::string& session60() {
  static const std::string path = [] {
    const std::string out =
        (std::filesystem::temp_directory_path() / "mother_bench_calib60.mkv").string();
    std::unique_ptr<capture::FrameSource> src;
    const std::string in = std::string(MOTHER_SOURCE_DIR) + "/fixtures/calib.mkv";
    if (!capture::open_source("file:" + in, {}, &src).ok() || !src->start().ok()) std::abort();
    capture::RecordingWriter w;
    if (!w.open(out, src->info()).ok()) std::abort();
    capture::Frame f;
    for (int i = 0; i < 60 && src->next(&f, 1000).ok(); ++i)
      if (!w.write(f).ok()) std::abort();
    if (!w.close().ok()) std::abort();
    return out;
  }();
  return path;
}

void BM_CalibrateSession(benchmark::State& state) {
  const int threads = int(state.range(0));
  calib::TargetLayout layout;
  if (!calib::TargetLayout::load(std::string(MOTHER_SOURCE_DIR) + "/fixtures/target.yaml", &layout)
           .ok())
    std::abort();
  const std::string rec = session60();
  double stage[4] = {0, 0, 0, 0};  // detect 1, solve 1, detect 2, solve 2 (+ precision)
  int sessions = 0;
  using Clock = std::chrono::steady_clock;
  auto since = [](Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
  };
  for (auto _ : state) {
    calib::TagDetector det;  // the defaults, as `mother calibrate`
    std::vector<calib::FrameTags> frames;
    cv::Size size;
    Clock::time_point t = Clock::now();
    if (!calib::detect_recording(rec, &det, nullptr, 0, &frames, &size, {}, nullptr, threads).ok())
      std::abort();
    stage[0] += since(t);
    const capture::SplitGeometry split = capture::SplitGeometry::halves(size.width, size.height);
    calib::CalibOptions first;
    first.precision = false;
    calib::CalibResult res;
    t = Clock::now();
    if (!calib::calibrate(frames, layout, size, split, first, &res).ok()) std::abort();
    stage[1] += since(t);
    det.set_lens(res.rig.K, res.rig.dist);
    frames.clear();
    t = Clock::now();
    if (!calib::detect_recording(rec, &det, nullptr, 0, &frames, &size, {}, nullptr, threads).ok())
      std::abort();
    stage[2] += since(t);
    t = Clock::now();
    if (!calib::calibrate(frames, layout, size, split, {}, &res).ok()) std::abort();
    stage[3] += since(t);
    benchmark::DoNotOptimize(res.rig.rms_all_px);
    ++sessions;
  }
  const double n = std::max(1, sessions);
  const double total = (stage[0] + stage[1] + stage[2] + stage[3]) / n;
  state.counters["session_s"] = total;
  state.counters["x_decode"] = total / (60 * inputs().decode_s);
  state.counters["detect1_s"] = stage[0] / n;
  state.counters["solve1_s"] = stage[1] / n;
  state.counters["detect2_s"] = stage[2] / n;
  state.counters["solve2_s"] = stage[3] / n;
}
BENCHMARK(BM_CalibrateSession)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(2);

}  // namespace

BENCHMARK_MAIN();
