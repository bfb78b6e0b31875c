// tests/capture/fake_v4l2_test_util.hpp — synthetic frames and helpers for the V4L2/fake tests.
#pragma once

#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <vector>

#include "capture/frame.hpp"
#include "capture/source.hpp"

namespace mother::capture::testing {

inline constexpr int64_t kFirstTs = 5'000'000;  // µs
inline constexpr int64_t kStepTs = 33'333;      // ≈ 30 fps
inline constexpr uint64_t kFirstSeq = 100;

// n MJPEG frames of distinct synthetic images (gradient + moving square).
inline std::vector<Frame> mjpeg_frames(int n, int w = 160, int h = 120) {
  std::vector<Frame> out;
  for (int i = 0; i < n; ++i) {
    cv::Mat img(h, w, CV_8UC3);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        img.at<cv::Vec3b>(y, x) = cv::Vec3b(uint8_t(x + i), uint8_t(y * 2), uint8_t(i * 7));
    cv::rectangle(img, cv::Rect((i * 5) % (w - 20), h / 3, 20, 20), cv::Scalar(255, 255, 255), -1);
    Frame f;
    f.sequence = kFirstSeq + uint64_t(i);
    f.timestamp_us = kFirstTs + i * kStepTs;
    f.fourcc = kFourccMJPG;
    f.width = w;
    f.height = h;
    cv::imencode(".jpg", img, f.payload);
    out.push_back(std::move(f));
  }
  return out;
}

// n YUYV frames of random bytes.
inline std::vector<Frame> yuyv_frames(int n, int w = 64, int h = 48) {
  std::mt19937 rng(1234);
  std::vector<Frame> out;
  for (int i = 0; i < n; ++i) {
    Frame f;
    f.sequence = kFirstSeq + uint64_t(i);
    f.timestamp_us = kFirstTs + i * kStepTs;
    f.fourcc = kFourccYUYV;
    f.width = w;
    f.height = h;
    f.stride = w * 2;
    f.payload.resize(size_t(w) * h * 2);
    for (auto& b : f.payload) b = uint8_t(rng());
    out.push_back(std::move(f));
  }
  return out;
}

// Reads until the stream stops (anything but Ok/timeout, or `max_timeouts` timeouts).
inline Status drain(FrameSource* src, std::vector<Frame>* frames, int timeout_ms = 1000,
                    int max_timeouts = 2) {
  Status s;
  int timeouts = 0;
  for (;;) {
    Frame f;
    s = src->next(&f, timeout_ms);
    if (s.ok()) {
      frames->push_back(std::move(f));
      continue;
    }
    if (s.is_timeout() && ++timeouts < max_timeouts) continue;
    return s;
  }
}

}  // namespace mother::capture::testing
