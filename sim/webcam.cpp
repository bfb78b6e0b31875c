#include "sim/webcam.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "sim/random.hpp"
#include "sim/raster.hpp"

namespace mother::sim {
namespace {

constexpr int kLutSize = 16384;
constexpr int kNormTable = 4096;  // N(0,1) quantiles, 12-bit index

uint64_t splitmix(uint64_t& s) { return splitmix64(s); }

double srgb(double l) { return l <= 0.0031308 ? 12.92 * l : 1.055 * std::pow(l, 1 / 2.4) - 0.055; }

// N(0,1) quantiles at (i + ½)/n: the table has exactly the normal shape.
const std::vector<float>& normal_table() {
  static const std::vector<float> t = [] {
    std::vector<float> q(kNormTable);
    for (int i = 0; i < kNormTable; ++i) {
      const double p = (i + 0.5) / kNormTable;
      double lo = -8, hi = 8;
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
      }
      q[i] = float(0.5 * (lo + hi));
    }
    return q;
  }();
  return t;
}

// A smooth per-pixel normal draw: Box–Muller from the pixel's own hash (the fixed pattern).
double pixel_normal(uint64_t seed, uint64_t i) {
  uint64_t s = seed * 0xD6E8FEB86659FD93ull ^ i * 0x9E3779B97F4A7C15ull;
  const double u1 = (double(splitmix(s) >> 11) + 0.5) / double(1ull << 53);
  const double u2 = double(splitmix(s) >> 11) / double(1ull << 53);
  return std::sqrt(-2 * std::log(u1)) * std::cos(2 * M_PI * u2);
}

}  // namespace

bool WebcamOptions::preset_options(const std::string& name, WebcamOptions* o) {
  WebcamOptions d;
  if (name == "clean") {
    d.enabled = false;
  } else if (name == "webcam") {
  } else if (name == "low_light") {
    // A dim room: 15 % of the light; the auto exposure opens to 33 ms and gain 2 and still ends
    // at half the brightness, with 0.25× the electrons: relative shot noise × 2, read noise × 4.
    d.light_scale = 0.15;
    d.exposure_ms = 33;
    d.gain = 2.0;
  } else if (name == "motion") {
    // A dimmer room the auto exposure answers with a long exposure (same brightness): blur.
    d.light_scale = 0.55;
    d.exposure_ms = 36;
    d.jpeg_quality = 50;
  } else {
    return false;
  }
  d.preset = name;
  *o = d;
  return true;
}

bool WebcamOptions::check(std::string* why) const {
  std::ostringstream e;
  auto in = [&](const char* key, double v, double lo, double hi) {
    if (!(v >= lo && v <= hi))
      e << "camera." << key << " " << v << " not in " << lo << ".." << hi << "; ";
  };
  in("light_scale", light_scale, 0.02, 4);
  in("exposure_ms", exposure_ms, 0.1, 1000);
  in("gain", gain, 1, 16);
  in("ae_drift", ae_drift, 0, 0.3);
  in("ae_period_s", ae_period_s, 1, 120);
  if (!(flicker_hz == 0 || flicker_hz == 50 || flicker_hz == 60))
    e << "camera.flicker_hz " << flicker_hz << " is not 0, 50 or 60; ";
  in("flicker_depth", flicker_depth, 0, 1);
  in("electrons_at_white", electrons_at_white, 100, 100000);
  in("read_noise_e", read_noise_e, 0, 50);
  in("prnu", prnu, 0, 0.1);
  in("dsnu_e", dsnu_e, 0, 50);
  for (double g : wb_gain) in("wb_gain", g, 0.5, 2);
  in("vignetting", vignetting, 0, 0.8);
  in("defocus_px", defocus_px, 0, 4);
  in("sharpen", sharpen, 0, 2);
  in("motion_step_px", motion_step_px, 0.2, 5);
  in("max_subframes", max_subframes, 1, 15);
  in("rolling_shutter_ms", rolling_shutter_ms, 0, 1000);
  in("jpeg_quality", jpeg_quality, 50, 95);
  if (seed == 0) e << "camera.seed must be > 0; ";
  if (e.tellp() == 0) return true;
  if (why) *why = e.str().substr(0, e.str().size() - 2);
  return false;
}

float ExposurePlan::weight(int k, double v, int rows) const {
  if (offsets_s.size() == 1) return 1.f;
  const double c = rows > 1 ? readout_s * (v / (rows - 1) - 0.5) : 0.0;
  const double a = std::max(c - exposure_s / 2, offsets_s[k] - slice_s / 2);
  const double b = std::min(c + exposure_s / 2, offsets_s[k] + slice_s / 2);
  return b > a ? float((b - a) / exposure_s) : 0.f;
}

ExposurePlan plan_exposure(const WebcamOptions& o, double fps, double motion_px) {
  ExposurePlan p;
  p.exposure_s = std::min(o.exposure_ms * 1e-3, 1 / fps);
  p.readout_s = std::min(o.rolling_shutter_ms * 1e-3, 1 / fps);
  const double span = p.exposure_s + p.readout_s;
  int k = 1;
  if (o.max_subframes > 1) {
    k = std::max(1, int(std::ceil(motion_px / o.motion_step_px - 1e-9)));
    // A rolling shutter needs every row's window to cover a few slices.
    if (p.readout_s > 0) k = std::max(k, int(std::ceil(3 * span / p.exposure_s)));
    k = std::min(k, o.max_subframes);
    if (k % 2 == 0) k = k + 1 <= o.max_subframes ? k + 1 : k - 1;  // odd: one slice at t = 0
  }
  p.slice_s = span / k;
  for (int i = 0; i < k; ++i)
    if (2 * i != k - 1) p.offsets_s.push_back(-span / 2 + (i + 0.5) * p.slice_s);
  p.offsets_s.push_back(0.0);  // last: the truth's depth buffers belong to the frame time
  return p;
}

double ae_drift_factor(const WebcamOptions& o, double t) {
  if (o.ae_drift <= 0) return 1;
  uint64_t s = o.seed * 0x2545F4914F6CDD1Dull + 99;
  const double w[3] = {0.6, 0.3, 0.1}, f[3] = {1, 2, 3.7};
  double v = 0;
  for (int j = 0; j < 3; ++j) {
    const double ph = 2 * M_PI * double(splitmix(s) >> 11) / double(1ull << 53);
    v += w[j] * std::sin(2 * M_PI * f[j] * t / o.ae_period_s + ph);
  }
  return 1 + o.ae_drift * v;
}

double flicker_factor(const WebcamOptions& o, double t0, double e) {
  if (o.flicker_hz <= 0 || o.flicker_depth <= 0) return 1;
  const double w = 2 * M_PI * 2 * o.flicker_hz;
  if (e * w < 1e-6) return 1 + o.flicker_depth * std::cos(w * t0);
  return 1 + o.flicker_depth * (std::sin(w * (t0 + e)) - std::sin(w * t0)) / (w * e);
}

WebcamSensor::WebcamSensor(const WebcamOptions& o, int width, int height, double cx, double cy,
                           double fps)
    : o_(o), w_(width), h_(height), fps_(fps) {
  const size_t n = size_t(w_) * h_;
  gain_.resize(3 * n);
  offset_.resize(3 * n);
  // Vignetting: 1 − share·(½ρ² + ½ρ⁴), ρ = distance from the principal point / its farthest
  // corner's: smooth, flat in the middle, exactly 1 − share in the farthest corner.
  double r2max = 0;
  for (double u : {-0.5, w_ - 0.5})
    for (double v : {-0.5, h_ - 0.5})
      r2max = std::max(r2max, (u - cx) * (u - cx) + (v - cy) * (v - cy));
  const double wb_bgr[3] = {o.wb_gain[2], o.wb_gain[1], o.wb_gain[0]};
  for (int v = 0; v < h_; ++v)
    for (int u = 0; u < w_; ++u) {
      const double r2 = ((u - cx) * (u - cx) + (v - cy) * (v - cy)) / r2max;
      const double vig = 1 - o.vignetting * (0.5 * r2 + 0.5 * r2 * r2);
      for (int c = 0; c < 3; ++c) {
        const size_t i = 3 * (size_t(v) * w_ + u) + c;
        gain_[i] = float(o.electrons_at_white * wb_bgr[c] * vig *
                         std::max(0.0, 1 + o.prnu * pixel_normal(o.seed, 2 * i)));
        offset_[i] = float(o.dsnu_e * pixel_normal(o.seed, 2 * i + 1));
      }
    }
  lut_.resize(kLutSize + 1);
  for (int i = 0; i <= kLutSize; ++i)
    lut_[i] = uint16_t(std::lround(std::clamp(srgb(double(i) / kLutSize), 0.0, 1.0) * 255 * 256));
}

void WebcamSensor::expose(float* lin, uint64_t seed, uint64_t frame, WorkerPool* pool,
                          cv::Mat* bgr) const {
  const std::vector<float>& nt = normal_table();
  const double t = double(frame) / fps_;
  const double e = std::min(o_.exposure_ms * 1e-3, 1 / fps_);
  const double r = std::min(o_.rolling_shutter_ms * 1e-3, 1 / fps_);
  const double k_frame = o_.light_scale * (o_.exposure_ms / 20.0) * ae_drift_factor(o_, t);
  const float to_lut = float(o_.gain / o_.electrons_at_white * kLutSize);
  const float read2 = float(o_.read_noise_e * o_.read_noise_e);
  bgr->create(h_, w_, CV_8UC3);
  const bool sharp = o_.sharpen > 0;
  cv::Mat enc;  // encoded values in grey levels, before the ISP's sharpening
  if (sharp) enc.create(h_, w_, CV_32FC3);
  const int rows_per = 16;
  auto task = [&](int k) {
    const int v0 = k * rows_per, v1 = std::min(h_, v0 + rows_per);
    for (int v = v0; v < v1; ++v) {
      // This row's exposure starts readout·(v/(H−1)) after the first row's.
      const double t0 = t - e / 2 + r * ((h_ > 1 ? double(v) / (h_ - 1) : 0.5) - 0.5);
      const float kr = float(k_frame * flicker_factor(o_, t0, e));
      uint64_t state =
          seed * 0x9E3779B97F4A7C15ull ^ (frame << 20) ^ uint64_t(v) ^ 0x5851F42D4C957F2Dull;
      splitmix(state);
      uint64_t bits = 0;
      int left = 0;
      const float* in = lin + size_t(v) * w_ * 3;
      const float* g = gain_.data() + size_t(v) * w_ * 3;
      const float* off = offset_.data() + size_t(v) * w_ * 3;
      uint8_t* out = bgr->ptr<uint8_t>(v);
      float* fo = sharp ? enc.ptr<float>(v) : nullptr;
      for (int i = 0; i < 3 * w_; ++i) {
        const float el = std::max(0.f, in[i] * kr * g[i]);
        if (left == 0) bits = splitmix(state), left = 5;
        const float nrm = nt[bits & (kNormTable - 1)];
        bits >>= 12;
        --left;
        const float en = el + std::sqrt(el + read2) * nrm + off[i];
        const float l = en * to_lut;
        const int q = l <= 0 ? 0 : l >= kLutSize ? kLutSize : int(l + 0.5f);
        if (sharp)
          fo[i] = lut_[q] * (1.f / 256);
        else
          out[i] = uint8_t(std::min(255, (lut_[q] + 128) >> 8));
      }
    }
  };
  const int tasks = (h_ + rows_per - 1) / rows_per;
  if (pool)
    pool->run(tasks, task);
  else
    for (int k = 0; k < tasks; ++k) task(k);
  if (!sharp) return;
  // The ISP's unsharp mask on the encoded image (after the noise: it sharpens the noise too).
  cv::Mat blur;
  cv::GaussianBlur(enc, blur, cv::Size(), 1.0, 0, cv::BORDER_REPLICATE);
  const float a = float(o_.sharpen);
  for (int v = 0; v < h_; ++v) {
    const float* p = enc.ptr<float>(v);
    const float* b = blur.ptr<float>(v);
    uint8_t* out = bgr->ptr<uint8_t>(v);
    for (int i = 0; i < 3 * w_; ++i)
      out[i] = uint8_t(std::clamp(int(p[i] + a * (p[i] - b[i]) + 0.5f), 0, 255));
  }
}

}  // namespace mother::sim
