// Simulator speed: frames rendered per second at 640x480 (speaker pose, direct + mirror passes,
// composite, distortion warp, noise) and with MJPEG encoding, beside one cv::imencode as the
// baseline. Run: build-X/bin/mother_bench_sim
#include <benchmark/benchmark.h>

#include <opencv2/imgcodecs.hpp>

#include "sim/phonetics.hpp"
#include "sim/simulate.hpp"
#include "sim/speaker.hpp"

namespace {

using namespace mother::sim;

Scene bench_scene() {
  Scene s;
  std::string why;
  if (!load_scene(std::string(MOTHER_SOURCE_DIR) + "/fixtures/scenes/apa-ipi-upu.yaml", &s, &why)) {
    std::fprintf(stderr, "%s\n", why.c_str());
    std::abort();
  }
  return s;
}

void BM_RenderFrame(benchmark::State& state) {
  Scene s = bench_scene();
  FrameSimulator sim(s, int(state.range(0)));
  cv::Mat bgr;
  TruthFrame t;
  int i = 0;
  for (auto _ : state) sim.render(i++ % 169, &bgr, &t);
  state.counters["fps"] =
      benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RenderFrame)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// The virtual speaker alone: one pose() of the whole head (part of every rendered frame).
void BM_SpeakerPose(benchmark::State& state) {
  Speaker speaker{SpeakerOptions{}};
  const Articulators postures[] = {phoneme_target("a"), phoneme_target("i"), phoneme_target("u"),
                                   phoneme_target("p")};
  Mesh mesh;
  PointArray pts;
  int i = 0;
  for (auto _ : state) {
    speaker.pose(postures[i++ % 4], &mesh, &pts);
    benchmark::DoNotOptimize(mesh.positions.data());
  }
  state.counters["vertices"] = double(mesh.vertex_count());
}
BENCHMARK(BM_SpeakerPose)->Unit(benchmark::kMillisecond);

void BM_RenderAndEncodeMjpeg(benchmark::State& state) {
  Scene s = bench_scene();
  FrameSimulator sim(s, 2);
  cv::Mat bgr;
  TruthFrame t;
  mother::capture::Frame f;
  int i = 0;
  for (auto _ : state) {
    sim.render(i++ % 169, &bgr, &t);
    encode_frame(bgr, mother::capture::kFourccMJPG, 85, &f);
  }
  state.counters["fps"] =
      benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RenderAndEncodeMjpeg)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_CalibFrameWithTarget(benchmark::State& state) {
  Scene s;
  std::string why;
  if (!load_scene(std::string(MOTHER_SOURCE_DIR) + "/fixtures/scenes/calib.yaml", &s, &why))
    std::abort();
  FrameSimulator sim(s, 2);
  cv::Mat bgr;
  TruthFrame t;
  int i = 0;
  for (auto _ : state) sim.render(i++ % 75, &bgr, &t);
  state.counters["fps"] =
      benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_CalibFrameWithTarget)->Unit(benchmark::kMillisecond)->UseRealTime();

// The webcam presets' path (sim/webcam.hpp: room, highlights, sensor noise, sharpening, MJPEG
// q 75 encoding included): arg 0 the corpus (still head, held postures: one render per frame),
// arg 1 apa-ipi-upu (speech and head motion: sub-frame renders for the motion blur).
void BM_RenderWebcam(benchmark::State& state) {
  Scene s;
  std::string why;
  const char* name = state.range(0) == 0 ? "corpus" : "apa-ipi-upu";
  if (!load_scene(std::string(MOTHER_SOURCE_DIR) + "/fixtures/scenes/" + name + ".yaml", &s, &why))
    std::abort();
  WebcamOptions::preset_options("webcam", &s.rig.webcam);
  s.rig.room.enabled = s.rig.gloss.enabled = s.rig.paper.enabled = true;
  FrameSimulator sim(s, 2);
  cv::Mat bgr;
  TruthFrame t;
  mother::capture::Frame f;
  int i = 0;
  const int n = s.frame_count();
  for (auto _ : state) {
    sim.render(i++ % n, &bgr, &t);
    encode_frame(bgr, mother::capture::kFourccMJPG, s.rig.webcam.jpeg_quality, &f);
  }
  state.counters["fps"] =
      benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RenderWebcam)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ImencodeBaseline(benchmark::State& state) {
  Scene s = bench_scene();
  FrameSimulator sim(s, 2);
  cv::Mat bgr;
  sim.render(40, &bgr, nullptr);
  std::vector<uint8_t> buf;
  for (auto _ : state) cv::imencode(".jpg", bgr, buf, {cv::IMWRITE_JPEG_QUALITY, 85});
  state.counters["fps"] =
      benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ImencodeBaseline)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
