// Capture-path overhead per frame, each beside a memcpy of the same payload bytes (the floor any
// capture path pays once). Run: build/bin/mother_bench_capture
//   BM_Memcpy/<bytes>                 the baseline
//   BM_FakeV4l2Next/<fmt>/<w>/<h>      V4L2 source over the fake device: poll + DQBUF + copy + QBUF
//   BM_CaptureThread/<fmt>/<w>/<h>     the same through the capture thread + latest-wins slot,
//                                      consumer taking every frame it can (real time per frame)
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "capture/capture_thread.hpp"
#include "capture/fake_v4l2.hpp"

namespace mother::capture {
namespace {

Frame make_frame(uint32_t fourcc, int w, int h, uint64_t seq) {
  Frame f;
  f.fourcc = fourcc;
  f.width = w;
  f.height = h;
  f.sequence = seq;
  f.timestamp_us = 1000000 + int64_t(seq) * 40000;
  cv::Mat img(h, w, CV_8UC3);
  cv::randu(img, 0, 255);
  cv::GaussianBlur(img, img, cv::Size(9, 9), 3);  // camera-like content, JPEG-sized payloads
  if (fourcc == kFourccMJPG) {
    cv::imencode(".jpg", img, f.payload, {cv::IMWRITE_JPEG_QUALITY, 85});
  } else {
    f.stride = w * 2;
    f.payload.resize(size_t(w) * h * 2);
    for (size_t i = 0; i < f.payload.size(); ++i) f.payload[i] = uint8_t(img.data[i % img.total()]);
  }
  return f;
}

std::vector<Frame> make_frames(uint32_t fourcc, int w, int h) {
  std::vector<Frame> v;
  for (int i = 0; i < 8; ++i) v.push_back(make_frame(fourcc, w, h, i));
  return v;
}

uint32_t fourcc_arg(int64_t a) { return a == 0 ? kFourccYUYV : kFourccMJPG; }

void BM_Memcpy(benchmark::State& state) {
  std::vector<uint8_t> a(size_t(state.range(0)), 7), b(a.size());
  for (auto _ : state) {
    std::memcpy(b.data(), a.data(), a.size());
    benchmark::DoNotOptimize(b.data());
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(int64_t(state.iterations()) * state.range(0));
}
// YUYV 640x480, 1280x720, and a typical q85 MJPEG payload size.
BENCHMARK(BM_Memcpy)->Arg(640 * 480 * 2)->Arg(1280 * 720 * 2)->Arg(60000)->Arg(180000);

void BM_FakeV4l2Next(benchmark::State& state) {
  uint32_t fourcc = fourcc_arg(state.range(0));
  int w = int(state.range(1)), h = int(state.range(2));
  SourceOptions opt;
  opt.loop = true;
  std::unique_ptr<FrameSource> src;
  Status s = open_fake_source_from_frames(make_frames(fourcc, w, h), "bench", opt, &src);
  if (!s.ok() || !(s = src->start()).ok()) {
    state.SkipWithError(s.message.c_str());
    return;
  }
  Frame f;
  size_t bytes = 0;
  for (auto _ : state) {
    s = src->next(&f, 1000);
    if (!s.ok()) {
      state.SkipWithError(s.message.c_str());
      break;
    }
    bytes += f.payload.size();
  }
  src->stop();
  state.SetBytesProcessed(int64_t(bytes));
  state.counters["payload_bytes"] = double(f.payload.size());
}
BENCHMARK(BM_FakeV4l2Next)
    ->Args({0, 640, 480})
    ->Args({0, 1280, 720})
    ->Args({1, 640, 480})
    ->Args({1, 1280, 720});

void BM_CaptureThread(benchmark::State& state) {
  uint32_t fourcc = fourcc_arg(state.range(0));
  int w = int(state.range(1)), h = int(state.range(2));
  SourceOptions opt;
  opt.loop = true;
  std::unique_ptr<FrameSource> src;
  Status s = open_fake_source_from_frames(make_frames(fourcc, w, h), "bench", opt, &src);
  if (!s.ok()) {
    state.SkipWithError(s.message.c_str());
    return;
  }
  LatestSlot<Frame> slot;
  CaptureThread cap(std::move(src), &slot);
  if (!(s = cap.start()).ok()) {
    state.SkipWithError(s.message.c_str());
    return;
  }
  Frame f;
  for (auto _ : state) {
    if (!slot.take(&f, std::chrono::seconds(2))) {
      state.SkipWithError("no frame from the capture thread");
      break;
    }
  }
  cap.stop();
  CaptureStats st = cap.stats();
  // Frames the capture thread produced per consumed frame: >1 means capture outruns the consumer.
  state.counters["published_per_take"] = double(st.delivered) / double(state.iterations());
}
BENCHMARK(BM_CaptureThread)
    ->Args({0, 640, 480})
    ->Args({0, 1280, 720})
    ->Args({1, 640, 480})
    ->Args({1, 1280, 720})
    ->UseRealTime();

}  // namespace
}  // namespace mother::capture

BENCHMARK_MAIN();
