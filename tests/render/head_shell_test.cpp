// tests/render/head_shell_test.cpp — the generic skull, hair and neck behind the avatar face
// (render/head_shell.hpp): its size follows the face, it is closed and faces outward, it is its
// own mirror image, its skin is the texture's, bad options are errors.
#include "render/head_shell.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "render/avatar_face.hpp"
#include "render/blend.hpp"
#include "tests/render/render_util.hpp"

namespace mother::render {
namespace {

using testing::corpus;

TEST(HeadShell, FitsTheFaceFacesOutwardAndMirrorsItself) {
  const auto& c = corpus();
  TextureSet set;
  std::vector<CaptureFrame> frames;
  for (int i : pick_extremes(c.model, 5)) frames.push_back(c.capture_frame(i));
  ASSERT_TRUE(capture_textures(c.model, c.mesh, c.truth.rig, frames, &set).ok());
  AvatarFace face;
  ASSERT_TRUE(build_avatar_face(c.model, c.mesh, set, {}, &face).ok());
  // The outline: some vertices, none of the lips' (the mouth opening is not an outline).
  const std::vector<uint8_t> outline = face_outline(face.mesh);
  ASSERT_EQ(outline.size(), size_t(face.mesh.vertex_count()));
  int on = 0, lips = 0;
  for (size_t t = 0; t < face.mesh.triangles.size(); ++t)
    for (int i : face.mesh.triangles[t])
      lips += face.mesh.triangle_group[t] == 0 && outline[size_t(i)];
  for (uint8_t b : outline) on += b;
  std::printf("[head-shell] outline: %d of %d vertices\n", on, face.mesh.vertex_count());
  EXPECT_GT(on, 20);
  EXPECT_EQ(lips, 0);
  HeadShellOptions o;
  HeadShell s;
  ASSERT_TRUE(build_head_shell(face.mesh, &face.textures, o, &s).ok());
  const int S = o.segments, R = o.rings;
  EXPECT_EQ(int(s.triangles.size()), 2 * S + 2 * S * (R - 2) + 2 * S * 6);
  ASSERT_EQ(s.vertices.size(), s.bgr.size());
  ASSERT_EQ(s.vertices.size(), s.normals.size());
  // Size: the skull is wider than the face and reaches above it.
  double ymax = 0, ztop = -1e9;
  for (int i = 0; i < face.mesh.vertex_count(); ++i) {
    ymax = std::max(ymax, std::abs(face.mesh.vertex_mean[3 * i + 1]));
    ztop = std::max(ztop, face.mesh.vertex_mean[3 * i + 2]);
  }
  std::printf(
      "[head-shell] face half-width %.1f mm, top %.1f; skull axes %.1f %.1f %.1f mm, "
      "centre (%.1f, %.1f, %.1f); %zu vertices, %zu triangles; skin BGR %.0f %.0f %.0f\n",
      ymax, ztop, s.skull_axes.x(), s.skull_axes.y(), s.skull_axes.z(), s.skull_centre.x(),
      s.skull_centre.y(), s.skull_centre.z(), s.vertices.size(), s.triangles.size(), s.skin_bgr[0],
      s.skin_bgr[1], s.skin_bgr[2]);
  EXPECT_NEAR(s.skull_axes.y(), o.skull_width * ymax, 1e-3);  // (float vertices)
  EXPECT_GT(s.skull_centre.z() + s.skull_axes.z(), ztop + 10);
  EXPECT_LT(s.skull_centre.x(), 0);  // behind the incisors
  // Outward: every triangle's normal points away from its body's axis (skull centre, or the
  // neck's vertical axis) and agrees with its corners' normals.
  int inward = 0, disagree = 0;
  for (const auto& t : s.triangles) {
    const Eigen::Vector3f a = s.vertices[size_t(t[0])], b = s.vertices[size_t(t[1])],
                          cc = s.vertices[size_t(t[2])];
    const Eigen::Vector3f n = (b - a).cross(cc - a);
    if (n.norm() < 1e-6f) continue;
    const Eigen::Vector3f sum =
        s.normals[size_t(t[0])] + s.normals[size_t(t[1])] + s.normals[size_t(t[2])];
    disagree += n.dot(sum) <= 0;
    const Eigen::Vector3f centre = s.skull_centre.cast<float>();
    inward += (t[0] < (R - 1) * S + 2) && n.dot((a + b + cc) / 3 - centre) <= 0;
  }
  EXPECT_EQ(inward, 0);
  EXPECT_EQ(disagree, 0);
  // Its own mirror image: every vertex has one with y negated (same x, z, colour).
  int unmatched = 0;
  for (size_t i = 0; i < s.vertices.size(); ++i) {
    const Eigen::Vector3f m(s.vertices[i].x(), -s.vertices[i].y(), s.vertices[i].z());
    bool found = false;
    for (size_t j = 0; j < s.vertices.size() && !found; ++j)
      found = (s.vertices[j] - m).norm() < 1e-3f && (s.bgr[j] - s.bgr[i]).norm() < 1e-3f;
    unmatched += !found;
  }
  EXPECT_EQ(unmatched, 0);
  // Skin from the texture: skin-like (R > G > B), not the option's default.
  EXPECT_GT(s.skin_bgr[2], s.skin_bgr[1]);
  EXPECT_GT(s.skin_bgr[1], s.skin_bgr[0]);
  EXPECT_GT((s.skin_bgr - o.skin_bgr).norm(), 1);
  HeadShell bare;
  ASSERT_TRUE(build_head_shell(face.mesh, nullptr, o, &bare).ok());
  EXPECT_LT((bare.skin_bgr - o.skin_bgr).norm(), 1e-6);
  // Baked light: the arrays hold 9 floats per triangle; light 0 leaves the colours.
  std::vector<float> pos, rgb;
  EXPECT_EQ(shell_triangle_arrays(bare, 0, {1, 0, 0.6f}, &pos, &rgb), int(bare.triangles.size()));
  ASSERT_EQ(pos.size(), bare.triangles.size() * 9);
  ASSERT_EQ(rgb.size(), pos.size());
  const int v0 = bare.triangles[0][0];
  EXPECT_NEAR(rgb[0], bare.bgr[size_t(v0)][2] / 255.f, 1e-6);
}

TEST(HeadShell, BadInputsAreErrors) {
  const auto& c = corpus();
  HeadShell s;
  HeadShellOptions o;
  o.skull_width = 3;
  base::Status st = build_head_shell(c.mesh, nullptr, o, &s);
  EXPECT_EQ(st.code, EINVAL);
  EXPECT_NE(st.message.find("skull_width"), std::string::npos) << st.message;
  o = {};
  o.hair_bgr = Eigen::Vector3f(0, 0, NAN);
  EXPECT_EQ(build_head_shell(c.mesh, nullptr, o, &s).code, EINVAL);
  FaceMesh empty;
  st = build_head_shell(empty, nullptr, {}, &s);
  EXPECT_EQ(st.code, base::Status::kBadInput) << st.message;
}

}  // namespace
}  // namespace mother::render
