// model/chroma_restore.cpp — see model/chroma_restore.hpp.
#include "model/chroma_restore.hpp"

#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace mother::model {
namespace {

// Clamps every 8×8 block's DCT coefficients of `half` (samples, padded plane) to the
// quantisation intervals of `c`.
void project(const capture::JpegCoefficients::Component& c, cv::Mat* half) {
  float F[64];
  const int stride = int(half->step1());
  for (int by = 0; by < c.blocks_h; ++by)
    for (int bx = 0; bx < c.blocks_w; ++bx) {
      float* xb = half->ptr<float>(by * 8) + bx * 8;
      capture::dct8x8(xb, stride, F);
      F[0] -= 128.0f * 8;  // the level shift
      const float* kb = c.k.ptr<float>(by * 8) + bx * 8;
      const int ks = int(c.k.step1());
      for (int i = 0; i < 64; ++i) {
        const float q = c.q[i], k = kb[(i / 8) * ks + i % 8];
        F[i] = std::clamp(F[i], (k - 0.5f) * q, (k + 0.5f) * q);
      }
      F[0] += 128.0f * 8;
      capture::idct8x8(F, xb, stride);
    }
}

}  // namespace

cv::Mat guided_filter(const cv::Mat& x, const cv::Mat& guide, int radius, double eps, int border) {
  const cv::Size k(2 * radius + 1, 2 * radius + 1);
  auto box = [&](const cv::Mat& m) {
    cv::Mat y;
    cv::boxFilter(m, y, CV_32F, k, {-1, -1}, true, border);
    return y;
  };
  const cv::Mat mg = box(guide), mx = box(x);
  const cv::Mat cov = box(guide.mul(x)) - mg.mul(mx), var = box(guide.mul(guide)) - mg.mul(mg);
  const cv::Mat a = cov / (var + eps), b = mx - a.mul(mg);
  return box(a).mul(guide) + box(b);
}

bool ChromaRestoreOptions::check(std::string* why) const {
  std::string e;
  if (iterations < 0 || iterations > 20) e += "jpeg restore iterations not in 0..20; ";
  if (guide_radius_px < 1 || guide_radius_px > 3) e += "jpeg restore guide radius not in 1..3; ";
  if (!(guide_eps > 0)) e += "jpeg restore guide eps must be > 0; ";
  if (why) *why = e.empty() ? e : e.substr(0, e.size() - 2);
  return e.empty();
}

void restore_chroma(const capture::JpegCoefficients& jc, const ChromaRestoreOptions& o,
                    cv::Mat* bgr) {
  const int W = jc.width, H = jc.height;
  const cv::Mat y_full = jc.components[0].samples();
  cv::Mat planes[3];
  planes[0] = y_full(cv::Rect(0, 0, W, H));
  for (int ci = 1; ci < 3; ++ci) {
    const capture::JpegCoefficients::Component& c = jc.components[ci];
    const int fx = jc.max_h / c.h_samp, fy = jc.max_v / c.v_samp;
    const cv::Mat half = c.samples();
    cv::Mat x;
    if (fx == 1 && fy == 1) {
      x = half;
    } else {
      cv::resize(half, x, {half.cols * fx, half.rows * fy}, 0, 0, cv::INTER_LINEAR);
    }
    // The luma over the chroma's padded full-resolution extent (the planes' paddings differ).
    cv::Mat guide;
    cv::copyMakeBorder(y_full(cv::Rect(0, 0, std::min(W, x.cols), std::min(H, x.rows))), guide, 0,
                       std::max(0, x.rows - H), 0, std::max(0, x.cols - W), cv::BORDER_REPLICATE);
    for (int it = 0; it < o.iterations; ++it) {
      x = guided_filter(x, guide, o.guide_radius_px, o.guide_eps, cv::BORDER_REPLICATE);
      cv::Mat down, fixed, up;
      if (fx == 1 && fy == 1) {
        down = x;
      } else {
        cv::resize(x, down, half.size(), 0, 0, cv::INTER_AREA);
      }
      fixed = down.clone();
      project(c, &fixed);
      // The least change of x whose box average moves by (fixed − down): replicate it.
      cv::resize(fixed - down, up, x.size(), 0, 0, cv::INTER_NEAREST);
      x += up;
    }
    planes[ci] = x(cv::Rect(0, 0, W, H));
  }
  const cv::Mat cb = planes[1] - 128.0f, cr = planes[2] - 128.0f;
  const cv::Mat b = planes[0] + 1.772f * cb;
  const cv::Mat g = planes[0] - 0.344136f * cb - 0.714136f * cr;
  const cv::Mat r = planes[0] + 1.402f * cr;
  cv::Mat merged;
  cv::merge(std::vector<cv::Mat>{b, g, r}, merged);
  merged.convertTo(*bgr, CV_8UC3);  // rounds and saturates
}

base::Status decode_restored(capture::Decoder& dec, const capture::Frame& frame,
                                const ChromaRestoreOptions& options, cv::Mat* bgr) {
  base::Status s = dec.to_bgr(frame, bgr);
  if (!s.ok() || frame.fourcc != capture::kFourccMJPG || options.iterations == 0) return s;
  capture::JpegCoefficients jc;
  s = capture::read_jpeg_coefficients(frame, &jc);
  if (!s.ok()) return s;
  restore_chroma(jc, options, bgr);
  return s;
}

}  // namespace mother::model
