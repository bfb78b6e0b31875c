// Tests of the avatar renderer: the OpenGL picture (offscreen and through `mother view`) against
// the CPU synthesis of the same parameters, the jaw moving the picture, the live window fed by
// an AvatarFeed, offscreen video, and `mother view`'s error messages. Needs a display (the test
// runner starts Xvfb); without one the GL tests skip and the CPU ones still run.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "capture/libav_util.hpp"
#include "model/eval_truth.hpp"
#include "model/face_model.hpp"
#include "model/points.hpp"
#include "render/avatar_feed.hpp"
#include "render/avatar_params.hpp"
#include "render/avatar_window.hpp"
#include "render/blend.hpp"
#include "render/face_mesh.hpp"
#include "render/gl_context.hpp"
#include "render/offscreen.hpp"
#include "render/texture.hpp"
#include "tests/common/run_command.hpp"
#include "tests/common/truth_files.hpp"
#include "tests/render/render_util.hpp"

namespace mother::render {
namespace {

namespace fs = std::filesystem;

const Eigen::Vector3f kKey(255, 0, 255);  // background no face pixel has

std::string run(const std::string& cmd, int* code) {
  const mother::testing_util::CommandRun r = mother::testing_util::run_command(cmd);
  *code = r.exit_code;
  return r.out;
}

bool have_display() {
  std::string why;
  return display_available(&why);
}

// The fixture model (built from the corpus truth) with 5 textures captured on corpus frames at
// their true poses, saved next to the model so that `mother view` finds them.
class GlView : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = (fs::temp_directory_path() / ("mother_gl_view_" + std::to_string(::getpid()))).string();
    fs::create_directories(dir_);
    model_path_ = dir_ + "/model.yaml";
    const std::string src = MOTHER_SOURCE_DIR;
    int code = 0;
    const truth_util::TruthFiles tfs = truth_util::truth_files(src + "/fixtures/corpus.truth.json");
    const std::string out =
        run(std::string(MOTHER_BIN) + " build-model " + tfs.points + " --labels " + src +
                "/fixtures/corpus.labels.yaml --out " + model_path_,
            &code);
    ASSERT_EQ(code, 0) << out;
    model_ = new model::FaceModel();
    ASSERT_TRUE(model::FaceModel::load(model_path_, model_).ok());
    model::Truth truth;
    ASSERT_TRUE(model::load_truth(src + "/fixtures/corpus.truth.json", &truth).ok());
    const FaceMesh mesh = FaceMesh::from_model(*model_);
    const std::vector<int> picks = pick_extremes(*model_, 5);
    std::vector<int> frames;
    for (int p : picks) frames.push_back(model_->postures[size_t(p)].frame);
    std::vector<cv::Mat> bgr;
    base::Status s = read_frames(src + "/fixtures/corpus.mkv", frames, &bgr);
    ASSERT_TRUE(s.ok()) << s.message;
    std::vector<CaptureFrame> cf;
    for (size_t i = 0; i < picks.size(); ++i) {
      const model::TruthFrame* tf = truth.frame(frames[i]);
      ASSERT_NE(tf, nullptr);
      CaptureFrame c;
      c.posture = picks[i];
      c.bgr = bgr[i];
      c.camera_from_head.matrix() = tf->camera_from_head;
      c.points = tf->points;
      cf.push_back(c);
    }
    textures_ = new TextureSet();
    s = capture_textures(*model_, mesh, truth.rig, cf, textures_);
    ASSERT_TRUE(s.ok()) << s.message;
    fit_blending(*model_, mesh, textures_);
    s = textures_->save(model_path_);
    ASSERT_TRUE(s.ok()) << s.message;
  }
  static void TearDownTestSuite() {
    delete textures_;
    delete model_;
    std::error_code ec;
    if (std::getenv("MOTHER_KEEP_TEST_FILES"))  // for looking at the pictures
      std::printf("kept %s\n", dir_.c_str());
    else
      fs::remove_all(dir_, ec);
  }
  void SetUp() override {
    ASSERT_NE(model_, nullptr);
    ASSERT_NE(textures_, nullptr);
  }

  // face: the avatar face (the default look); the tests below compare the measured half face
  // unless they say otherwise.
  static OffscreenOptions options(bool gl, bool face = false) {
    OffscreenOptions o;
    o.allow_gl = gl;
    o.avatar_face = face;
    o.light = 0;     // as the CPU synthesis draws (LightShadesTheSidesAndKeepsTheFront lights it)
    o.head = false;  // the face alone, as the CPU synthesis (HeadShellAroundTheFace adds it)
    o.overlay = false;
    o.background_bgr = kKey;
    return o;
  }

  static std::string dir_, model_path_;
  static model::FaceModel* model_;
  static TextureSet* textures_;
};
std::string GlView::dir_, GlView::model_path_;
model::FaceModel* GlView::model_ = nullptr;
TextureSet* GlView::textures_ = nullptr;

cv::Mat face_mask(const cv::Mat& bgr) {
  cv::Mat key;
  cv::inRange(bgr, cv::Scalar(kKey[0], kKey[1], kKey[2]), cv::Scalar(kKey[0], kKey[1], kKey[2]),
              key);
  return key == 0;
}

struct Comparison {
  double iou = 0, mean_abs = 0;  // colour error: mean |ΔBGR| over the common mask, grey levels
  double b_outside_a = 0;        // fraction of b's face pixels that a does not cover
  int area_a = 0, area_b = 0;
};

Comparison compare(const cv::Mat& a, const cv::Mat& b) {
  Comparison c;
  const cv::Mat ma = face_mask(a), mb = face_mask(b);
  c.area_a = cv::countNonZero(ma);
  c.area_b = cv::countNonZero(mb);
  const int inter = cv::countNonZero(ma & mb), uni = cv::countNonZero(ma | mb);
  c.iou = uni ? double(inter) / uni : 0;
  c.b_outside_a = c.area_b ? double(cv::countNonZero(mb & ~ma)) / c.area_b : 1;
  // Colours inside the common mask, eroded by a pixel: edges differ by rasterisation rules.
  cv::Mat common = ma & mb, diff;
  cv::erode(common, common, cv::Mat());
  cv::absdiff(a, b, diff);
  const cv::Scalar m = cv::mean(diff, common);
  c.mean_abs = (m[0] + m[1] + m[2]) / 3;
  return c;
}

// A picture against its own mirror image.
Comparison compare_with_mirror(const cv::Mat& img) {
  cv::Mat flipped;
  cv::flip(img, flipped, 1);
  return compare(img, flipped);
}

TEST_F(GlView, OpenGlMatchesCpuSynthesis) {
  if (!have_display()) GTEST_SKIP() << "no display (run under Xvfb: scripts/test.sh does)";
  std::unique_ptr<OffscreenRenderer> gl, cpu;
  ASSERT_TRUE(OffscreenRenderer::create(*model_, *textures_, options(true), &gl).ok());
  ASSERT_TRUE(gl->uses_gl()) << gl->backend();
  ASSERT_TRUE(OffscreenRenderer::create(*model_, *textures_, options(false), &cpu).ok());
  ASSERT_FALSE(cpu->uses_gl());
  for (double jaw : {0.0, 2.0}) {
    model::Params p = model::Params::Zero();
    p[model::kJawOpening] = jaw;
    p[1] = -0.5 * jaw;
    cv::Mat a, b;
    ASSERT_TRUE(gl->render(p, &a).ok());
    ASSERT_TRUE(cpu->render(p, &b).ok());
    const Comparison c = compare(a, b);
    if (std::getenv("MOTHER_KEEP_TEST_FILES")) {
      cv::imwrite(dir_ + "/gl_" + std::to_string(int(jaw)) + ".png", a);
      cv::imwrite(dir_ + "/cpu_" + std::to_string(int(jaw)) + ".png", b);
    }
    std::printf(
        "[gl-vs-cpu] jaw %.1f: IoU %.4f, colour error %.2f grey levels, areas %d / %d, "
        "CPU outside GL %.4f\n",
        jaw, c.iou, c.mean_abs, c.area_a, c.area_b, c.b_outside_a);
    EXPECT_GT(c.area_a, 640 * 480 / 20);  // the face fills a good part of the picture
    // The avatar also draws the triangles only the mirror view saw (the CPU synthesis of a
    // view uses that view's textures only), so the GL face may be a little larger, never
    // elsewhere.
    EXPECT_GT(c.iou, 0.97);
    EXPECT_LT(c.b_outside_a, 0.005);
    EXPECT_LT(c.mean_abs, 2.0);
  }
}

TEST_F(GlView, ScreenshotOfTheViewCommandMatchesCpuAndFollowsTheJaw) {
  if (!have_display()) GTEST_SKIP() << "no display (run under Xvfb: scripts/test.sh does)";
  std::vector<ParamSample> neutral(1), open(1);
  open[0].params[model::kJawOpening] = 2.5;
  ASSERT_TRUE(save_param_csv(dir_ + "/neutral.csv", neutral).ok());
  ASSERT_TRUE(save_param_csv(dir_ + "/open.csv", open).ok());
  cv::Mat shots[2];
  for (int i = 0; i < 2; ++i) {
    const std::string png = dir_ + (i ? "/open.png" : "/neutral.png");
    int code = 0;
    const std::string out =
        run(std::string(MOTHER_BIN) + " view --model " + model_path_ + " --params " + dir_ +
                (i ? "/open.csv" : "/neutral.csv") + " --frames 3 --screenshot " + png +
                " --no-overlay --measured --light 0 --no-head",
            &code);
    ASSERT_EQ(code, 0) << out;
    EXPECT_NE(out.find("frames: 3"), std::string::npos) << out;
    shots[i] = cv::imread(png);
    ASSERT_EQ(shots[i].size(), cv::Size(640, 480));
  }
  // The command's background is not the key colour: compare masks against its own background.
  const cv::Vec3b bg = shots[0].at<cv::Vec3b>(0, 0);
  std::unique_ptr<OffscreenRenderer> cpu;
  OffscreenOptions o = options(false);
  o.background_bgr = Eigen::Vector3f(bg[0], bg[1], bg[2]);
  ASSERT_TRUE(OffscreenRenderer::create(*model_, *textures_, o, &cpu).ok());
  cv::Mat want;
  ASSERT_TRUE(cpu->render(model::Params::Zero(), &want).ok());
  auto keyed = [&](const cv::Mat& m) {  // repaint the background with the key colour
    cv::Mat k = m.clone(), bgmask;
    cv::inRange(m, cv::Scalar(bg[0], bg[1], bg[2]), cv::Scalar(bg[0], bg[1], bg[2]), bgmask);
    k.setTo(cv::Scalar(kKey[0], kKey[1], kKey[2]), bgmask);
    return k;
  };
  const Comparison c = compare(keyed(shots[0]), keyed(want));
  std::printf("[view-vs-cpu] IoU %.4f, colour error %.2f grey levels\n", c.iou, c.mean_abs);
  EXPECT_GT(c.iou, 0.97);
  EXPECT_LT(c.b_outside_a, 0.005);
  EXPECT_LT(c.mean_abs, 2.0);
  // Opening the jaw changes the mouth: many pixels differ, and they are below the face centre
  // where the mouth is, not everywhere.
  cv::Mat diff, changed;
  cv::absdiff(shots[0], shots[1], diff);
  cv::cvtColor(diff, diff, cv::COLOR_BGR2GRAY);
  changed = diff > 30;
  const int n = cv::countNonZero(changed);
  std::printf("[jaw] %d pixels changed by jaw opening 2.5\n", n);
  EXPECT_GT(n, 1500);
  EXPECT_LT(n, 640 * 480 / 3);
}

// The offscreen renderer's default look is the window's: the avatar face — no bead green, no
// make-up blue, left and right halves mirror images — on both backends, which agree; the
// measured half face (avatar_face = false) has both colours, and is not symmetric.
TEST_F(GlView, OffscreenDrawsTheCleanSymmetricAvatarFace) {
  std::vector<bool> backends{false};
  if (have_display()) backends.push_back(true);
  model::Params open = model::Params::Zero();
  open[model::kJawOpening] = 2.5;
  cv::Mat first[2];
  for (bool gl : backends) {
    OffscreenOptions o = options(gl, true);
    EXPECT_TRUE(OffscreenOptions().avatar_face);
    o.camera.mirror = false;
    std::unique_ptr<OffscreenRenderer> face, half;
    ASSERT_TRUE(OffscreenRenderer::create(*model_, *textures_, o, &face).ok());
    ASSERT_EQ(face->uses_gl(), gl) << face->backend();
    o.avatar_face = false;
    ASSERT_TRUE(OffscreenRenderer::create(*model_, *textures_, o, &half).ok());
    for (const model::Params& p : {model::Params(model::Params::Zero()), open}) {
      cv::Mat a, b;
      ASSERT_TRUE(face->render(p, &a).ok());
      ASSERT_TRUE(half->render(p, &b).ok());
      const testing::ColourCounts ca = testing::count_bead_and_makeup(a, face_mask(a));
      const testing::ColourCounts cb = testing::count_bead_and_makeup(b, face_mask(b));
      const Comparison sym = compare_with_mirror(a), asym = compare_with_mirror(b);
      std::printf(
          "[offscreen-face] %s jaw %.1f: face %d px, green %d, blue %d (half face: %d px, green "
          "%d, blue %d); mirror IoU %.4f, |flipped - picture| %.2f (half face: IoU %.4f)\n",
          gl ? "GL" : "CPU", p[model::kJawOpening], ca.face, ca.green, ca.blue, cb.face, cb.green,
          cb.blue, sym.iou, sym.mean_abs, asym.iou);
      if (std::getenv("MOTHER_KEEP_TEST_FILES"))
        cv::imwrite(dir_ + "/offscreen_face_" + (gl ? "gl_" : "cpu_") +
                        std::to_string(int(p[model::kJawOpening])) + ".png",
                    a);
      EXPECT_GT(ca.face, cb.face * 3 / 2);  // both halves
      EXPECT_EQ(ca.green, 0);
      EXPECT_EQ(ca.blue, 0);
      EXPECT_GT(cb.green, 50);  // so the counts can fail
      EXPECT_GT(cb.blue, 50);
      EXPECT_GT(sym.iou, 0.97);
      EXPECT_LT(sym.mean_abs, 6.0);
      EXPECT_LT(asym.iou, 0.8);  // the half face: ~0.64
      if (p[model::kJawOpening] == 0) {
        if (first[0].empty())
          first[0] = a;
        else
          first[1] = a;
      }
    }
  }
  if (!first[1].empty()) {  // GL against the CPU synthesis, the avatar face at neutral
    const Comparison c = compare(first[1], first[0]);
    std::printf("[offscreen-face] GL vs CPU: IoU %.4f, colour error %.2f\n", c.iou, c.mean_abs);
    EXPECT_GT(c.iou, 0.97);
    EXPECT_LT(c.mean_abs, 3.0);
  }
}

TEST_F(GlView, MirrorFlipsThePicture) {
  if (!have_display()) GTEST_SKIP() << "no display";
  OffscreenOptions o = options(true);
  std::unique_ptr<OffscreenRenderer> a, b;
  ASSERT_TRUE(OffscreenRenderer::create(*model_, *textures_, o, &a).ok());
  o.camera.mirror = false;
  ASSERT_TRUE(OffscreenRenderer::create(*model_, *textures_, o, &b).ok());
  cv::Mat ia, ib, flipped;
  ASSERT_TRUE(a->render(model::Params::Zero(), &ia).ok());
  ASSERT_TRUE(b->render(model::Params::Zero(), &ib).ok());
  cv::flip(ib, flipped, 1);
  const Comparison same = compare(ia, flipped), unflipped = compare(ia, ib);
  EXPECT_GT(same.iou, 0.97);
  EXPECT_LT(same.mean_abs, 4.0);
  EXPECT_LT(unflipped.iou, same.iou - 0.05);  // the face is not symmetric in the picture
}

TEST_F(GlView, LiveWindowTakesTheNewestUpdates) {
  if (!have_display()) GTEST_SKIP() << "no display";
  AvatarFeed feed;
  std::atomic<bool> stop{false};
  std::thread producer([&] {
    cv::Mat frame(480, 640, CV_8UC3, cv::Scalar(30, 90, 160));
    for (uint64_t s = 1; !stop; ++s) {
      AvatarUpdate u;
      u.sequence = s;
      u.params[model::kJawOpening] = std::sin(double(s) * 0.1) * 2;
      u.camera_bgr = frame;
      u.overlay_px = {{100, 100}, {200, 150}};
      u.overlay_edges = {{0, 1}};
      u.fps = 30;
      feed.push(&u);
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });
  AvatarWindowOptions o;
  o.visible = false;
  o.frames = 12;
  o.screenshot = dir_ + "/live.png";
  AvatarWindowStats st;
  base::Status s = run_avatar_window(*model_, *textures_, o, nullptr, &feed, &st);
  stop = true;
  producer.join();
  ASSERT_TRUE(s.ok()) << s.message;
  EXPECT_EQ(st.frames, 12);
  EXPECT_GT(st.updates, 0u);
  cv::Mat shot = cv::imread(o.screenshot);
  ASSERT_EQ(shot.cols, 640 + 640);  // avatar + camera panel
  // The camera panel shows the pushed frame's colour (away from the overlay text and points).
  const cv::Vec3b px = shot.at<cv::Vec3b>(400, 640 + 320);
  EXPECT_NEAR(px[0], 30, 3);
  EXPECT_NEAR(px[1], 90, 3);
  EXPECT_NEAR(px[2], 160, 3);
}

TEST_F(GlView, OffscreenVideoHasFramesAndAudio) {
  OffscreenOptions o = options(have_display());
  o.camera.width = 320;
  o.camera.height = 240;
  std::unique_ptr<OffscreenRenderer> r;
  ASSERT_TRUE(OffscreenRenderer::create(*model_, *textures_, o, &r).ok());
  std::vector<ParamSample> seq(11);
  for (int i = 0; i < 11; ++i) {
    seq[size_t(i)].timestamp_us = i * 40000;  // 0.4 s at 25 fps: 11 frames
    seq[size_t(i)].params[model::kJawOpening] = 0.2 * i;
  }
  std::vector<int16_t> pcm(22050 * 2 / 5, 1000);
  const std::string path = dir_ + "/say.mp4";
  base::Status s = render_video(*r, seq, 25, pcm, 22050, path);
  ASSERT_TRUE(s.ok()) << s.message;
  AVFormatContext* raw = nullptr;
  ASSERT_EQ(avformat_open_input(&raw, path.c_str(), nullptr, nullptr), 0);
  capture::libav::InputPtr in(raw);
  ASSERT_GE(avformat_find_stream_info(in.get(), nullptr), 0);
  int video = -1, audio = -1;
  for (unsigned i = 0; i < in->nb_streams; ++i) {
    if (in->streams[i]->codecpar->codec_type == AVMEDIA_TYPE_VIDEO) video = int(i);
    if (in->streams[i]->codecpar->codec_type == AVMEDIA_TYPE_AUDIO) audio = int(i);
  }
  ASSERT_GE(video, 0);
  EXPECT_GE(audio, 0);
  EXPECT_EQ(in->streams[video]->codecpar->width, 320);
  EXPECT_EQ(in->streams[video]->nb_frames, 11);
  const std::string pngs = dir_ + "/pngs";
  int n = 0;
  ASSERT_TRUE(render_pngs(*r, seq, 25, pngs, &n).ok());
  EXPECT_EQ(n, 11);
  EXPECT_TRUE(fs::exists(pngs + "/frame_00010.png"));
}

TEST_F(GlView, ViewCommandErrorsAreClear) {
  int code = 0;
  const std::string bad = dir_ + "/bad.csv";
  std::ofstream(bad) << "frame,timestamp_us,jaw_opening,lip_protrusion,lip_closing,lip_raising,"
                        "jaw_advance,pharyngeal\n0,0,0,0,0,0,0,0\n1,40000,0.5,x,0,0,0,0\n";
  std::string out =
      run(std::string(MOTHER_BIN) + " view --model " + model_path_ + " --params " + bad, &code);
  EXPECT_EQ(code, 2) << out;
  EXPECT_NE(out.find("bad.csv:3:"), std::string::npos) << out;
  EXPECT_NE(out.find("lip_protrusion"), std::string::npos) << out;
  // A model without textures.
  fs::copy_file(model_path_, dir_ + "/bare.yaml", fs::copy_options::overwrite_existing);
  out = run(std::string(MOTHER_BIN) + " view --model " + dir_ + "/bare.yaml", &code);
  EXPECT_EQ(code, 2) << out;
  EXPECT_NE(out.find("no textures"), std::string::npos) << out;
  EXPECT_NE(out.find("mother textures"), std::string::npos) << out;
  // No display: the interactive window says how to get one.
  out = run("env -u DISPLAY -u WAYLAND_DISPLAY " + std::string(MOTHER_BIN) + " view --model " +
                model_path_,
            &code);
  EXPECT_EQ(code, 2) << out;
  EXPECT_NE(out.find("xvfb-run"), std::string::npos) << out;
  // ...but a screenshot is still possible, through the CPU synthesis.
  out = run("env -u DISPLAY -u WAYLAND_DISPLAY " + std::string(MOTHER_BIN) + " view --model " +
                model_path_ + " --screenshot " + dir_ + "/cpu.png",
            &code);
  EXPECT_EQ(code, 0) << out;
  EXPECT_NE(out.find("CPU synthesis"), std::string::npos) << out;
  EXPECT_FALSE(cv::imread(dir_ + "/cpu.png").empty());
  // A light out of its range.
  out = run(std::string(MOTHER_BIN) + " view --model " + model_path_ + " --light 1.5", &code);
  EXPECT_EQ(code, 2) << out;
  EXPECT_NE(out.find("light must be in 0..1"), std::string::npos) << out;
}

// The head shell (render/head_shell.hpp, on by default in the window and offscreen): it adds a
// skull, hair and neck around the face and leaves the face itself as it was — every face pixel
// the same (the face draws on top, a stencil keeps the shell out) — and the head is still its
// own mirror image, with no bead green nor make-up blue anywhere.
TEST_F(GlView, HeadShellAroundTheFaceLeavesTheFaceWhole) {
  if (!have_display()) GTEST_SKIP() << "no display";
  EXPECT_TRUE(OffscreenOptions().head);
  EXPECT_TRUE(AvatarWindowOptions().head);
  model::Params open = model::Params::Zero();
  open[model::kJawOpening] = 2.5;
  for (const model::Params& p : {model::Params(model::Params::Zero()), open}) {
    OffscreenOptions o = options(true, true);
    o.camera.mirror = false;
    std::unique_ptr<OffscreenRenderer> bare, head;
    ASSERT_TRUE(OffscreenRenderer::create(*model_, *textures_, o, &bare).ok());
    o.head = true;
    ASSERT_TRUE(OffscreenRenderer::create(*model_, *textures_, o, &head).ok());
    cv::Mat a, b, diff;
    ASSERT_TRUE(bare->render(p, &a).ok());
    ASSERT_TRUE(head->render(p, &b).ok());
    const cv::Mat fa = face_mask(a), fb = face_mask(b);
    cv::absdiff(a, b, diff);
    cv::Mat grey;
    cv::cvtColor(diff, grey, cv::COLOR_BGR2GRAY);
    const int changed_in_face = cv::countNonZero((grey > 0) & fa);
    const Comparison sym = compare_with_mirror(b);
    const testing::ColourCounts n = testing::count_bead_and_makeup(b, fb);
    std::printf(
        "[head] jaw %.1f: face %d px, with the head %d px (%.2fx); face pixels changed %d; "
        "mirror IoU %.4f, |flipped - picture| %.2f; green %d, blue %d\n",
        p[model::kJawOpening], cv::countNonZero(fa), cv::countNonZero(fb),
        double(cv::countNonZero(fb)) / cv::countNonZero(fa), changed_in_face, sym.iou, sym.mean_abs,
        n.green, n.blue);
    if (std::getenv("MOTHER_KEEP_TEST_FILES"))
      cv::imwrite(dir_ + "/head_" + std::to_string(int(p[model::kJawOpening])) + ".png", b);
    EXPECT_EQ(changed_in_face, 0);
    EXPECT_EQ(cv::countNonZero(fa & ~fb), 0);                       // the face is all there
    EXPECT_GT(cv::countNonZero(fb), cv::countNonZero(fa) * 6 / 5);  // and a head around it
    EXPECT_GT(sym.iou, 0.97);
    EXPECT_LT(sym.mean_abs, 6.0);
    EXPECT_EQ(n.green, 0);
    EXPECT_EQ(n.blue, 0);
  }
}

// The light (GlAvatarOptions::light, the window's and the offscreen renderer's default 0.35):
// where the face looks at the camera the colour stays, its sides (turned away from the light
// above the camera) darken, and the lit avatar face is still its own mirror image.
TEST_F(GlView, LightShadesTheSidesAndKeepsTheFront) {
  if (!have_display()) GTEST_SKIP() << "no display";
  EXPECT_GT(OffscreenOptions().light, 0.f);
  EXPECT_EQ(OffscreenOptions().light, AvatarWindowOptions().light);
  OffscreenOptions o = options(true, true);
  o.camera.mirror = false;
  std::unique_ptr<OffscreenRenderer> flat, lit;
  ASSERT_TRUE(OffscreenRenderer::create(*model_, *textures_, o, &flat).ok());
  o.light = 0.35f;
  ASSERT_TRUE(OffscreenRenderer::create(*model_, *textures_, o, &lit).ok());
  cv::Mat a, b;
  ASSERT_TRUE(flat->render(model::Params::Zero(), &a).ok());
  ASSERT_TRUE(lit->render(model::Params::Zero(), &b).ok());
  const cv::Mat mask = face_mask(a) & face_mask(b);
  const cv::Rect box = cv::boundingRect(mask);
  ASSERT_GT(box.width, 100);
  cv::Mat ga, gb;
  cv::cvtColor(a, ga, cv::COLOR_BGR2GRAY);
  cv::cvtColor(b, gb, cv::COLOR_BGR2GRAY);
  // Mean grey of lit ÷ unlit over the middle fifth of the face's columns and over the outer
  // tenth on each side.
  auto ratio = [&](int x0, int x1) {
    cv::Mat m = cv::Mat::zeros(mask.size(), CV_8U);
    m(cv::Rect(x0, box.y, x1 - x0, box.height)).setTo(255);
    m &= mask;
    return cv::mean(gb, m)[0] / cv::mean(ga, m)[0];
  };
  const int w = box.width;
  const double centre = ratio(box.x + 2 * w / 5, box.x + 3 * w / 5);
  const double sides = 0.5 * (ratio(box.x, box.x + w / 10) + ratio(box.x + w - w / 10, box.x + w));
  const Comparison sym = compare_with_mirror(b);
  std::printf(
      "[light] lit / unlit grey: centre %.3f, sides %.3f; lit mirror IoU %.4f, |flipped - "
      "picture| %.2f\n",
      centre, sides, sym.iou, sym.mean_abs);
  EXPECT_GT(centre, 0.9);  // the nose's sides and under it darken a little too (~0.93)
  EXPECT_LT(centre, 1.08);
  EXPECT_LT(sides, 0.9);
  EXPECT_LT(sides, centre - 0.08);
  EXPECT_GT(sym.iou, 0.97);
  EXPECT_LT(sym.mean_abs, 6.0);
}

}  // namespace
}  // namespace mother::render
