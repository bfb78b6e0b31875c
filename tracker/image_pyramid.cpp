// tracker/image_pyramid.cpp — see tracker/image_pyramid.hpp.
#include "tracker/image_pyramid.hpp"

#include <algorithm>
#include <vector>

namespace mother::tracker {

namespace {
// Reflect-101 index: −1 → 1, n → n − 2.
inline int reflect(int i, int n) { return i < 0 ? -i : i >= n ? 2 * n - 2 - i : i; }
}  // namespace

void sobel_3x3(const cv::Mat& grey, cv::Mat* gx, cv::Mat* gy) {
  const int W = grey.cols, H = grey.rows;
  gx->create(H, W, CV_32F);
  gy->create(H, W, CV_32F);
  if (W < 2 || H < 2) {
    gx->setTo(0), gy->setTo(0);
    return;
  }
  for (int y = 0; y < H; ++y) {
    const float* __restrict a = grey.ptr<float>(reflect(y - 1, H));
    const float* __restrict m = grey.ptr<float>(y);
    const float* __restrict c = grey.ptr<float>(reflect(y + 1, H));
    float* __restrict ox = gx->ptr<float>(y);
    float* __restrict oy = gy->ptr<float>(y);
    auto at = [&](int x) {  // one column, reflected at the borders
      const int l = reflect(x - 1, W), r = reflect(x + 1, W);
      ox[x] = ((a[r] - a[l]) + 2 * (m[r] - m[l]) + (c[r] - c[l])) * 0.125f;
      oy[x] = ((c[l] - a[l]) + 2 * (c[x] - a[x]) + (c[r] - a[r])) * 0.125f;
    };
    at(0);
    for (int x = 1; x < W - 1; ++x) {
      ox[x] = ((a[x + 1] - a[x - 1]) + 2 * (m[x + 1] - m[x - 1]) + (c[x + 1] - c[x - 1])) * 0.125f;
      oy[x] = ((c[x - 1] - a[x - 1]) + 2 * (c[x] - a[x]) + (c[x + 1] - a[x + 1])) * 0.125f;
    }
    at(W - 1);
  }
}

void pyr_down(const cv::Mat& src, cv::Mat* dst) {
  const int W = src.cols, H = src.rows, w = (W + 1) / 2, h = (H + 1) / 2;
  dst->create(h, w, CV_32F);
  // Vertical pass into one row of W floats per output row, then horizontal: [1 4 6 4 1] each,
  // 1/256 in all. The row is a thread-local buffer, grown once.
  thread_local std::vector<float> row;
  if (row.size() < size_t(W)) row.resize(size_t(W));
  for (int y = 0; y < h; ++y) {
    const int yc = 2 * y;
    const float* r0 = src.ptr<float>(reflect(yc - 2, H));
    const float* r1 = src.ptr<float>(reflect(yc - 1, H));
    const float* r2 = src.ptr<float>(std::min(yc, H - 1));
    const float* r3 = src.ptr<float>(reflect(yc + 1, H));
    const float* r4 = src.ptr<float>(reflect(yc + 2, H));
    for (int x = 0; x < W; ++x) row[size_t(x)] = (r0[x] + r4[x]) + 4 * (r1[x] + r3[x]) + 6 * r2[x];
    float* out = dst->ptr<float>(y);
    auto tap = [&](int x) { return row[size_t(reflect(x, W))]; };
    for (int x = 0; x < w; ++x) {
      const int xc = 2 * x;
      const float v =
          (xc >= 2 && xc + 2 < W)
              ? (row[size_t(xc - 2)] + row[size_t(xc + 2)]) +
                    4 * (row[size_t(xc - 1)] + row[size_t(xc + 1)]) + 6 * row[size_t(xc)]
              : (tap(xc - 2) + tap(xc + 2)) + 4 * (tap(xc - 1) + tap(xc + 1)) + 6 * tap(xc);
      out[x] = v * (1.0f / 256);
    }
  }
}

}  // namespace mother::tracker
