// Natural scenes (no beads, the speaker's own lip colour) and the camera without a mirror (the
// natural issue), and the guard that the default path still renders the bytes it rendered
// before them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <string>

#include "sim/simulate.hpp"
#include "sim/speaker_params.hpp"

namespace mother::sim {
namespace {

using json = nlohmann::json;
namespace fs = std::filesystem;

Scene fixture(const std::string& name) {
  Scene s;
  std::string why;
  EXPECT_TRUE(load_scene(std::string(MOTHER_SOURCE_DIR) + "/fixtures/scenes/" + name, &s, &why))
      << why;
  return s;
}

// What `mother simulate --size WxH` does to a scene.
void resize(Scene* s, int w, int h) {
  const double sx = double(w) / s->rig.camera.width;
  s->rig.camera = s->rig.camera.resized(w, h);
  if (s->rig.mirror.inner_edge_u >= 0) s->rig.mirror.inner_edge_u *= sx;
  s->rig.direct = {};
  s->rig.mirror_view = {};
}

uint64_t fnv1a(const void* data, size_t n, uint64_t h = 0xcbf29ce484222325ull) {
  const auto* p = static_cast<const uint8_t*>(data);
  for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 0x100000001b3ull;
  return h;
}

// Another speaker, 36 beads, the webcam preset (room, gloss, sensor), head motion: every drawn
// parameter and the webcam path.
const char* kWebcamSpeaker =
    "name: golden-webcam\nseed: 5\nrig: {size: [320, 240]}\n"
    "speaker: {id: 1001, beads_count: 36, texture_size: 512}\n"
    "head_motion: {scale: 1}\nmotion: {utterance: \"_ apa _\"}\n";

Scene from_text(const std::string& text, const std::string& tag) {
  const std::string path = ::testing::TempDir() + "/natural_" + tag + ".yaml";
  FILE* f = std::fopen(path.c_str(), "w");
  std::fputs(text.c_str(), f);
  std::fclose(f);
  Scene s;
  std::string why;
  EXPECT_TRUE(load_scene(path, &s, &why)) << why;
  return s;
}

// The default path renders the bytes it rendered before natural speakers and the camera
// without a mirror existed: these hashes were recorded from the unmodified code (commit
// c2976ab) at 320x240. A clean fixture (the base speaker, beads, make-up, mirror) and a webcam
// scene of another speaker (every drawn parameter, the bead layout, the webcam path, the
// truth's `speaker` object). If one changes, a default render changed: find out why before
// updating it.
TEST(NaturalGolden, DefaultPathRendersTheBytesOfBefore) {
  Scene a = fixture("apa-ipi-upu.yaml");
  resize(&a, 320, 240);
  Scene w = from_text(kWebcamSpeaker, "golden");
  struct Expected {
    Scene* scene;
    uint64_t frame0, frame60, truth;
  };
  const Expected expected[] = {
      {&a, 0x2e8b5de9235297a0ull, 0x7f3f414ce801a7e8ull, 0xc1bfa4fbdf6ebd27ull},
      {&w, 0x6fda43c4f06bc8edull, 0x2312ceb7ca2519bfull, 0x8744db1bfebfbb63ull},
  };
  for (const Expected& e : expected) {
    FrameSimulator sim(*e.scene, 2);
    TruthWriter truth(sim.rig(), e.scene->name, e.scene->seed, std::nullopt);
    truth.set_speaker(sim.speaker());
    uint64_t h[2];
    for (int k = 0; k < 2; ++k) {
      cv::Mat bgr;
      TruthFrame t;
      sim.render(k * 60, &bgr, &t);
      truth.add(t);
      h[k] = fnv1a(bgr.data, bgr.total() * 3);
    }
    const std::string j = truth.to_json();
    EXPECT_EQ(h[0], e.frame0) << e.scene->name << " frame 0";
    EXPECT_EQ(h[1], e.frame60) << e.scene->name << " frame 60";
    EXPECT_EQ(fnv1a(j.data(), j.size()), e.truth) << e.scene->name << " truth";
  }
}

// --- Colour tests, on the 8-bit sRGB frame (what a recording holds) ---------------------------
// Bead green: the beads' albedo is (0.05, 0.6, 0.1) linear, (63, 203, 89) in sRGB; lit or
// shaded, G stays far above R and B. Skin (R > G > B), the grey walls and the mirror's slight
// green tint (G/R = 1.04) never come within 40 levels of that.
bool bead_green(const cv::Vec3b& bgr) { return bgr[1] > bgr[2] + 40 && bgr[1] > bgr[0] + 40; }
// Make-up blue: the project's lip measurement threshold, blueness (b − max(r,g))/(r+g+b) ≥
// 0.12, on pixels bright enough (r+g+b ≥ 90) for the sensor noise (σ 2) not to make a dark
// mouth-cavity pixel look blue.
bool makeup_blue(const cv::Vec3b& bgr) {
  const int b = bgr[0], g = bgr[1], r = bgr[2], sum = r + g + b;
  return sum >= 90 && (b - std::max(r, g)) >= 0.12 * sum;
}
// Skin-like: clearly warm (what the face shows and the walls do not).
bool warm(const cv::Vec3b& bgr) { return bgr[2] >= 50 && bgr[2] > bgr[0] + 20; }

int count(const cv::Mat& bgr, bool (*test)(const cv::Vec3b&), int x0 = 0, int x1 = -1) {
  if (x1 < 0) x1 = bgr.cols;
  int n = 0;
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = x0; x < x1; ++x) n += test(bgr.at<cv::Vec3b>(y, x));
  return n;
}

// Lips (between the outer and inner contours, truth pixels of the direct view) and a ring of
// skin round them, 2..6 px out (at 320x240 the mouth is ~30 px wide).
struct MouthRegions {
  cv::Mat lips, skin;
};
MouthRegions mouth_regions(const TruthFrame& t, const cv::Size& size) {
  auto poly = [&](std::initializer_list<int> idx) {
    std::vector<cv::Point> p;
    for (int i : idx)
      if (t.direct[size_t(kDefaultBeads + i - 1)])  // L01 is point kDefaultBeads
        p.emplace_back(int(std::lround(t.direct[size_t(kDefaultBeads + i - 1)]->x())),
                       int(std::lround(t.direct[size_t(kDefaultBeads + i - 1)]->y())));
    return p;
  };
  const std::vector<cv::Point> outer = poly({1, 3, 4, 5, 6, 7, 8, 9, 2, 14, 13, 12, 11, 10});
  const std::vector<cv::Point> inner = poly({1, 15, 16, 17, 18, 19, 2, 24, 23, 22, 21, 20});
  MouthRegions r;
  cv::Mat o = cv::Mat::zeros(size, CV_8U), in = cv::Mat::zeros(size, CV_8U);
  // A turned head hides a corner or two; the contour of the others is still the mouth's.
  EXPECT_GE(outer.size(), 10u);
  cv::fillPoly(o, std::vector<std::vector<cv::Point>>{outer}, 255);
  if (inner.size() >= 8u) cv::fillPoly(in, std::vector<std::vector<cv::Point>>{inner}, 255);
  cv::Mat k3 = cv::getStructuringElement(cv::MORPH_ELLIPSE, {3, 3});
  cv::Mat eroded, in_d, near, far;
  cv::erode(o, eroded, k3);
  cv::dilate(in, in_d, k3);
  r.lips = eroded & ~in_d;
  cv::dilate(o, near, cv::getStructuringElement(cv::MORPH_ELLIPSE, {5, 5}));
  cv::dilate(o, far, cv::getStructuringElement(cv::MORPH_ELLIPSE, {13, 13}));
  r.skin = far & ~near;
  return r;
}

// Median redness (R − G)/(R + G + B) — red against green, the opponent axis that tells lips
// from skin (CIELAB's a*, roughly) — and median luma of the masked pixels. Medians: the wet
// highlight on the upper lip is white and covers a fifth of it.
void median_colour(const cv::Mat& bgr, const cv::Mat& mask, double* redness, double* luma) {
  std::vector<double> red, y;
  for (int v = 0; v < bgr.rows; ++v)
    for (int u = 0; u < bgr.cols; ++u) {
      if (!mask.at<uint8_t>(v, u)) continue;
      const cv::Vec3b c = bgr.at<cv::Vec3b>(v, u);
      red.push_back((c[2] - c[1]) / std::max(1.0, double(c[0] + c[1] + c[2])));
      y.push_back(0.114 * c[0] + 0.587 * c[1] + 0.299 * c[2]);
    }
  ASSERT_GT(red.size(), 20u);
  std::nth_element(red.begin(), red.begin() + red.size() / 2, red.end());
  std::nth_element(y.begin(), y.begin() + y.size() / 2, y.end());
  *redness = red[red.size() / 2];
  *luma = y[y.size() / 2];
}

TEST(Natural, NoBeadGreenNoMakeupBlueAndLipsRedderThanTheSkin) {
  Scene beaded = fixture("apa-ipi-upu.yaml"), natural = fixture("natural-apa-ipi-upu.yaml");
  EXPECT_TRUE(beaded.speaker.beads && beaded.speaker.lip_makeup);
  EXPECT_TRUE(natural.speaker.natural());
  resize(&beaded, 320, 240);
  resize(&natural, 320, 240);
  cv::Mat a, b;
  TruthFrame ta, tb;
  FrameSimulator(beaded, 2).render(25, &a, &ta);  // the first [a]: lips apart
  FrameSimulator(natural, 2).render(25, &b, &tb);
  // The control: the same frame with beads and make-up has both colours.
  const int green_a = count(a, bead_green), blue_a = count(a, makeup_blue);
  const int green_b = count(b, bead_green), blue_b = count(b, makeup_blue);
  std::printf("bead-green / make-up-blue pixels: beaded %d / %d, natural %d / %d\n", green_a,
              blue_a, green_b, blue_b);
  EXPECT_GT(green_a, 60);
  EXPECT_GT(blue_a, 100);
  EXPECT_EQ(green_b, 0);
  EXPECT_EQ(blue_b, 0);
  // The truth keeps every point where it was: natural and beaded heads share them.
  ASSERT_EQ(ta.points_in_head.size(), tb.points_in_head.size());
  for (size_t i = 0; i < ta.points_in_head.size(); ++i)
    EXPECT_EQ(ta.points_in_head[i], tb.points_in_head[i]) << i;
  // Lips redder than the skin round them, and only a little darker: a low-contrast border.
  // The base speaker and two others (one of the darkest skins drawn, 1003, and a light one).
  for (int64_t id : {0, 1003, 1005}) {
    Scene n = natural;
    n.speaker.id = id;
    cv::Mat img;
    TruthFrame t;
    FrameSimulator(n, 2).render(25, &img, &t);
    EXPECT_EQ(count(img, bead_green), 0) << id;
    EXPECT_EQ(count(img, makeup_blue), 0) << id;
    const MouthRegions m = mouth_regions(t, img.size());
    double lip_red, lip_y, skin_red, skin_y;
    median_colour(img, m.lips, &lip_red, &lip_y);
    median_colour(img, m.skin, &skin_red, &skin_y);
    std::printf("speaker %ld, natural lips: redness %.3f luma %.1f; skin round them: %.3f %.1f\n",
                long(id), lip_red, lip_y, skin_red, skin_y);
    EXPECT_GT(lip_red, skin_red + 0.02) << id;  // 1003: +0.032, the base +0.06
    EXPECT_GT(lip_y, 0.55 * skin_y) << id;
    EXPECT_LT(lip_y, 1.0 * skin_y) << id;
  }
}

TEST(Natural, LipColourIsDrawnPerSpeakerInTheDocumentedRange) {
  EXPECT_EQ(SpeakerParams::draw(0).natural_lip_rgb, Eigen::Vector3f(0.432f, 0.148f, 0.14f));
  auto redness = [](const Eigen::Vector3f& c) { return c.x() / c.sum(); };
  std::set<float> reds;
  for (int64_t id = 1; id <= 300; ++id) {
    const SpeakerParams p = SpeakerParams::draw(id);
    const Eigen::Vector3f skin = p.skin_rgb.cast<float>();
    const Eigen::Vector3f f = p.natural_lip_rgb.cwiseQuotient(skin);
    EXPECT_TRUE(f.x() >= 0.60f - 1e-5f && f.x() <= 0.85f + 1e-5f) << id << " r " << f.x();
    EXPECT_TRUE(f.y() >= 0.30f - 1e-5f && f.y() <= 0.45f + 1e-5f) << id << " g " << f.y();
    EXPECT_TRUE(f.z() >= 0.36f - 1e-5f && f.z() <= 0.54f + 1e-5f) << id << " b " << f.z();
    EXPECT_GT(redness(p.natural_lip_rgb), redness(skin)) << id;
    reds.insert(p.natural_lip_rgb.x());
  }
  EXPECT_GT(reds.size(), 290u);  // one colour per speaker, not a constant
}

TEST(Natural, SceneSwitchAndItsErrors) {
  Scene s = from_text("name: n\nspeaker: {natural: true}\nmotion: {utterance: \"_ a _\"}\n", "sw");
  EXPECT_TRUE(s.speaker.natural());
  Scene off =
      from_text("name: n\nspeaker: {natural: false}\nmotion: {utterance: \"_ a _\"}\n", "sw_off");
  EXPECT_TRUE(off.speaker.beads && off.speaker.lip_makeup);
  for (const char* bad :
       {"speaker: {natural: true, beads: true}\n", "speaker: {natural: true, lip_makeup: true}\n",
        "speaker: {natural: 3}\n", "camera: {mirror: 7}\n"}) {
    const std::string path = ::testing::TempDir() + "/natural_bad.yaml";
    FILE* f = std::fopen(path.c_str(), "w");
    std::fprintf(f, "name: n\n%smotion: {utterance: \"_ a _\"}\n", bad);
    std::fclose(f);
    Scene t;
    std::string why;
    EXPECT_FALSE(load_scene(path, &t, &why)) << bad;
    EXPECT_NE(why.find(std::string(bad).substr(0, std::string(bad).find(':'))), std::string::npos)
        << why;
  }
  // speaker.natural with explicit false beads / make-up is consistent, not refused.
  Scene ok = from_text(
      "name: n\nspeaker: {natural: true, beads: false}\nmotion: {utterance: \"_ a _\"}\n", "ok");
  EXPECT_TRUE(ok.speaker.natural());
}

// Renders `frames` frames of `scene` through simulate() (the recording, truth and labels
// `mother simulate` writes) and returns the truth JSON and the labels text.
void simulate_files(const Scene& scene, const std::string& tag, json* truth, std::string* labels) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("natural_" + tag);
  fs::create_directories(dir);
  SimulateOptions o;
  o.out = (dir / "x.mkv").string();
  o.truth = (dir / "x.truth.json").string();
  o.labels = (dir / "x.labels.yaml").string();
  std::string why;
  ASSERT_TRUE(simulate(scene, o, nullptr, &why)) << why;
  std::ifstream t(o.truth), l(o.labels);
  *truth = json::parse(t);
  labels->assign(std::istreambuf_iterator<char>(l), {});
  fs::remove_all(dir);
}

TEST(Natural, TruthAndLabelsAreWrittenAsBeforeWithTheBeadsFlagged) {
  Scene natural = fixture("natural-apa-ipi-upu.yaml"), beaded = fixture("apa-ipi-upu.yaml");
  for (Scene* s : {&natural, &beaded}) {
    resize(s, 160, 120);
    s->speaker.texture_size = 256;
    s->frames = 2;
  }
  json tn, tb;
  std::string ln, lb;
  simulate_files(natural, "truth_n", &tn, &ln);
  simulate_files(beaded, "truth_b", &tb, &lb);
  // Flags only when natural: a beaded truth keeps its keys (and bytes, NaturalGolden).
  EXPECT_EQ(tn.value("beads_visible", true), false);
  EXPECT_EQ(tn.value("lip_makeup", true), false);
  ASSERT_TRUE(tn.contains("natural_lip_rgb"));
  EXPECT_NEAR(tn["natural_lip_rgb"][0].get<double>(), 0.432, 1e-6);
  for (const char* k : {"beads_visible", "lip_makeup", "natural_lip_rgb"})
    EXPECT_FALSE(tb.contains(k)) << k;
  // The same layout otherwise: 64 names, the rig, the frames' points.
  EXPECT_EQ(tn["point_names"], tb["point_names"]);
  EXPECT_EQ(tn["point_names"].size(), size_t(kPointCount));
  EXPECT_EQ(tn["rig"], tb["rig"]);
  ASSERT_EQ(tn["frames"].size(), 2u);
  for (int i = 0; i < 2; ++i)
    EXPECT_EQ(tn["frames"][i]["points_in_head"], tb["frames"][i]["points_in_head"]);
  // Labels: the same segments (the scene name differs).
  EXPECT_EQ(ln.substr(ln.find("fps:")), lb.substr(lb.find("fps:")));
  EXPECT_NE(ln.find("segments:\n  - {name: \"_\""), std::string::npos) << ln;
}

TEST(Natural, SimulateFlagsReachTheScene) {
  // `mother simulate SCENE --natural --no-mirror`: the flags do what the scene keys do.
  const std::string dir = ::testing::TempDir() + "/natural_cli";
  fs::create_directories(dir);
  const std::string cmd = std::string(MOTHER_BIN) + " simulate " + MOTHER_SOURCE_DIR +
                          "/fixtures/scenes/apa-ipi-upu.yaml --natural --no-mirror --frames 2 "
                          "--size 160x120 --quiet --out " +
                          dir + "/x.mkv --truth " + dir + "/x.json --labels " + dir + "/x.yaml";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream f(dir + "/x.json");
  const json t = json::parse(f);
  EXPECT_EQ(t.value("beads_visible", true), false);
  EXPECT_TRUE(t["rig"]["mirror"].is_null());
  EXPECT_TRUE(t["rig"]["split"]["mirror"].is_null());
  EXPECT_EQ(t["rig"]["split"]["direct"], json::array({0, 0, 160, 120}));
  for (const auto& p : t["frames"][0]["points_px"]["mirror"]) EXPECT_TRUE(p.is_null());
  EXPECT_EQ(t["frames"][0]["points_px"]["mirror"].size(), size_t(kPointCount));
  // The flags and the mono fixture give the same truth.
  Scene mono = fixture("natural-apa-ipi-upu-mono.yaml");
  resize(&mono, 160, 120);
  mono.frames = 2;
  json tm;
  std::string lm;
  simulate_files(mono, "cli_mono", &tm, &lm);
  EXPECT_EQ(t["rig"], tm["rig"]);
  EXPECT_EQ(t["frames"], tm["frames"]);
  fs::remove_all(dir);
}

// --- The enrolment scenes ----------------------------------------------------------------------

// Yaw of the head about its own z axis relative to another pose, degrees.
double relative_yaw_deg(const Eigen::Matrix4d& a, const Eigen::Matrix4d& b) {
  const Eigen::Matrix3d r = b.topLeftCorner<3, 3>().transpose() * a.topLeftCorner<3, 3>();
  return std::atan2(r(1, 0), r(0, 0)) * 180 / M_PI;
}

TEST(Enroll, TwentySecondsOfLabelledPosturesThenASlowTurn) {
  for (const char* file : {"enroll.yaml", "enroll-mono.yaml"}) {
    Scene s = fixture(file);
    EXPECT_TRUE(s.speaker.natural()) << file;
    EXPECT_EQ(s.rig.has_mirror(), std::string(file) == "enroll.yaml");
    EXPECT_EQ(s.frame_count(), 500) << file;
    EXPECT_EQ(s.rig.fps, 25);
    std::vector<LabelSegment> segs, words;
    scene_labels(s, &segs, &words);
    const std::vector<std::string> names = {"rest", "a", "i", "u", "closed", "turn", "end"};
    ASSERT_EQ(segs.size(), names.size());
    for (size_t k = 0; k < names.size(); ++k) EXPECT_EQ(segs[k].name, names[k]);
    EXPECT_EQ(segs[4].first_frame, 300);
    EXPECT_EQ(segs[5].first_frame, 375);
    EXPECT_EQ(segs[5].last_frame, 474);
    EXPECT_EQ(segs[5].center, -1);  // the turn has no central frame
    EXPECT_EQ(segs[1].center, 75 + 37);
    EXPECT_EQ(s.script_at(segs[4].center).articulators.lip_closure, 1.f);
    EXPECT_EQ(s.script_at(segs[1].center).phoneme.value_or(""), "a");
    // The turn: +30° a quarter of the way, −30° at three quarters, back at the end (the small
    // sway of head_motion 0.3 on top).
    const Eigen::Matrix4d start = s.camera_from_head(375);
    EXPECT_NEAR(relative_yaw_deg(s.camera_from_head(375 + 24.75), start), 30, 2.5);
    EXPECT_NEAR(relative_yaw_deg(s.camera_from_head(375 + 74.25), start), -30, 2.5);
    EXPECT_NEAR(relative_yaw_deg(s.camera_from_head(474), start), 0, 2.5);
    EXPECT_NEAR(relative_yaw_deg(s.camera_from_head(200), s.camera_from_head(100)), 0, 2.5);
  }
  // A frame of the turn renders, and the truth sees the lips in the direct view.
  Scene s = fixture("enroll-mono.yaml");
  resize(&s, 320, 240);
  cv::Mat bgr;
  TruthFrame t;
  FrameSimulator(s, 2).render(400, &bgr, &t);
  int lips = 0;
  for (int i = 0; i < kLipPoints; ++i) lips += t.direct[size_t(kDefaultBeads + i)].has_value();
  EXPECT_GT(lips, 15);
  EXPECT_EQ(count(bgr, bead_green), 0);
  EXPECT_EQ(count(bgr, makeup_blue), 0);
}

TEST(Enroll, TurnDegIsRangeChecked) {
  const std::string path = ::testing::TempDir() + "/natural_turn.yaml";
  FILE* f = std::fopen(path.c_str(), "w");
  std::fputs("name: n\nmotion: {postures: [{name: t, frames: 9, turn_deg: 120}]}\n", f);
  std::fclose(f);
  Scene s;
  std::string why;
  EXPECT_FALSE(load_scene(path, &s, &why));
  EXPECT_NE(why.find("turn_deg"), std::string::npos) << why;
}

// --- No mirror ----------------------------------------------------------------------------------

TEST(NoMirror, TheWholeFrameIsOneDirectViewWithTheHeadInItsCentre) {
  Scene mono = fixture("natural-apa-ipi-upu-mono.yaml");
  resize(&mono, 320, 240);
  EXPECT_FALSE(mono.rig.has_mirror());
  EXPECT_EQ(mono.head_position_mm.x(), 0);
  FrameSimulator sim(mono, 2);
  EXPECT_EQ(sim.rig().direct.x, 0);
  EXPECT_EQ(sim.rig().direct.w, 320);
  EXPECT_EQ(sim.rig().direct.h, 240);
  EXPECT_EQ(sim.rig().mirror_view.w, 0);
  cv::Mat bgr;
  TruthFrame t;
  sim.render(25, &bgr, &t);
  int direct = 0, right = 0;
  double mean_u = 0;
  for (size_t i = 0; i < t.direct.size(); ++i) {
    EXPECT_FALSE(t.mirror[i].has_value()) << i;
    if (!t.direct[i]) continue;
    ++direct;
    mean_u += t.direct[i]->x();
    right += t.direct[i]->x() > 160;
  }
  ASSERT_GT(direct, 40);
  mean_u /= direct;
  std::printf("no mirror: %d points seen, mean u %.1f px, %d right of the middle\n", direct, mean_u,
              right);
  EXPECT_NEAR(mean_u, 160, 30);  // the face centred, not in the left half
  EXPECT_GT(right, 10);          // where the mirror view was
  // The face's pixels fill both halves.
  const int warm_left = count(bgr, warm, 0, 160), warm_right = count(bgr, warm, 160, 320);
  EXPECT_GT(warm_left, 1500);
  EXPECT_GT(warm_right, 1500);
}

TEST(NoMirror, NothingIsSeenByReflection) {
  // The head where the mirror rig puts it (image left): with the mirror the right half holds
  // its profile; without, only the wall behind.
  Scene with = fixture("natural-apa-ipi-upu.yaml");
  resize(&with, 320, 240);
  Scene without = with;
  without.head_position_given = true;  // keep it in the left half
  without.remove_mirror();
  EXPECT_EQ(without.head_position_mm.x(), with.head_position_mm.x());
  cv::Mat a, b;
  FrameSimulator(with, 2).render(25, &a, nullptr);
  FrameSimulator(without, 2).render(25, &b, nullptr);
  const int profile = count(a, warm, 176, 320), none = count(b, warm, 176, 320);
  std::printf("warm pixels right of the mirror's edge: mirror %d, no mirror %d\n", profile, none);
  EXPECT_GT(profile, 1500);
  EXPECT_EQ(none, 0);
  // The direct view is the same picture in both (left of the mirror's inner edge).
  const cv::Rect left(0, 0, 150, 240);
  EXPECT_LT(cv::norm(a(left), b(left), cv::NORM_L1) / (150 * 240 * 3), 1.0);
}

}  // namespace
}  // namespace mother::sim
