// Per-frame decode cost of camera payloads, each beside a memcpy of the same payload bytes.
//
//   build-X/bin/mother_bench_decode [--benchmark_filter=720]
//
// Every benchmark reports `x_memcpy`: its CPU time per frame divided by that of a memcpy of the
// same payload bytes (measured in the same process), so the ratio is read off directly; and
// `x_memcpy_yuyv`, the ratio to a memcpy of the raw YUYV frame of that size (for MJPEG, whose
// payload is small, this is the meaningful one). MJPEG comes
// in two flavours: the flat test pattern, and the pattern with camera-like noise (sigma 6),
// which is what real frames cost (libjpeg's time grows with the entropy-coded data).
#include <benchmark/benchmark.h>

#include <cstring>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "bench/cpu_time.hpp"
#include "capture/decode.hpp"
#include "capture/test_pattern.hpp"

namespace mother::capture {
namespace {

Frame make_frame(uint32_t fourcc, int w, int h, bool noisy) {
  SourceOptions opt;
  opt.fourcc = noisy ? kFourccBGR3 : fourcc;
  opt.width = w;
  opt.height = h;
  std::unique_ptr<FrameSource> src;
  open_pattern_source("", opt, &src);
  src->start();
  Frame f;
  src->next(&f, 100);
  if (noisy) {  // MJPEG of a textured picture
    cv::Mat bgr(h, w, CV_8UC3, f.payload.data()), noise(h, w, CV_16SC3), out;
    cv::theRNG().state = 12345;
    cv::randn(noise, 0, 6);
    bgr.convertTo(out, CV_16SC3);
    out += noise;
    out.convertTo(bgr, CV_8UC3);
    std::vector<uint8_t> jpg;
    cv::imencode(".jpg", bgr, jpg, {cv::IMWRITE_JPEG_QUALITY, 85});
    f.payload = jpg;
    f.fourcc = kFourccMJPG;
    f.stride = 0;
  }
  return f;
}

// Seconds per memcpy of n bytes (cached per size).
double memcpy_seconds(size_t n) {
  static std::map<size_t, double> cache;
  auto it = cache.find(n);
  if (it != cache.end()) return it->second;
  std::vector<uint8_t> a(n, 1), b(n);
  const int reps = int(std::max<size_t>(50, (200u << 20) / std::max<size_t>(n, 1)));
  for (int i = 0; i < 10; ++i) std::memcpy(b.data(), a.data(), n);
  double t0 = bench::thread_cpu_seconds();
  for (int i = 0; i < reps; ++i) {
    std::memcpy(b.data(), a.data(), n);
    benchmark::ClobberMemory();
  }
  double s = (bench::thread_cpu_seconds() - t0) / reps;
  cache[n] = s;
  return s;
}

enum class Op { kMemcpy, kBgr, kGray };

void run(benchmark::State& state, uint32_t fourcc, Op op, bool noisy) {
  const int w = int(state.range(0)), h = int(state.range(1));
  Frame f = make_frame(fourcc, w, h, noisy);
  Decoder dec;
  cv::Mat out;
  std::vector<uint8_t> copy(f.payload.size());
  double t0 = bench::thread_cpu_seconds();
  for (auto _ : state) {
    if (op == Op::kMemcpy) {
      std::memcpy(copy.data(), f.payload.data(), f.payload.size());
      benchmark::ClobberMemory();
    } else {
      Status s = op == Op::kBgr ? dec.to_bgr(f, &out) : dec.to_gray(f, &out);
      if (!s.ok()) state.SkipWithError(s.message.c_str());
      benchmark::DoNotOptimize(out.data);
    }
  }
  double per = (bench::thread_cpu_seconds() - t0) / double(state.iterations());
  state.counters["x_memcpy"] = per / memcpy_seconds(f.payload.size());
  // Against a memcpy of the raw YUYV frame (w*h*2 bytes): the cost of simply moving the pixels.
  state.counters["x_memcpy_yuyv"] = per / memcpy_seconds(size_t(w) * h * 2);
  state.counters["payload_kB"] = f.payload.size() / 1024.0;
  state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(f.payload.size()));
}

void sizes(benchmark::internal::Benchmark* b) {
  b->Args({640, 480})->Args({1280, 720})->Unit(benchmark::kMicrosecond);
}

void BM_Memcpy_YUYV(benchmark::State& s) { run(s, kFourccYUYV, Op::kMemcpy, false); }
void BM_YUYV_to_BGR(benchmark::State& s) { run(s, kFourccYUYV, Op::kBgr, false); }
void BM_YUYV_to_gray(benchmark::State& s) { run(s, kFourccYUYV, Op::kGray, false); }
void BM_Memcpy_NV12(benchmark::State& s) { run(s, kFourccNV12, Op::kMemcpy, false); }
void BM_NV12_to_BGR(benchmark::State& s) { run(s, kFourccNV12, Op::kBgr, false); }
void BM_NV12_to_gray(benchmark::State& s) { run(s, kFourccNV12, Op::kGray, false); }
void BM_Memcpy_MJPEG_flat(benchmark::State& s) { run(s, kFourccMJPG, Op::kMemcpy, false); }
void BM_MJPEG_flat_to_BGR(benchmark::State& s) { run(s, kFourccMJPG, Op::kBgr, false); }
void BM_Memcpy_MJPEG_noisy(benchmark::State& s) { run(s, kFourccMJPG, Op::kMemcpy, true); }
void BM_MJPEG_noisy_to_BGR(benchmark::State& s) { run(s, kFourccMJPG, Op::kBgr, true); }
void BM_MJPEG_noisy_to_gray(benchmark::State& s) { run(s, kFourccMJPG, Op::kGray, true); }

BENCHMARK(BM_Memcpy_YUYV)->Apply(sizes);
BENCHMARK(BM_YUYV_to_BGR)->Apply(sizes);
BENCHMARK(BM_YUYV_to_gray)->Apply(sizes);
BENCHMARK(BM_Memcpy_NV12)->Apply(sizes);
BENCHMARK(BM_NV12_to_BGR)->Apply(sizes);
BENCHMARK(BM_NV12_to_gray)->Apply(sizes);
BENCHMARK(BM_Memcpy_MJPEG_flat)->Apply(sizes);
BENCHMARK(BM_MJPEG_flat_to_BGR)->Apply(sizes);
BENCHMARK(BM_Memcpy_MJPEG_noisy)->Apply(sizes);
BENCHMARK(BM_MJPEG_noisy_to_BGR)->Apply(sizes);
BENCHMARK(BM_MJPEG_noisy_to_gray)->Apply(sizes);

}  // namespace
}  // namespace mother::capture

BENCHMARK_MAIN();
