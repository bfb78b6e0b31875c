// The webcam camera (sim/webcam.hpp) and the scene's realism: the clean preset keeps today's
// bytes, the noise grows as √signal, the fixed pattern belongs to the camera's seed, vignetting
// darkens the corners by its share, MJPEG quality orders the frame sizes, auto exposure drifts
// slowly, the occluder's truth flags, and bad values refused naming the key.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "capture/recording.hpp"
#include "sim/raster.hpp"
#include "sim/simulate.hpp"
#include "sim/webcam.hpp"

namespace mother::sim {
namespace {

namespace fs = std::filesystem;

fs::path tmpdir(const std::string& tag) {
  const fs::path d = fs::temp_directory_path() / ("mother_cam_" + tag + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

double to_linear(double v8) {
  const double s = v8 / 255;
  return s <= 0.04045 ? s / 12.92 : std::pow((s + 0.055) / 1.055, 2.4);
}

// A sensor with every effect off but the ones a test turns on.
WebcamOptions quiet_camera() {
  WebcamOptions o;
  o.electrons_at_white = 100000;
  o.read_noise_e = 0;
  o.prnu = 0;
  o.dsnu_e = 0;
  o.ae_drift = 0;
  o.vignetting = 0;
  o.sharpen = 0;
  o.wb_gain = {1, 1, 1};
  return o;
}

cv::Mat expose_flat(const WebcamOptions& o, double level, int w, int h, uint64_t frame) {
  WebcamSensor s(o, w, h, (w - 1) / 2.0, (h - 1) / 2.0, 25);
  std::vector<float> lin(size_t(w) * h * 3, float(level));
  cv::Mat bgr;
  s.expose(lin.data(), 7, frame, nullptr, &bgr);
  return bgr;
}

// Mean and variance of the decoded linear values of one channel.
void linear_stats(const cv::Mat& bgr, int c, double* mean, double* var) {
  double s = 0, s2 = 0;
  const size_t n = size_t(bgr.rows) * bgr.cols;
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols; ++x) {
      const double l = to_linear(bgr.at<cv::Vec3b>(y, x)[c]);
      s += l, s2 += l * l;
    }
  *mean = s / n;
  *var = s2 / n - *mean * *mean;
}

Scene load_text(const std::string& yaml, const std::string& tag, std::string* why = nullptr) {
  const fs::path d = tmpdir(tag);
  std::ofstream(d / "s.yaml") << yaml;
  Scene s;
  std::string w;
  const bool ok = load_scene((d / "s.yaml").string(), &s, &w);
  if (why) *why = ok ? "" : w;
  if (!why) {
    EXPECT_TRUE(ok) << w;
  }
  fs::remove_all(d);
  return s;
}

const char* kSmall =
    "name: t\nseed: 3\nrig: {size: [160, 120]}\nspeaker: {texture_size: 256}\n"
    "head_motion: {scale: 0}\n";

TEST(Camera, CleanPresetRendersTodaysBytes) {
  // The committed corpus fixture was rendered before the webcam existed: its first frame must
  // come out of the clean preset byte for byte (MJPEG payload included).
  Scene s;
  std::string why;
  ASSERT_TRUE(load_scene(std::string(MOTHER_SOURCE_DIR) + "/fixtures/scenes/corpus.yaml", &s, &why))
      << why;
  EXPECT_FALSE(s.rig.webcam.enabled);
  EXPECT_FALSE(s.rig.room.enabled || s.rig.gloss.enabled || s.rig.paper.enabled);
  capture::RecordingReader r;
  ASSERT_TRUE(r.open(std::string(MOTHER_SOURCE_DIR) + "/fixtures/corpus.mkv").ok());
  capture::Frame committed;
  ASSERT_TRUE(r.read(&committed).ok());
  FrameSimulator sim(s, 2);
  cv::Mat bgr;
  sim.render(0, &bgr, nullptr);
  capture::Frame f;
  encode_frame(bgr, s.rig.fourcc(), s.rig.sensor.jpeg_quality, &f);
  EXPECT_EQ(f.payload, committed.payload);
  // The same scene without its camera block is the webcam: not those bytes.
  Scene w = s;
  WebcamOptions::preset_options("webcam", &w.rig.webcam);
  cv::Mat wb;
  FrameSimulator(w, 2).render(0, &wb, nullptr);
  EXPECT_GT(cv::norm(wb, bgr, cv::NORM_L1) / bgr.total(), 1.0);
}

TEST(Camera, WebcamFramesDoNotDependOnTheThreadCount) {
  // Speech with head motion (sub-frame renders), the room, highlights and the sensor's noise.
  Scene s = load_text(
      "name: t\nseed: 3\nrig: {size: [160, 120]}\nspeaker: {texture_size: 256}\n"
      "head_motion: {scale: 3}\ncamera: {motion_step_px: 0.2}\n"
      "motion: {utterance: \"_ apa _\"}\n",
      "threads");
  ASSERT_TRUE(s.rig.webcam.enabled);
  cv::Mat a, b;
  FrameSimulator(s, 1).render(9, &a, nullptr);
  FrameSimulator(s, 2).render(9, &b, nullptr);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
}

TEST(Camera, HighlightsBreakTheLipsBluenessOnlyLocally) {
  // The project finds lips by blueness (b − max(r,g))/(r+g+b) ≥ 0.12. Wet highlights are white:
  // they may take some lip pixels below it, but most of the lips must stay blue.
  Scene s;
  std::string why;
  ASSERT_TRUE(load_scene(std::string(MOTHER_SOURCE_DIR) + "/fixtures/scenes/corpus.yaml", &s, &why))
      << why;
  s.rig.sensor.noise_sigma = 0;
  cv::Mat clean, glossy;
  FrameSimulator(s, 2).render(0, &clean, nullptr);  // [a]: open lips facing the key light
  s.rig.gloss.enabled = true;
  FrameSimulator(s, 2).render(0, &glossy, nullptr);
  auto blue = [](const cv::Vec3b& p) {
    const double b = p[0], g = p[1], r = p[2];
    return (b - std::max(r, g)) / std::max(1.0, r + g + b) >= 0.12;
  };
  int lips = 0, kept = 0, brighter = 0;
  for (int y = 0; y < clean.rows; ++y)
    for (int x = 0; x < clean.cols; ++x) {
      if (!blue(clean.at<cv::Vec3b>(y, x))) continue;
      ++lips;
      kept += blue(glossy.at<cv::Vec3b>(y, x));
      const cv::Vec3b a = clean.at<cv::Vec3b>(y, x), b = glossy.at<cv::Vec3b>(y, x);
      brighter += b[0] + b[1] + b[2] > a[0] + a[1] + a[2] + 30;
    }
  ASSERT_GT(lips, 500);
  // Measured: 1567 lip pixels, 1521 still blue, 29 brighter by > 30 grey levels.
  EXPECT_GT(kept, 0.85 * lips);  // mostly still blue
  EXPECT_LT(kept, lips);         // but some highlights break the threshold, as on real lips
  EXPECT_GT(brighter, 10);
}

TEST(Camera, ScenesWithoutACameraBlockGetTheWebcam) {
  const Scene s = load_text(std::string(kSmall) + "motion: {utterance: apa}\n", "default");
  EXPECT_TRUE(s.rig.webcam.enabled);
  EXPECT_EQ(s.rig.webcam.preset, "webcam");
  EXPECT_EQ(s.rig.sensor.jpeg_quality, 75);
  EXPECT_TRUE(s.rig.room.enabled && s.rig.gloss.enabled && s.rig.paper.enabled);
  const Scene q = load_text(std::string(kSmall) +
                                "camera: {preset: low_light, jpeg_quality: 60}\n"
                                "sensor: {jpeg_quality: 90}\nmotion: {utterance: apa}\n",
                            "override");
  EXPECT_EQ(q.rig.webcam.light_scale, 0.15);
  EXPECT_EQ(q.rig.sensor.jpeg_quality, 60);  // camera.* wins over sensor.*
  const Scene y =
      load_text(std::string(kSmall) + "camera: {format: YUYV}\nmotion: {utterance: apa}\n", "yuyv");
  EXPECT_EQ(y.rig.fourcc(), capture::kFourccYUYV);
}

TEST(Camera, NoiseGrowsAsTheSquareRootOfTheSignal) {
  WebcamOptions o = quiet_camera();
  o.electrons_at_white = 400;  // few electrons: the shot noise dominates the 8-bit steps
  double m1, v1, m2, v2;
  linear_stats(expose_flat(o, 0.05, 128, 128, 0), 1, &m1, &v1);
  linear_stats(expose_flat(o, 0.20, 128, 128, 0), 1, &m2, &v2);
  EXPECT_NEAR(m2 / m1, 4.0, 0.15);
  // Poisson: variance ∝ signal, σ ratio √4 = 2 (a signal-independent noise would give 1).
  EXPECT_NEAR(std::sqrt(v2 / v1), 2.0, 0.15);
  // And in electrons it is the signal itself: var · Q² ≈ Q · mean.
  EXPECT_NEAR(v2 * 400 * 400 / (m2 * 400), 1.0, 0.15);
  // Read noise adds in quadrature: 100 e of signal, σ √(100 + 20²) = 22.4 e instead of 10.
  o.electrons_at_white = 2000;
  o.read_noise_e = 20;
  double m0, v0;
  linear_stats(expose_flat(o, 0.05, 128, 128, 0), 1, &m0, &v0);
  EXPECT_NEAR(std::sqrt(v0) * 2000, std::sqrt(100.0 + 20 * 20), 2.0);
}

TEST(Camera, FixedPatternBelongsToTheCameraSeed) {
  WebcamOptions o = quiet_camera();
  o.prnu = 0.05;
  auto centred = [](const cv::Mat& m) {
    cv::Mat f;
    m.convertTo(f, CV_32F);
    return cv::Mat(f - cv::mean(f));
  };
  auto corr = [](const cv::Mat& a, const cv::Mat& b) {
    return a.dot(b) / std::sqrt(a.dot(a) * b.dot(b));
  };
  const cv::Mat a0 = centred(expose_flat(o, 0.3, 64, 64, 0));
  const cv::Mat a9 = centred(expose_flat(o, 0.3, 64, 64, 9));
  o.seed = 2;
  const cv::Mat b0 = centred(expose_flat(o, 0.3, 64, 64, 0));
  EXPECT_GT(corr(a0, a9), 0.9);            // the same camera, other frames: the same pattern
  EXPECT_LT(std::abs(corr(a0, b0)), 0.1);  // another camera: another one
  WebcamOptions p = o;
  WebcamSensor s1(o, 16, 16, 8, 8, 25), s2(p, 16, 16, 8, 8, 25);
  for (int i = 0; i < 16; ++i) EXPECT_EQ(s1.pattern_gain(i, i, 1), s2.pattern_gain(i, i, 1));
}

TEST(Camera, VignettingDarkensTheCornersByItsShare) {
  WebcamOptions o = quiet_camera();
  o.vignetting = 0.3;
  const cv::Mat m = expose_flat(o, 0.3, 101, 81, 0);  // principal point at (50, 40)
  const double centre = to_linear(m.at<cv::Vec3b>(40, 50)[1]);
  for (auto [x, y] : {std::pair{0, 0}, {100, 0}, {0, 80}, {100, 80}})
    EXPECT_NEAR(to_linear(m.at<cv::Vec3b>(y, x)[1]) / centre, 0.7, 0.02) << x << "," << y;
  // Halfway to the corner it has lost less than half of that (a smooth ρ² + ρ⁴ fall-off).
  const double half = to_linear(m.at<cv::Vec3b>(20, 25)[1]) / centre;
  EXPECT_GT(half, 0.9);
  EXPECT_LT(half, 0.97);
}

TEST(Camera, MjpegQualityOrdersTheFrameSizes) {
  Scene s =
      load_text(std::string(kSmall) + "motion: {postures: [{phoneme: a, frames: 1}]}\n", "mjpeg");
  FrameSimulator sim(s, 2);
  cv::Mat bgr;
  sim.render(0, &bgr, nullptr);
  size_t last = 0;
  for (int q : {50, 65, 80, 95}) {
    capture::Frame f;
    encode_frame(bgr, capture::kFourccMJPG, q, &f);
    EXPECT_GT(f.payload.size(), last) << "quality " << q;
    last = f.payload.size();
  }
}

TEST(Camera, AutoExposureDriftsSlowly) {
  WebcamOptions o;
  double lo = 1e9, hi = -1e9, step = 0;
  for (int i = 0; i < 500; ++i) {
    const double a = ae_drift_factor(o, i / 25.0), b = ae_drift_factor(o, (i + 1) / 25.0);
    lo = std::min(lo, a), hi = std::max(hi, a), step = std::max(step, std::abs(b - a));
  }
  EXPECT_GT(hi - lo, 0.03);                   // it does move over 20 s (±4 % amplitude)
  EXPECT_LE(hi - lo, 2 * o.ae_drift + 1e-9);  // within its amplitude
  EXPECT_LT(step, 0.005);                     // never by more than 0.5 % between frames
  // Through the sensor: the mean level follows, with bounded frame-to-frame steps.
  WebcamOptions q = quiet_camera();
  q.ae_drift = 0.04;
  double prev = -1, moved = 0;
  for (int f = 0; f < 60; f += 3) {
    double m, v;
    linear_stats(expose_flat(q, 0.2, 32, 32, f), 1, &m, &v);
    if (prev > 0) {
      EXPECT_LT(std::abs(m / prev - 1), 0.02) << f;
      moved += std::abs(m / prev - 1);
    }
    prev = m;
  }
  EXPECT_GT(moved, 0.002);
}

TEST(Camera, FlickerBeatsWithTheFrameRate) {
  WebcamOptions o;
  o.flicker_hz = 50;
  o.flicker_depth = 0.2;
  const double e = 0.004;
  // 100 Hz light at 25 fps: the same phase every frame (no beat).
  for (int i = 0; i < 5; ++i)
    EXPECT_NEAR(flicker_factor(o, i / 25.0, e), flicker_factor(o, 0, e), 1e-9);
  // At 30 fps: a 3-frame cycle, and the frames within it differ.
  EXPECT_NEAR(flicker_factor(o, 3 / 30.0, e), flicker_factor(o, 0, e), 1e-9);
  EXPECT_GT(std::abs(flicker_factor(o, 1 / 30.0, e) - flicker_factor(o, 0, e)), 0.05);
  // A whole number of light periods in the exposure averages it out.
  EXPECT_NEAR(flicker_factor(o, 0.0013, 0.02), 1.0, 1e-9);
}

TEST(Camera, ExposurePlanCoversEveryRowOnce) {
  WebcamOptions o;
  ExposurePlan still = plan_exposure(o, 25, 0.1);
  ASSERT_EQ(still.offsets_s.size(), 1u);
  ExposurePlan moving = plan_exposure(o, 25, 3.0);  // 3 px / 0.75 px → 4 → 5 (odd)
  ASSERT_EQ(moving.offsets_s.size(), 5u);
  EXPECT_EQ(moving.offsets_s.back(), 0.0);  // the truth's instant is rendered last
  o.rolling_shutter_ms = 25;
  const ExposurePlan rs = plan_exposure(o, 25, 0.0);
  EXPECT_GE(rs.offsets_s.size(), 3u);
  for (double v : {0.0, 100.0, 239.5, 479.0}) {
    double sum = 0;
    for (size_t k = 0; k < rs.offsets_s.size(); ++k) sum += rs.weight(int(k), v, 480);
    EXPECT_NEAR(sum, 1.0, 1e-5) << "row " << v;
  }
  // Top rows are exposed before bottom rows.
  EXPECT_GT(rs.weight(0, 0, 480), rs.weight(0, 479, 480));
}

TEST(Camera, OccluderTruthFlagsOnlyItsFrames) {
  // Clean camera (fast); the hand crosses the mouth over frames 2..5.
  Scene s = load_text(
      "name: t\nseed: 3\nrig: {size: [320, 240]}\nspeaker: {texture_size: 256}\n"
      "head_motion: {scale: 0}\ncamera: {preset: clean}\n"
      "occluder: {first_frame: 2, frames: 4}\n"
      "motion: {postures: [{phoneme: a, frames: 8}]}\n",
      "occ");
  FrameSimulator sim(s, 2);
  cv::Mat bgr;
  int hidden_lips = 0;
  for (int i = 0; i < 8; ++i) {
    TruthFrame t;
    sim.render(i, &bgr, &t);
    ASSERT_TRUE(t.hidden.has_value()) << i;
    if (i < 2 || i > 5) {
      EXPECT_TRUE(t.hidden->empty()) << "frame " << i;
      continue;
    }
    for (int k : *t.hidden) {
      EXPECT_FALSE(t.direct[k].has_value() && t.mirror[k].has_value()) << i << " point " << k;
      if (k >= 32 && k < 62) ++hidden_lips;
    }
  }
  EXPECT_GT(hidden_lips, 10);  // the sweep covers the lips for some frames
  // Without an occluder there is no `hidden` at all (other truths stay as they were).
  Scene n = load_text(std::string(kSmall) +
                          "camera: {preset: clean}\n"
                          "motion: {postures: [{phoneme: a, frames: 1}]}\n",
                      "noocc");
  TruthFrame t;
  FrameSimulator(n, 2).render(0, &bgr, &t);
  EXPECT_FALSE(t.hidden.has_value());
}

TEST(Camera, BadValuesAreRefusedNamingTheKey) {
  const std::string base = std::string(kSmall) + "motion: {utterance: apa}\n";
  const std::pair<const char*, const char*> cases[] = {
      {"camera: {gain: .nan}\n", "camera.gain"},
      {"camera: {jpeg_quality: 40}\n", "camera.jpeg_quality"},
      {"camera: {max_subframes: 2.5}\n", "camera.max_subframes"},
      {"camera: {preset: studio}\n", "camera.preset"},
      {"camera: {flicker_hz: 55}\n", "camera.flicker_hz"},
      {"camera: {wb_gain: [1, 1]}\n", "camera.wb_gain"},
      {"camera: {exposure: 3}\n", "camera.exposure"},
      {"camera: {exposure_ms: 60}\n", "camera.exposure_ms"},  // longer than a 40 ms frame
      {"room: {window_light: 9}\n", "room.window_light"},
      {"paper: {bend_mm: -1}\n", "paper.bend_mm"},
      {"gloss: {wet_power: .inf}\n", "gloss.wet_power"},
      {"occluder: {frames: 0}\n", "occluder.frames"},
  };
  for (const auto& [yaml, key] : cases) {
    std::string why;
    load_text(base + yaml, "bad", &why);
    EXPECT_NE(why.find(key), std::string::npos) << yaml << " → " << why;
  }
  // The program exits 2 with the key in its message.
  const fs::path d = tmpdir("badcli");
  std::ofstream(d / "b.yaml") << base << "camera: {vignetting: 0.95}\n";
  const std::string cmd = std::string(MOTHER_BIN) + " simulate " + (d / "b.yaml").string() +
                          " --out " + (d / "x.mkv").string() + " 2> " + (d / "err").string();
  const int rc = std::system(cmd.c_str());
  std::ifstream ef(d / "err");
  const std::string err((std::istreambuf_iterator<char>(ef)), {});
  EXPECT_TRUE(WIFEXITED(rc) && WEXITSTATUS(rc) == 2) << err;
  EXPECT_NE(err.find("camera.vignetting"), std::string::npos) << err;
  fs::remove_all(d);
}

}  // namespace
}  // namespace mother::sim
