// sim/webcam.hpp — a camera that looks like a real webcam: what the `camera:` block of a scene
// sets. It turns the renderer's linear-light image (after the lens and the pixels' integration)
// into the 8-bit frame a mid-range USB webcam would send: photon shot noise and read noise,
// fixed-pattern noise, slow auto-exposure drift, mains flicker, white-balance error, vignetting;
// and it plans the exposure in time (motion blur, rolling shutter) for the frame simulator.
//
//   sim::WebcamOptions cam;                     // defaults: a mid-range USB webcam
//   std::string why;
//   if (!cam.check(&why)) die(why);             // names the key: "camera.jpeg_quality ..."
//   sim::WebcamSensor sensor(cam, 640, 480, /*cx=*/321.3, /*cy=*/238.2, /*fps=*/25);
//   std::vector<float> lin(640 * 480 * 3);      // linear BGR, 1.0 = white at the clean exposure
//   cv::Mat bgr;
//   sensor.expose(lin.data(), /*seed=*/31, /*frame=*/7, &pool, &bgr);
//   sim::ExposurePlan plan = sim::plan_exposure(cam, /*fps=*/25, /*motion_px=*/3.2);  // 5 renders
//
// Presets: `clean` (enabled = false: today's pipeline bit for bit — no webcam stage, flat walls,
// today's materials; the committed fixtures use it), `webcam` (the defaults below), `low_light`
// (15 % of the light, 33 ms, gain 2: half as bright, a quarter of the electrons: noisier, more
// motion blur), `motion` (a dimmer room answered by a 36 ms exposure, MJPEG q 50: blur and
// blocking). Keys given next to the preset override it.
//
// Sensor model (per pixel and channel, in linear light L, 1.0 = white at the clean exposure):
//   electrons e = L · light_scale · (exposure_ms / 20) · drift(t) · flicker(row, t)
//                 · vignetting(u, v) · wb[c] · electrons_at_white · (1 + prnu·N_px)
//   e' = Poisson-like e + √e·N(0,1)  (shot noise: σ grows as √signal) + read_noise_e·N(0,1)
//        + dsnu_e·N_px (offset)
//   output = sRGB(e' / electrons_at_white · gain), then the ISP's unsharp mask (`sharpen`, on
//   the encoded image: it sharpens the noise too), 8 bits.
// N_px are per-pixel normal draws fixed by `seed` (the fixed pattern: the same physical camera
// in every scene, whatever the scene seed); the temporal draws follow (scene seed, frame).
// So noise σ (in linear electrons) = √(e + read²): at mid grey (L 0.2 → sRGB 124) ≈ 2.5 grey
// levels with the defaults, more in the dark (the sRGB curve is steep there).
//
// Exposure in time: `exposure_ms` spans the frame time; the head's projected speed sets how
// many sub-frame renders are averaged (plan_exposure: one per `motion_step_px` of motion, odd,
// ≤ max_subframes). Sub-frame *poses* were chosen over blurring along the projected motion:
// they blur the lips' own motion (the jaw and lips move faster than the head while speaking),
// keep occlusions and silhouettes right (a head edge smears over the wall, which a gather blur
// along each pixel's own motion cannot do), and cost nothing when nothing moves (the corpus:
// one render per frame). With `rolling_shutter_ms` > 0 the rows are read out over that time
// (top first): each sub-frame is weighted per row by how much of that row's exposure it covers,
// and flicker is integrated per row (the bands real sensors show under mains light).
//
// Threads: WebcamSensor::expose() splits rows over the pool; every row draws its own noise from
// (seed, frame, row), so the bytes do not depend on the thread count.
// Pitfalls: auto exposure here is open-loop (a smooth function of time, not a feedback loop on the
// image mean): frames render in any order and give the same bytes. The flicker beat with the
// frame rate is exact: 50 Hz mains (100 Hz light) at 25 fps gives no beat, at 30 fps a 3-frame
// cycle. light_scale < 1 with gain 1 makes a darker image: raise gain to compensate, as an
// auto-exposure would, and the noise rises with it. sensor.noise_sigma (the clean pipeline's
// Gaussian noise) and sensor.blur_subframes / shutter do nothing here: this model replaces them.
// Cost (640×480, 2 shared cores, mother_bench_sim): BM_RenderWebcam 27 fps on the corpus (one
// render per frame), 19 fps on apa-ipi-upu (speech + head motion: sub-frame renders), against
// 31 fps for the clean render + MJPEG (BM_RenderAndEncodeMjpeg); each sub-frame is a full render.
#pragma once

#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace mother::sim {

class WorkerPool;

struct WebcamOptions {
  bool enabled = true;            // false = the clean preset: none of the below applies
  std::string preset = "webcam";  // what the defaults came from (clean, webcam, low_light, motion)
  uint64_t seed = 1;              // the camera's fixed pattern (one physical camera): 1..2⁶³
  // Light and exposure.
  double light_scale = 1.0;     // scene illuminance vs the clean render, 0.02..4
  double exposure_ms = 20;      // exposure time, 0.1 .. 1000/fps ms: longer = more blur
  double gain = 1.0;            // analog gain, 1..16: brightens, and multiplies the noise
  double ae_drift = 0.04;       // auto exposure's slow wander: relative amplitude, 0..0.3
  double ae_period_s = 7;       // its slowest period, 1..120 s (faster parts: 1/2, 1/3.7)
  double flicker_hz = 0;        // mains frequency (light flickers at twice it): 0 off, 50, 60
  double flicker_depth = 0.15;  // light modulation depth, 0..1 (LED/fluorescent: 0.05..0.3)
  // Sensor noise.
  double electrons_at_white = 2500;  // photo-electrons at L = 1 (unit gain), 100..100000;
                                     // lower = noisier (small pixels, cheap webcams ~1000..4000)
  double read_noise_e = 6;           // read noise σ, electrons, 0..50
  double prnu = 0.008;               // per-pixel gain σ (fixed pattern), relative, 0..0.1
  double dsnu_e = 2.5;               // per-pixel offset σ (fixed pattern), electrons, 0..50
  // Colour and optics.
  std::array<double, 3> wb_gain{1.05, 1.0, 0.94};  // white-balance error, RGB multipliers 0.5..2
  double vignetting = 0.28;  // share of light lost in the image corners, 0..0.8 (smooth ρ²+ρ⁴)
  double defocus_px = 0.55;  // focus blur σ, output px, 0..4, added in quadrature to
                             // sensor.optics_blur_px (webcam lenses are fixed-focus)
  double sharpen = 0.35;     // the ISP's unsharp mask amount, 0..2 (halos at edges)
  // Motion.
  double motion_step_px = 0.75;   // one sub-frame render per this much projected motion, 0.2..5
  int max_subframes = 7;          // 1..15 (1: no motion blur); cost ∝ sub-frames rendered
  double rolling_shutter_ms = 0;  // readout time top → bottom row, 0 (global shutter) .. 1000/fps
  // Encoding (copied into rig.sensor by the scene parser).
  int jpeg_quality = 75;  // MJPEG quality, 50..95: lower = smaller frames, more blocking
  bool yuyv = false;      // YUYV 4:2:2 instead of MJPEG

  // Range checks; *why names the key ("camera.gain 20 not in 1..16").
  bool check(std::string* why) const;
  // Sets the options of a named preset; false for an unknown name.
  static bool preset_options(const std::string& name, WebcamOptions* out);
};

// Sub-frame times of one exposure and their per-row weights.
struct ExposurePlan {
  std::vector<double> offsets_s;  // sub-frame times from the frame time, s; the last is 0
  double exposure_s = 0, readout_s = 0, slice_s = 0;
  // Weight of sub-frame k in output row v (of `rows`): the share of that row's exposure window
  // [c_v − e/2, c_v + e/2], c_v = readout·(v/(rows−1) − ½), covered by the sub-frame's slice.
  // Sums to 1 over k for every row.
  float weight(int k, double v, int rows) const;
};

// motion_px: the largest projected displacement (px) of the scene's moving points across the
// whole exposure + readout span.
ExposurePlan plan_exposure(const WebcamOptions& o, double fps, double motion_px);

// Auto exposure drift × flicker are separate so tests can see each.
double ae_drift_factor(const WebcamOptions& o, double t_s);
// Mean light over [t0, t0 + e] under flicker (1 + depth·cos(2π·2f·t)).
double flicker_factor(const WebcamOptions& o, double t0_s, double e_s);

class WebcamSensor {
 public:
  // Output size W×H; (cx, cy) the principal point (the vignetting's centre), px.
  WebcamSensor(const WebcamOptions& o, int width, int height, double cx, double cy, double fps);
  // lin: linear BGR, width·height·3 floats, row-major (modified: sharpening works in place).
  void expose(float* lin, uint64_t seed, uint64_t frame, WorkerPool* pool, cv::Mat* bgr) const;
  // The per-pixel fixed pattern (gain, offset in electrons) of channel c: tests look at it.
  float pattern_gain(int u, int v, int c) const { return gain_[3 * (size_t(v) * w_ + u) + c]; }

 private:
  WebcamOptions o_;
  int w_, h_;
  double fps_;
  std::vector<float> gain_;    // per pixel and channel: vignetting · wb · (1 + prnu N) · e_white
  std::vector<float> offset_;  // dsnu, electrons
  std::vector<uint16_t> lut_;  // linear [0, 1] → 8.8 sRGB
};

}  // namespace mother::sim
