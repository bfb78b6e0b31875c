// Speed of dlib's landmarks (landmarks/detector.hpp) on one 640×480 frame beside the MJPEG
// decode of the same frame, one thread. The frame: frame 100 of the real webcam clip
// ../shared/realdata/webcam_speech/cap13_edit2.mp4 scaled to 640×480 and JPEG-encoded (quality
// 90) when present, else frame 0 of fixtures/apa-ipi-upu.mkv (the virtual speaker); the label
// says which.
// Counters: x_decode (CPU per call / CPU per MJPEG decode of the frame; one decode is timed in
// every iteration beside the call, so a busy neighbour slows both alike), decode_ms, found (1
// when the HOG detector finds the face), call_ms (CPU per call alone: the Time column also holds
// the interleaved decode). The predictor reads a few MB of regression-tree leaves per frame,
// scattered over its ~100 MB model, so it slows more than the decode when neighbours load the
// memory bus: compare figures of one quiet run.
//   BM_ShapePredictor — the shape predictor alone in the face's box, grey input (track()'s step
//                       between detections);
//   BM_Track          — track() in steady state from BGR (grey conversion, predictor, and the
//                       local HOG re-detection every 10 frames, amortised);
//   BM_DetectWhole    — detect() on the whole frame (HOG + predictor), what every frame costs
//                       without tracking.
//   build-X/bin/mother_bench_landmarks --benchmark_filter=.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <iostream>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "bench/cpu_time.hpp"
#include "capture/decode.hpp"
#include "capture/source.hpp"
#include "landmarks/detector.hpp"

namespace {

using namespace mother;

struct Inputs {
  std::string label;
  capture::Frame mjpeg;  // 640×480 MJPEG
  cv::Mat bgr, gray;
  std::unique_ptr<landmarks::LandmarkDetector> det;
  landmarks::Face face;  // the detected face (or a centred box when none)
  bool found = false;
};

bool frame_of(const std::string& spec, int index, cv::Mat* bgr) {
  std::unique_ptr<capture::FrameSource> src;
  if (!capture::open_source(spec, {}, &src).ok() || !src->start().ok()) return false;
  capture::Frame f;
  for (int i = 0; i <= index; ++i)
    if (!src->next(&f, 1000).ok()) return false;
  return capture::Decoder().to_bgr(f, bgr).ok();
}

const Inputs& inputs() {
  static std::unique_ptr<Inputs> in = [] {
    auto in = std::make_unique<Inputs>();
    const std::string real = "/work/shared/realdata/webcam_speech/cap13_edit2.mp4";
    cv::Mat src;
    if (std::filesystem::exists(real) && frame_of("file:" + real, 100, &src)) {
      in->label = "webcam cap13 frame 100";
    } else if (frame_of("file:" + std::string(MOTHER_SOURCE_DIR) + "/fixtures/apa-ipi-upu.mkv", 0,
                        &src)) {
      in->label = "fixture apa-ipi-upu frame 0";
    } else {
      std::cerr << "landmarks_bench: no input frame\n";
      std::abort();
    }
    cv::Mat frame;
    cv::resize(src, frame, cv::Size(640, 480), 0, 0, cv::INTER_LINEAR);
    std::vector<uint8_t> jpeg;
    cv::imencode(".jpg", frame, jpeg, {cv::IMWRITE_JPEG_QUALITY, 90});
    in->mjpeg.fourcc = capture::kFourccMJPG;
    in->mjpeg.width = 640;
    in->mjpeg.height = 480;
    in->mjpeg.payload = jpeg;
    capture::Decoder().to_bgr(in->mjpeg, &in->bgr);
    cv::cvtColor(in->bgr, in->gray, cv::COLOR_BGR2GRAY);
    base::Status s = landmarks::LandmarkDetector::open({}, &in->det);
    if (!s.ok()) {
      std::cerr << s.message << "\n";
      std::abort();
    }
    std::vector<landmarks::Face> faces;
    in->det->detect(in->bgr, &faces);
    in->found = !faces.empty();
    if (in->found)
      in->face = faces[0];
    else
      in->det->fit_in_box(in->gray, cv::Rect2d(220, 140, 200, 200), &in->face);
    return in;
  }();
  return *in;
}

// CPU seconds of one MJPEG decode of the frame, timed now (the interleaved baseline).
double time_decode(const Inputs& in, cv::Mat* scratch) {
  const double t0 = bench::thread_cpu_seconds();
  capture::Decoder().to_bgr(in.mjpeg, scratch);
  return bench::thread_cpu_seconds() - t0;
}

void report(benchmark::State& state, double cpu_s, double decode_s, const Inputs& in) {
  state.counters["x_decode"] = cpu_s / decode_s;
  state.counters["call_ms"] = 1e3 * cpu_s / double(state.iterations());
  state.counters["decode_ms"] = 1e3 * decode_s / double(state.iterations());
  state.counters["found"] = in.found ? 1 : 0;
  state.SetLabel(in.label);
}

void BM_ShapePredictor(benchmark::State& state) {
  const Inputs& in = inputs();
  landmarks::Face f;
  double cpu = 0, dec = 0;
  cv::Mat scratch;
  for (auto _ : state) {
    const double t0 = bench::thread_cpu_seconds();
    in.det->fit_in_box(in.gray, in.face.box, &f);
    cpu += bench::thread_cpu_seconds() - t0;
    dec += time_decode(in, &scratch);
    benchmark::DoNotOptimize(f.points[0].x);
  }
  report(state, cpu, dec, in);
}
BENCHMARK(BM_ShapePredictor)->Unit(benchmark::kMillisecond);

void BM_Track(benchmark::State& state) {
  const Inputs& in = inputs();
  landmarks::Face f = in.face;
  f.frames_since_detection = 0;
  double cpu = 0, dec = 0;
  cv::Mat scratch;
  for (auto _ : state) {
    bool found = false;
    const double t0 = bench::thread_cpu_seconds();
    in.det->track(in.bgr, &f, &f, &found);
    cpu += bench::thread_cpu_seconds() - t0;
    dec += time_decode(in, &scratch);
    if (!found) f = in.face;
  }
  report(state, cpu, dec, in);
}
BENCHMARK(BM_Track)->Unit(benchmark::kMillisecond);

void BM_DetectWhole(benchmark::State& state) {
  const Inputs& in = inputs();
  std::vector<landmarks::Face> faces;
  double cpu = 0, dec = 0;
  cv::Mat scratch;
  for (auto _ : state) {
    const double t0 = bench::thread_cpu_seconds();
    in.det->detect(in.bgr, &faces);
    cpu += bench::thread_cpu_seconds() - t0;
    dec += time_decode(in, &scratch);
  }
  report(state, cpu, dec, in);
}
BENCHMARK(BM_DetectWhole)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
