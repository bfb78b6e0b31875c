// Benchmarks of model/: the chroma restoration of an MJPEG frame against the plain decode of the
// same frame (the baseline: report the ratio). Frame: the corpus fixture's posture [a], 640×480,
// MJPEG q85 — what `mother measure` / `build-model` restores before measuring beads and lips.
//
//   build/bin/mother_bench_model
#include <benchmark/benchmark.h>

#include <cstdio>
#include <string>

#include "capture/decode.hpp"
#include "capture/jpeg_coefficients.hpp"
#include "capture/recording.hpp"
#include "model/chroma_restore.hpp"

namespace {

using namespace mother;

const capture::Frame& fixture_frame() {
  static const capture::Frame f = [] {
    capture::Frame fr;
    capture::RecordingReader reader;
    const std::string path = std::string(MOTHER_SOURCE_DIR) + "/fixtures/corpus.mkv";
    if (!reader.open(path).ok() || !reader.read(&fr).ok() || !reader.read(&fr).ok())
      std::fprintf(stderr, "model_bench: cannot read %s\n", path.c_str()), std::abort();
    return fr;
  }();
  return f;
}

void BM_DecodeMjpeg(benchmark::State& state) {
  capture::Decoder dec;
  cv::Mat bgr;
  for (auto _ : state) benchmark::DoNotOptimize(dec.to_bgr(fixture_frame(), &bgr));
}
BENCHMARK(BM_DecodeMjpeg)->Unit(benchmark::kMillisecond);

void BM_ReadJpegCoefficients(benchmark::State& state) {
  capture::JpegCoefficients jc;
  for (auto _ : state)
    benchmark::DoNotOptimize(capture::read_jpeg_coefficients(fixture_frame(), &jc));
}
BENCHMARK(BM_ReadJpegCoefficients)->Unit(benchmark::kMillisecond);

// Decode + coefficients + `iterations` rounds of restoration (decode_restored, as measure uses).
void BM_DecodeRestored(benchmark::State& state) {
  capture::Decoder dec;
  model::ChromaRestoreOptions o;
  o.iterations = int(state.range(0));
  cv::Mat bgr;
  for (auto _ : state)
    benchmark::DoNotOptimize(model::decode_restored(dec, fixture_frame(), o, &bgr));
}
BENCHMARK(BM_DecodeRestored)->Arg(0)->Arg(1)->Arg(3)->Arg(8)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
