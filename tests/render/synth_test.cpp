// The CPU synthesis and its geometry: the mesh is linear in the parameters and matches the
// model's, the mouth parts follow the jaw and the lips, samples reproduce a corpus frame at its
// true pose and posture (and stop doing so when the pose is wrong), their derivatives match
// finite differences, and a warm run allocates nothing.
#include "render/synth.hpp"

#include <gtest/gtest.h>

#include "render/blend.hpp"
#include "render/parts.hpp"
#include "render/raster.hpp"
#include "tests/common/alloc_counter.hpp"
#include "tests/render/render_util.hpp"

namespace mother::render {
namespace {

using testing::corpus;

int neutral() { return pick_extremes(corpus().model, 1)[0]; }

TEST(FaceMesh, VerticesAreTheModelsMeshAndLinear) {
  const auto& c = corpus();
  const FaceMesh& mesh = c.mesh;
  EXPECT_EQ(mesh.vertex_count(), c.model.topology.vertex_count());
  EXPECT_EQ(mesh.triangles.size(), mesh.triangle_group.size());
  int groups[3] = {0, 0, 0};
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    ++groups[mesh.triangle_group[t]];
    for (int k = 0; k < 3; ++k) {
      EXPECT_GE(mesh.triangles[t][k], 0);
      EXPECT_LT(mesh.triangles[t][k], mesh.vertex_count());
    }
  }
  // 144 quads, the 2 × 6 corner quads give one triangle each.
  EXPECT_EQ(groups[0], 2 * 144 - 2 * 2 * c.model.topology.lip_rows);
  // FaceMesh leaves out the sewing triangles that reach across the mouth opening (no beads on
  // the speaker's right: see render/face_mesh.hpp), so at most the model's sewing triangles.
  EXPECT_LE(groups[1], int(c.model.topology.sewing.size()));
  EXPECT_GT(groups[1], 20) << "sewing triangles kept";
  EXPECT_GT(groups[2], 20);
  model::Params p;
  p << 1.5, -2, 0.7, 2.2, -1, 0.4;
  std::vector<Eigen::Vector3f> v;
  mesh.vertices(p, &v);
  const std::vector<Eigen::Vector3d> ref =
      model::mesh_vertices(c.model.topology, c.model.points(p));
  double worst = 0;
  for (size_t i = 0; i < v.size(); ++i)
    worst = std::max(worst, (v[i].cast<double>() - ref[i]).norm());
  EXPECT_LT(worst, 1e-3);
}

TEST(MouthParts, FollowJawAndLips) {
  const auto& c = corpus();
  MouthParts parts = MouthParts::build(c.model, c.mesh);
  ASSERT_FALSE(parts.upper_teeth.triangles.empty());
  ASSERT_EQ(parts.lower_teeth.triangle_bgr.size(), parts.lower_teeth.triangles.size());
  const auto upper0 = parts.upper_teeth.vertices, lower0 = parts.lower_teeth.vertices;
  model::Params p = model::Params::Zero();
  p[model::kJawOpening] = 2.5;
  std::vector<Eigen::Vector3f> v;
  c.mesh.vertices(p, &v);
  parts.pose(c.model, p, v);
  const Eigen::Matrix4d jaw = c.model.jaw.head_from_rest(p);
  for (size_t i = 0; i < lower0.size(); ++i) {
    const Eigen::Vector3d want = (jaw * lower0[i].cast<double>().homogeneous()).head<3>();
    EXPECT_LT((parts.lower_teeth.vertices[i].cast<double>() - want).norm(), 1e-3);
  }
  for (size_t i = 0; i < upper0.size(); ++i) EXPECT_EQ(parts.upper_teeth.vertices[i], upper0[i]);
  // Opening moves the lower incisors down.
  EXPECT_LT(parts.lower_teeth.vertices[0].z(), lower0[0].z() - 1);
  // The cup's rim is the inner lip contour, 1.5 mm back.
  for (size_t i = 0; i < parts.inner_loop.size(); ++i) {
    const Eigen::Vector3f d = v[size_t(parts.inner_loop[i])] - parts.inner_mouth.vertices[i];
    EXPECT_NEAR(d.x(), 1.5f, 1e-4);
    EXPECT_NEAR(d.tail<2>().norm(), 0, 1e-4);
  }
}

TEST(Synthesizer, SamplesReproduceATexturedFrameAtItsPose) {
  const auto& c = corpus();
  const int n = neutral();
  TextureSet set;
  ASSERT_TRUE(capture_textures(c.model, c.mesh, c.truth.rig, {c.capture_frame(n)}, &set).ok());
  fit_blending(c.model, c.mesh, &set);
  SynthOptions opt;
  opt.textures = 1;
  opt.images = false;
  Synthesizer synth(c.model, c.mesh, set, c.truth.rig, opt);
  Synthesis out;
  const model::Params& p = c.model.postures[size_t(n)].params;
  synth.run(p, c.pose_of(n), &out);
  ASSERT_EQ(out.alpha.size(), 1u);
  EXPECT_GT(out.view[kDirect].samples.size(), 1000u);
  EXPECT_GT(out.view[kMirror].samples.size(), 300u);
  int count = 0;
  const double rms = testing::sample_rms(c.frames[size_t(n)], out, &count);
  std::printf("samples %d of %d, grey rms %.2f\n", count, synth.sample_count(), rms);
  for (int view = 0; view < 2; ++view) {
    double e[3] = {0, 0, 0}, big[3] = {0, 0, 0};
    int k[3] = {0, 0, 0};
    const cv::Mat& fr = c.frames[size_t(n)];
    for (const Sample& smp : out.view[size_t(view)].samples) {
      const Eigen::Vector3f col =
          bilinear_bgr(fr.data, fr.step, fr.cols, fr.rows, smp.px.x(), smp.px.y());
      const double d = 0.114 * col[0] + 0.587 * col[1] + 0.299 * col[2] - smp.grey;
      const int g = c.mesh.triangle_group[size_t(smp.triangle)];
      e[g] += d * d, ++k[g], big[g] += std::abs(d) > 20;
    }
    for (int g = 0; g < 3; ++g)
      std::printf("view %d group %d: %d samples rms %.2f, %.0f over 20\n", view, g, k[g],
                  k[g] ? std::sqrt(e[g] / k[g]) : 0.0, big[g]);
  }
  EXPECT_LT(rms, 3.0);
  // A pose 3 mm off must be clearly worse: the tracker depends on it.
  Eigen::Isometry3d off = c.pose_of(n);
  off.pretranslate(Eigen::Vector3d(3, 0, 0));
  synth.run(p, off, &out);
  const double rms_off = testing::sample_rms(c.frames[size_t(n)], out);
  std::printf("3 mm off: grey rms %.2f\n", rms_off);
  EXPECT_GT(rms_off, 1.5 * rms);
}

TEST(Synthesizer, DerivativesMatchFiniteDifferences) {
  const auto& c = corpus();
  const int n = neutral();
  TextureSet set;
  ASSERT_TRUE(capture_textures(c.model, c.mesh, c.truth.rig, {c.capture_frame(n)}, &set).ok());
  fit_blending(c.model, c.mesh, &set);
  SynthOptions opt;
  opt.textures = 1;
  opt.images = false;
  Synthesizer synth(c.model, c.mesh, set, c.truth.rig, opt);
  Synthesis out;
  synth.run(c.model.postures[size_t(n)].params, c.pose_of(n), &out);
  for (int view = 0; view < 2; ++view) {
    const ViewCamera cam = ViewCamera::of(c.truth.rig, view, c.pose_of(n));
    const auto& s = out.view[size_t(view)].samples;
    ASSERT_FALSE(s.empty());
    for (size_t i = 0; i < s.size(); i += s.size() / 7 + 1) {
      for (int k = 0; k < 3; ++k) {
        Eigen::Vector3f a = s[i].x_in_head, b = a;
        a[k] -= 0.05f, b[k] += 0.05f;
        Eigen::Vector2f pa, pb;
        cam.project(cam.to_view(a), &pa);
        cam.project(cam.to_view(b), &pb);
        const Eigen::Vector2f fd = (pb - pa) / 0.1f;
        EXPECT_NEAR(s[i].d_px_d_x(0, k), fd.x(), 2e-2 + 1e-2 * std::abs(fd.x()));
        EXPECT_NEAR(s[i].d_px_d_x(1, k), fd.y(), 2e-2 + 1e-2 * std::abs(fd.y()));
      }
      // The sample's pixel is the projection of its head-frame position.
      Eigen::Vector2f px;
      cam.project(cam.to_view(s[i].x_in_head), &px);
      EXPECT_LT((px - s[i].px).norm(), 1e-3);
    }
  }
}

TEST(Synthesizer, WarmRunAllocatesNothing) {
  const auto& c = corpus();
  const int n = neutral();
  TextureSet set;
  ASSERT_TRUE(capture_textures(c.model, c.mesh, c.truth.rig, {c.capture_frame(n)}, &set).ok());
  fit_blending(c.model, c.mesh, &set);
  for (bool images : {false, true}) {
    SynthOptions opt;
    opt.textures = 1;
    opt.images = images;
    Synthesizer synth(c.model, c.mesh, set, c.truth.rig, opt);
    Synthesis out;
    model::Params p = c.model.postures[size_t(n)].params;
    synth.run(p, c.pose_of(n), &out);
    p[model::kJawOpening] += 1;
    EXPECT_EQ(test_alloc::allocations_in([&] { synth.run(p, c.pose_of(n), &out); }), 0)
        << "images " << images;
  }
}

}  // namespace
}  // namespace mother::render
