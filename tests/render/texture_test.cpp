// Textures: farthest-point picks, the blending fit (the paper's criterion), the file next to the
// model, and the images path — blending five textures must resynthesise training frames better
// than the neutral texture alone.
#include "render/texture.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "render/blend.hpp"
#include "render/synth.hpp"
#include "tests/render/render_util.hpp"

namespace mother::render {
namespace {

using testing::corpus;

std::vector<Eigen::Vector3f> points_of(const model::FaceModel& m, const model::Params& p) {
  std::vector<Eigen::Vector3f> v;
  const Eigen::VectorXd x = m.shape(p);
  for (int i = 0; i < model::kPoints; ++i) v.push_back(x.segment<3>(3 * i).cast<float>());
  return v;
}

TextureSet five() {
  const auto& c = corpus();
  std::vector<CaptureFrame> frames;
  for (int p : pick_extremes(c.model, 5)) frames.push_back(c.capture_frame(p));
  TextureSet set;
  EXPECT_TRUE(capture_textures(c.model, c.mesh, c.truth.rig, frames, &set).ok());
  fit_blending(c.model, c.mesh, &set);
  return set;
}

TEST(Textures, PicksAreFarthestPointsFromTheNeutral) {
  const auto& m = corpus().model;
  const std::vector<int> picks = pick_extremes(m, 5);
  ASSERT_EQ(picks.size(), 5u);
  const auto mean = points_of(m, model::Params::Zero());
  for (size_t i = 0; i < m.postures.size(); ++i)
    EXPECT_LE(mesh_distance(points_of(m, m.postures[size_t(picks[0])].params), mean),
              mesh_distance(points_of(m, m.postures[i].params), mean) + 1e-9);
  // Each pick is the posture farthest from the ones before it.
  for (size_t k = 1; k < picks.size(); ++k) {
    auto dmin = [&](int i) {
      double d = 1e30;
      for (size_t j = 0; j < k; ++j)
        d = std::min(d, mesh_distance(points_of(m, m.postures[size_t(i)].params),
                                      points_of(m, m.postures[size_t(picks[j])].params)));
      return d;
    };
    for (int i = 0; i < int(m.postures.size()); ++i) EXPECT_LE(dmin(i), dmin(picks[k]) + 1e-9);
  }
}

// A posture whose frame has no head pose cannot give a texture: the picks skip it and are still
// as many, and with every posture usable they are the same as without the mask.
TEST(Textures, PicksSkipPosturesThatCannotBeUsed) {
  const auto& m = corpus().model;
  const std::vector<int> all = pick_extremes(m, 5);
  EXPECT_EQ(pick_extremes(m, 5, std::vector<bool>(m.postures.size(), true)), all);
  std::vector<bool> usable(m.postures.size(), true);
  usable[size_t(all[0])] = usable[size_t(all[2])] = false;
  const std::vector<int> some = pick_extremes(m, 5, usable);
  ASSERT_EQ(some.size(), 5u);
  for (int p : some) EXPECT_TRUE(usable[size_t(p)]) << "posture " << p << " is not usable";
  EXPECT_EQ(pick_extremes(m, 5, std::vector<bool>(m.postures.size(), false)).size(), 0u);
}

TEST(Textures, BlendingFitBeatsItsStartAndWeightsSumToOne) {
  const auto& c = corpus();
  TextureSet set = five();
  ASSERT_EQ(set.k.size(), 5u);
  const double fitted = set.blend_fit_error_mm;
  TextureSet flat = set;
  for (double& k : flat.k) k = 0.01;  // nearly uniform blending
  double flat_err = 0;
  for (const auto& p : c.model.postures) {
    std::vector<Eigen::Vector3f> v;
    c.mesh.vertices(p.params, &v);
    std::vector<float> a;
    blend_weights(flat, 5, v, &a);
    float sum = 0;
    for (float x : a) sum += x;
    EXPECT_NEAR(sum, 1.f, 1e-5f);
    std::vector<Eigen::Vector3f> b(size_t(model::kPoints), Eigen::Vector3f::Zero());
    for (int j = 0; j < 5; ++j)
      for (int i = 0; i < model::kPoints; ++i)
        b[size_t(i)] += a[size_t(j)] * flat.textures[size_t(j)].vertices[size_t(i)];
    flat_err += mesh_distance(v, b);
  }
  flat_err /= double(c.model.postures.size());
  std::printf("blend criterion: fitted %.3f mm, k = 0.01: %.3f mm; k =", fitted, flat_err);
  for (double k : set.k) std::printf(" %.4f", k);
  std::printf("\n");
  EXPECT_LT(fitted, flat_err);
  // A texture's own mesh is blended mostly from itself.
  std::vector<float> a;
  blend_weights(set, 5, set.textures[2].vertices, &a);
  EXPECT_GT(a[2], 0.3f);
}

TEST(Textures, SaveLoadRoundTrip) {
  const auto& c = corpus();
  TextureSet set = five();
  const auto dir = std::filesystem::temp_directory_path() / "mother_render_tex";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string model_path = (dir / "m.yaml").string();
  ASSERT_TRUE(set.save(model_path).ok());
  EXPECT_TRUE(std::filesystem::exists(dir / "m.textures" / "textures.yaml"));
  TextureSet back;
  base::Status s = TextureSet::load(model_path, &back);
  ASSERT_TRUE(s.ok()) << s.message;
  ASSERT_EQ(back.textures.size(), 5u);
  EXPECT_TRUE(back.has_rig);
  for (size_t i = 0; i < 5; ++i) {
    const Texture &a = set.textures[i], &b = back.textures[i];
    EXPECT_EQ(a.posture, b.posture);
    EXPECT_NEAR(set.k[i], back.k[i], 1e-6 * set.k[i]);
    EXPECT_LT((a.camera_from_head - b.camera_from_head).norm(), 1e-6);
    for (int v = 0; v < 2; ++v) {
      EXPECT_EQ(a.views[size_t(v)].triangle_seen, b.views[size_t(v)].triangle_seen);
      EXPECT_EQ(cv::norm(a.views[size_t(v)].bgr, b.views[size_t(v)].bgr, cv::NORM_INF), 0);
      for (size_t k = 0; k < a.vertices.size(); ++k)
        if (std::isfinite(a.views[size_t(v)].uv[k].x())) {
          EXPECT_LT((a.views[size_t(v)].uv[k] - b.views[size_t(v)].uv[k]).norm(), 1e-3);
        }
    }
  }
  // Missing textures: a bad-input error naming the directory.
  TextureSet none;
  s = TextureSet::load((dir / "other.yaml").string(), &none);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message.find("other.textures"), std::string::npos);
  (void)c;
}

double image_rms(const cv::Mat& frame, const Synthesis& s) {
  double e = 0;
  long n = 0;
  for (const ViewSynthesis& v : s.view)
    for (int y = v.roi.y; y < v.roi.y + v.roi.height; ++y)
      for (int x = v.roi.x; x < v.roi.x + v.roi.width; ++x) {
        if (!v.mask.at<uint8_t>(y, x)) continue;
        const cv::Vec3b a = v.bgr.at<cv::Vec3b>(y, x), b = frame.at<cv::Vec3b>(y, x);
        const double d = 0.114 * (a[0] - b[0]) + 0.587 * (a[1] - b[1]) + 0.299 * (a[2] - b[2]);
        e += d * d, ++n;
      }
  return n ? std::sqrt(e / double(n)) : 1e9;
}

TEST(Textures, FiveBlendedTexturesResynthesiseBetterThanOne) {
  const auto& c = corpus();
  TextureSet set = five();
  double sum[2] = {0, 0};
  int frames = 0;
  for (int tex : {1, 5}) {
    SynthOptions opt;
    opt.textures = tex;
    Synthesizer synth(c.model, c.mesh, set, c.truth.rig, opt);
    Synthesis out;
    for (size_t p = 0; p < c.model.postures.size(); p += 3) {
      synth.run(c.model.postures[p].params, c.pose_of(int(p)), &out);
      EXPECT_GT(out.view[kDirect].roi.area(), 2000);
      EXPECT_EQ(out.view[kDirect].bgr.size(), c.frames[p].size());
      sum[tex == 5] += image_rms(c.frames[p], out);
      frames += tex == 5;
    }
  }
  std::printf(
      "images rms over %d training frames: 1 texture %.2f, 5 textures %.2f (expected "
      "< 0.9 x 1 texture and < 9.6)\n",
      frames, sum[0] / frames, sum[1] / frames);
  EXPECT_LT(sum[1], 0.9 * sum[0]);
  EXPECT_LT(sum[1] / frames, 9.6);
}

}  // namespace
}  // namespace mother::render

namespace mother::render {
namespace {

// Pixels of the direct view drawn in exactly one of the parts' flat colours, and the real
// frame's mean grey under them.
struct PartPixels {
  int count = 0;
  double frame_grey = 0;
};
PartPixels part_pixels(const Synthesis& s, const cv::Mat& frame, const Eigen::Vector3f& bgr) {
  PartPixels out;
  const ViewSynthesis& v = s.view[kDirect];
  uint8_t want[3];
  for (int c = 0; c < 3; ++c) want[c] = uint8_t(std::clamp(bgr[c] + 0.5f, 0.f, 255.f));
  for (int y = v.roi.y; y < v.roi.y + v.roi.height; ++y)
    for (int x = v.roi.x; x < v.roi.x + v.roi.width; ++x) {
      const uint8_t* p = v.bgr.ptr<uint8_t>(y) + 3 * x;
      if (!v.mask.at<uint8_t>(y, x) || p[0] != want[0] || p[1] != want[1] || p[2] != want[2])
        continue;
      const cv::Vec3b f = frame.at<cv::Vec3b>(y, x);
      out.frame_grey += 0.114 * f[0] + 0.587 * f[1] + 0.299 * f[2];
      ++out.count;
    }
  if (out.count) out.frame_grey /= out.count;
  return out;
}

int posture_named(const model::FaceModel& m, const std::string& name) {
  for (size_t i = 0; i < m.postures.size(); ++i)
    if (m.postures[i].name == name) return int(i);
  return -1;
}

TEST(MouthParts, OpenMouthShowsTeethTongueAndDarkCavityWhereTheFrameDoes) {
  const auto& c = corpus();
  TextureSet set = five();
  Synthesizer synth(c.model, c.mesh, set, c.truth.rig, SynthOptions{});
  Synthesis out;
  const int a = posture_named(c.model, "a"), upu = posture_named(c.model, "upu");
  ASSERT_GE(a, 0);
  ASSERT_GE(upu, 0);
  synth.run(c.model.postures[size_t(a)].params, c.pose_of(a), &out);
  const cv::Mat& fa = c.frames[size_t(a)];
  const PartPixels teeth = part_pixels(out, fa, set.teeth_bgr),
                   tongue = part_pixels(out, fa, set.gums_bgr),
                   cavity = part_pixels(out, fa, set.mouth_bgr);
  std::printf(
      "[a] direct view: teeth %d px (frame grey %.0f), tongue %d px (%.0f), cavity %d px "
      "(%.0f)\n",
      teeth.count, teeth.frame_grey, tongue.count, tongue.frame_grey, cavity.count,
      cavity.frame_grey);
  // All three show through the opening of [a], where the frame shows bright teeth, a paler
  // tongue and a dark cavity.
  EXPECT_GT(teeth.count, 40);
  EXPECT_GT(tongue.count, 80);
  EXPECT_GT(cavity.count, 600);
  EXPECT_GT(teeth.frame_grey, cavity.frame_grey + 40);
  EXPECT_GT(tongue.frame_grey, cavity.frame_grey + 15);
  EXPECT_LT(cavity.frame_grey, 70);
  // Closed lips ([upu]) hide them all.
  synth.run(c.model.postures[size_t(upu)].params, c.pose_of(upu), &out);
  const cv::Mat& fu = c.frames[size_t(upu)];
  const int hidden = part_pixels(out, fu, set.teeth_bgr).count +
                     part_pixels(out, fu, set.gums_bgr).count +
                     part_pixels(out, fu, set.mouth_bgr).count;
  std::printf("[upu] direct view: %d part pixels\n", hidden);
  EXPECT_LT(hidden, 30);
}

}  // namespace
}  // namespace mother::render
