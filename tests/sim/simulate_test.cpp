// The render loop: determinism, sensor formats, AprilTags that decode like calib/ will decode
// them, CLI overrides and errors, labels.
#include "sim/simulate.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/imgproc.hpp>

#include "capture/recording.hpp"

extern "C" {
#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>
}

namespace mother::sim {
namespace {

namespace fs = std::filesystem;

Scene load(const std::string& name) {
  Scene s;
  std::string why;
  EXPECT_TRUE(load_scene(std::string(MOTHER_SOURCE_DIR) + "/fixtures/scenes/" + name, &s, &why))
      << why;
  return s;
}

fs::path tmpdir(const std::string& tag) {
  const fs::path d =
      fs::temp_directory_path() / ("mother_simtest_" + tag + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

int run(const std::string& args, std::string* err) {
  const std::string errf =
      (fs::temp_directory_path() / ("mother_err" + std::to_string(::getpid()))).string();
  const int rc = std::system((std::string(MOTHER_BIN) + " " + args + " 2> " + errf).c_str());
  std::ifstream f(errf);
  err->assign(std::istreambuf_iterator<char>(f), {});
  fs::remove(errf);
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

TEST(Simulate, SameSeedSameBytesWhateverTheThreads) {
  Scene s = load("apa-ipi-upu.yaml");
  s.head_motion.seed = 77;  // the head motion follows the scene seed unless pinned
  FrameSimulator a(s, 1), b(s, 2);
  cv::Mat ia, ib;
  TruthFrame ta, tb;
  a.render(40, &ia, &ta);
  b.render(40, &ib, &tb);
  ASSERT_EQ(ia.size(), cv::Size(640, 480));
  EXPECT_EQ(cv::norm(ia, ib, cv::NORM_INF), 0);
  capture::Frame fa, fb;
  encode_frame(ia, capture::kFourccMJPG, 85, &fa);
  encode_frame(ib, capture::kFourccMJPG, 85, &fb);
  EXPECT_EQ(fa.payload, fb.payload);
  for (int i = 0; i < kPointCount; ++i)
    EXPECT_EQ(ta.direct[i].has_value(), tb.direct[i].has_value());
  // Another seed: other noise, same picture underneath (σ = 2 per image, so the difference has
  // σ 2√2 before rounding and JPEG: mean |diff| ≈ 2.3 levels).
  s.seed = 999;
  FrameSimulator c(s, 2);
  cv::Mat ic;
  c.render(40, &ic, nullptr);
  const double diff = cv::norm(ia, ic, cv::NORM_L1) / double(ia.total() * 3);
  std::printf("mean |difference| of two noise draws: %.2f grey levels\n", diff);
  EXPECT_GT(diff, 1.5);
  EXPECT_LT(diff, 3.0);
  // Noise off: identical whatever the seed.
  s.rig.sensor.noise_sigma = 0;
  FrameSimulator d(s, 2);
  s.seed = 5;
  FrameSimulator e(s, 2);
  cv::Mat id, ie;
  d.render(3, &id, nullptr);
  e.render(3, &ie, nullptr);
  EXPECT_EQ(cv::norm(id, ie, cv::NORM_INF), 0);
}

// The lens blur (sensor.optics_blur_px) softens edges and keeps the light: the mean level stays,
// the gradients drop.
TEST(Simulate, OpticsBlurSoftensEdgesAndKeepsTheLight) {
  Scene s = load("apa-ipi-upu.yaml");
  s.rig.sensor.noise_sigma = 0;
  auto render = [&](double blur, cv::Mat* gray) {
    s.rig.sensor.optics_blur_px = blur;
    FrameSimulator f(s, 2);
    cv::Mat bgr;
    f.render(40, &bgr, nullptr);
    cv::cvtColor(bgr, *gray, cv::COLOR_BGR2GRAY);
  };
  auto sharpness = [](const cv::Mat& g) {
    cv::Mat dx, dy;
    cv::Sobel(g, dx, CV_32F, 1, 0);
    cv::Sobel(g, dy, CV_32F, 0, 1);
    return cv::mean(cv::abs(dx))[0] + cv::mean(cv::abs(dy))[0];
  };
  cv::Mat sharp, soft;
  render(0, &sharp);
  render(1, &soft);
  const double a = sharpness(sharp), b = sharpness(soft);
  std::printf("mean |gradient|: %.2f with a perfect lens, %.2f with 1 px of blur\n", a, b);
  EXPECT_LT(b, 0.85 * a);
  EXPECT_NEAR(cv::mean(soft)[0], cv::mean(sharp)[0], 0.3);
}

TEST(Simulate, YuyvMatchesOpenCvsDecoder) {
  cv::Mat bgr(48, 64, CV_8UC3);
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols; ++x)
      bgr.at<cv::Vec3b>(y, x) = cv::Vec3b(20 + 3 * x, 40 + 2 * y, 200 - 2 * x);
  std::vector<uint8_t> yuyv;
  bgr_to_yuyv(bgr, &yuyv);
  ASSERT_EQ(yuyv.size(), size_t(64 * 48 * 2));
  cv::Mat packed(48, 64, CV_8UC2, yuyv.data()), back;
  cv::cvtColor(packed, back, cv::COLOR_YUV2BGR_YUYV);
  cv::Mat diff;
  cv::absdiff(bgr, back, diff);
  double mx;
  cv::minMaxLoc(diff.reshape(1), nullptr, &mx);
  EXPECT_LE(mx, 6) << "BT.601 limited range round trip";
  EXPECT_LE(cv::mean(diff)[0], 2.0);
}

// Detects tag36h11 in a grey image; returns id → corners.
std::map<int, std::array<cv::Point2d, 4>> detect(const cv::Mat& gray) {
  apriltag_family_t* fam = tag36h11_create();
  apriltag_detector_t* td = apriltag_detector_create();
  apriltag_detector_add_family(td, fam);
  td->quad_decimate = 1;
  image_u8_t im{gray.cols, gray.rows, int(gray.step), gray.data};
  zarray_t* dets = apriltag_detector_detect(td, &im);
  std::map<int, std::array<cv::Point2d, 4>> out;
  for (int i = 0; i < zarray_size(dets); ++i) {
    apriltag_detection_t* d;
    zarray_get(dets, i, &d);
    if (d->hamming > 0) continue;
    for (int k = 0; k < 4; ++k) out[d->id][k] = cv::Point2d(d->p[k][0], d->p[k][1]);
  }
  apriltag_detections_destroy(dets);
  apriltag_detector_destroy(td);
  tag36h11_destroy(fam);
  return out;
}

TEST(Simulate, CalibrationTagsDecodeInBothViewsWhereTheLayoutSays) {
  Scene s = load("calib.yaml");
  FrameSimulator sim(s, 2);
  const Rig& rig = sim.rig();
  int direct_total = 0, mirror_total = 0;
  double sdx = 0, sdy = 0;
  int sn = 0;
  for (int frame : {0, 37, 60}) {
    cv::Mat bgr, gray;
    TruthFrame t;
    sim.render(frame, &bgr, &t);
    cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
    ASSERT_TRUE(t.camera_from_target.has_value());
    const Eigen::Matrix4d cft = *t.camera_from_target;
    auto corner = [&](const TargetTag& tag, int k, bool mirror) {
      Eigen::Vector3d x = (cft * tag.corners[k].homogeneous()).head<3>();
      if (mirror) x = rig.reflect(x);
      Eigen::Vector2d px;
      EXPECT_TRUE(rig.camera.project(x, &px));
      return px;
    };
    const ViewRect& dv = rig.direct;
    const auto direct = detect(gray(cv::Rect(dv.x, dv.y, dv.w, dv.h)).clone());
    const ViewRect& mv = rig.mirror_view;
    cv::Mat flipped;
    cv::flip(gray(cv::Rect(mv.x, mv.y, mv.w, mv.h)), flipped, 1);
    const auto mirror = detect(flipped);
    for (const TargetTag& tag : s.layout.tags) {
      if (direct.count(tag.id)) {
        EXPECT_EQ(tag.panel, "front") << tag.id;
        for (int k = 0; k < 4; ++k) {
          const Eigen::Vector2d e = corner(tag, k, false);
          const cv::Point2d& p = direct.at(tag.id)[k];
          // AprilTag puts pixel centres at +0.5 (its origin is the top-left pixel's corner);
          // OpenCV and our truth put them at integers.
          const double u = p.x - 0.5 + dv.x, v = p.y - 0.5 + dv.y;
          EXPECT_LT(std::hypot(u - e.x(), v - e.y()), 0.8) << "tag " << tag.id << " corner " << k;
          sdx += u - e.x(), sdy += v - e.y(), ++sn;
        }
        ++direct_total;
      }
      if (mirror.count(tag.id)) {
        EXPECT_EQ(tag.panel, "wing") << tag.id;
        for (int k = 0; k < 4; ++k) {
          const Eigen::Vector2d e = corner(tag, k, true);
          const cv::Point2d& p = mirror.at(tag.id)[k];
          // Flip back to full-frame OpenCV pixels (AprilTag's +0.5 convention, see above).
          const double u = mv.x + mv.w - 0.5 - p.x, v = p.y - 0.5 + mv.y;
          EXPECT_LT(std::hypot(u - e.x(), v - e.y()), 0.8) << "tag " << tag.id << " corner " << k;
        }
        ++mirror_total;
      }
    }
    EXPECT_GE(direct.size(), 3u) << "frame " << frame;
    EXPECT_GE(mirror.size(), 2u) << "frame " << frame;
  }
  // No bias left once the conventions agree.
  EXPECT_LT(std::abs(sdx / sn), 0.15);
  EXPECT_LT(std::abs(sdy / sn), 0.15);
  EXPECT_GE(direct_total, 9);
  EXPECT_GE(mirror_total, 6);
}

TEST(Simulate, CommandLineOverridesAndRecordingFields) {
  const fs::path d = tmpdir("cli");
  const std::string scene = std::string(MOTHER_SOURCE_DIR) + "/fixtures/scenes/corpus.yaml";
  std::string err;
  const std::string out = (d / "c.mkv").string(), truth = (d / "c.json").string(),
                    labels = (d / "c.yaml").string();
  ASSERT_EQ(run("simulate " + scene + " --out " + out + " --truth " + truth + " --labels " +
                    labels + " --frames 3 --size 320x240 --format YUYV --fps 30 --noise 0 --quiet",
                &err),
            0)
      << err;
  capture::RecordingReader r;
  ASSERT_TRUE(r.open(out).ok());
  EXPECT_EQ(r.info().fourcc, capture::kFourccYUYV);
  EXPECT_EQ(r.info().width, 320);
  EXPECT_EQ(r.info().height, 240);
  EXPECT_EQ(r.info().tags.count("simulated") ? r.info().tags.at("simulated") : "", "1");
  capture::Frame f;
  int n = 0;
  while (r.read(&f).ok()) {
    EXPECT_EQ(f.sequence, uint64_t(n));
    EXPECT_EQ(f.timestamp_us, 1000000 + int64_t(std::llround(n * 1e6 / 30)));
    EXPECT_EQ(f.payload.size(), size_t(320 * 240 * 2));
    ++n;
  }
  EXPECT_EQ(n, 3);
  std::ifstream lf(labels);
  const std::string ly((std::istreambuf_iterator<char>(lf)), {});
  EXPECT_NE(ly.find("- {name: \"a\", first_frame: 0, last_frame: 2, center: 1}"), std::string::npos)
      << ly;
  fs::remove_all(d);
}

TEST(Simulate, BadSceneExitsTwoNamingFileAndKey) {
  const fs::path d = tmpdir("bad");
  const std::string bad = (d / "bad.yaml").string();
  std::ofstream(bad) << "name: x\nrig: {fps: fast}\nmotion: {utterance: apa}\n";
  std::string err;
  EXPECT_EQ(run("simulate " + bad + " --out " + (d / "x.mkv").string(), &err), 2);
  EXPECT_NE(err.find(bad), std::string::npos) << err;
  EXPECT_NE(err.find("rig.fps"), std::string::npos) << err;
  std::ofstream(bad) << "name: x\nmotion: {utterance: apa}\nsensr: {noise_sigma: 3}\n";
  EXPECT_EQ(run("simulate " + bad + " --out " + (d / "x.mkv").string(), &err), 2);
  EXPECT_NE(err.find("sensr"), std::string::npos) << err;
  std::ofstream(bad) << "name: x\nmotion: {utterance: apa}\nsensor: {optics_blur_px: 3}\n";
  EXPECT_EQ(run("simulate " + bad + " --out " + (d / "x.mkv").string(), &err), 2);
  EXPECT_NE(err.find("optics blur 3 px not in 0..2"), std::string::npos) << err;
  std::ofstream(bad) << "name: x\nmotion: {utterance: abc}\n";
  EXPECT_EQ(run("simulate " + bad + " --out " + (d / "x.mkv").string(), &err), 2);
  EXPECT_NE(err.find("motion.utterance"), std::string::npos) << err;
  fs::remove_all(d);
}

TEST(Simulate, SceneLabelsCoverTheScripts) {
  std::vector<LabelSegment> segs, words;
  scene_labels(load("vcv.yaml"), &segs, &words);
  EXPECT_EQ(words.size(), 24u);
  EXPECT_EQ(words.front().name, "apa");
  EXPECT_EQ(words.back().name, "ulu");
  for (size_t i = 1; i < segs.size(); ++i)
    EXPECT_EQ(segs[i].first_frame, segs[i - 1].last_frame + 1);
  scene_labels(load("corpus.yaml"), &segs, &words);
  ASSERT_EQ(segs.size(), 34u);
  EXPECT_EQ(segs[10].name, "apa");
  EXPECT_EQ(segs[10].center, 31);
  const Scene ap = load("apa-ipi-upu.yaml");
  EXPECT_EQ(ap.frame_count(), 169);
  scene_labels(ap, &segs, &words);
  ASSERT_EQ(words.size(), 3u);
  EXPECT_EQ(words[1].name, "ipi");
}

TEST(Simulate, ArticulatorNamesMatchTheSceneParser) {
  // The scene parser sets articulators by name: its table must follow Articulators::names().
  const auto& names = Articulators::names();
  ASSERT_EQ(names.size(), 11u);
  Scene s;
  std::string why;
  const fs::path d = tmpdir("art");
  std::string yaml = "name: x\nmotion:\n  postures:\n    - {name: p, frames: 1, articulators: {";
  for (size_t i = 0; i < names.size(); ++i)
    yaml += (i ? ", " : "") + names[i] + ": " + std::to_string(0.1 * (i + 1));
  yaml += "}}\n";
  std::ofstream(d / "a.yaml") << yaml;
  ASSERT_TRUE(load_scene((d / "a.yaml").string(), &s, &why)) << why;
  const std::vector<float> v = s.postures[0].articulators.values();
  for (size_t i = 0; i < v.size(); ++i) EXPECT_NEAR(v[i], 0.1 * (i + 1), 1e-6) << names[i];
  fs::remove_all(d);
}

}  // namespace
}  // namespace mother::sim
