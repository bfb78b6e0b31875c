// Tests of the avatar face's border (render/avatar_face.hpp, render/avatar_outline.hpp) on the
// corpus fixture: a speaker whose beads leave the nose's ridge bare gets no gap and no hole, and
// the face's border shows skin, not the wall behind the speaker. Renders with OpenGL under a
// display (xvfb-run -a), else with the CPU synthesis. MOTHER_KEEP_TEST_FILES=1 keeps the
// pictures in /tmp/mother_avatar_face/.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "render/avatar_face.hpp"
#include "render/avatar_outline.hpp"
#include "tests/render/avatar_util.hpp"

namespace mother::render {
namespace {

using namespace avatar_testing;  // NOLINT: the shared fixture, painter and postures

// A speaker whose beads leave the nose's ridge and the forehead's middle bare: the half mesh
// without its skin triangles within 20 mm of the midline above the nose's tip. Mirrored, the
// two halves would leave a V-shaped gap from the forehead down to the nose; the medial border
// edges close it to their mirror images, and the outline has no notch left.
TEST(AvatarFace, BareRidgeLeavesNoGap) {
  const auto& c = corpus();
  FaceMesh half = c.mesh;
  TextureSet tex = fixture().textures;
  std::vector<uint8_t> drop(half.triangles.size(), 0);
  int dropped = 0;
  for (size_t t = 0; t < half.triangles.size(); ++t) {
    if (half.triangle_group[t] == 0) continue;
    double y = 0, z = 0;
    for (int i : half.triangles[t])
      y += half.vertex_mean[3 * i + 1] / 3, z += half.vertex_mean[3 * i + 2] / 3;
    if (std::abs(y) < 20 && z > 30) drop[t] = 1, ++dropped;
  }
  auto keep = [&](auto* v) {
    size_t k = 0;
    for (size_t t = 0; t < drop.size(); ++t)
      if (!drop[t]) (*v)[k++] = (*v)[t];
    v->resize(k);
  };
  keep(&half.triangles);
  keep(&half.triangle_group);
  for (Texture& tx : tex.textures)
    for (ViewTexture& vt : tx.views) keep(&vt.triangle_seen);
  AvatarFace f;
  ASSERT_TRUE(build_avatar_face(c.model, half, tex, {}, &f).ok());
  const BorderFill left = notches_left(f.mesh);
  std::printf(
      "[avatar-ridge] %d triangles taken off the ridge; notches closed %d by %d "
      "triangles, pockets %d; notches left %d (and %d too deep or folded)\n",
      dropped, f.stats.seam_notches, f.stats.seam_fill_triangles, f.stats.outline_pockets,
      left.filled, left.skipped);
  // No hole: no closable border loop left in the mesh, and no background showing through the
  // frontal picture's upper 55 % (above the mouth's opening).
  std::vector<Eigen::Vector3d> pos(size_t(f.mesh.vertex_count()));
  std::vector<uint8_t> lip(pos.size(), 0);
  for (size_t i = 0; i < pos.size(); ++i)
    pos[i] = f.mesh.vertex_mean.segment<3>(3 * long(i)).cast<double>();
  for (size_t t = 0; t < f.mesh.triangles.size(); ++t)
    if (f.mesh.triangle_group[t] == 0)
      for (int i : f.mesh.triangles[t]) lip[size_t(i)] = 1;
  const int holes = fill_holes(pos, f.mesh.triangles, lip).filled;
  Painter painter(f.mesh, f.textures, true, false);
  const cv::Mat img = painter.draw(model::Params::Zero()), face = face_mask(img);
  std::vector<std::vector<cv::Point>> outline;
  cv::findContours(face.clone(), outline, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  cv::Mat filled(img.size(), CV_8U, cv::Scalar(0));
  cv::drawContours(filled, outline, -1, cv::Scalar(255), cv::FILLED);
  const cv::Rect box = cv::boundingRect(filled);
  const cv::Mat upper = (filled & ~face)(cv::Rect(box.x, box.y, box.width, box.height * 55 / 100));
  const int see_through = cv::countNonZero(upper);
  std::printf(
      "[avatar-ridge] holes the mesh still has: %d; background pixels through the upper "
      "face: %d\n",
      holes, see_through);
  if (!keep_dir().empty()) cv::imwrite(keep_dir() + "/bare_ridge.png", img);
  EXPECT_EQ(holes, 0);
  EXPECT_EQ(see_through, 0);
  EXPECT_GE(dropped, 4);
  EXPECT_GT(f.stats.seam_notches, fixture().face.stats.seam_notches);
  EXPECT_EQ(left.filled, 0);
  EXPECT_EQ(left.skipped, 0);
}

// The border: pixels of a frontal render 2–10 px inside the face's silhouette whose chroma
// is far (> 12, CIE a*, b*) from the face's median — the wall behind the speaker, sampled where
// the measured mesh reaches past the face (the jaw's sides, seen edge-on by the direct view) —
// are fewer than with every triangle drawn from the direct view where it saw it (the test can
// fail: grazing_cos 0 is that rule).
int background_on_border(const cv::Mat& img, int* ring_px) {
  // The silhouette (its holes filled: the key colour shows through the mouth), the outer 2 px
  // left out (blended with the key colour).
  cv::Mat face(img.size(), CV_8U, cv::Scalar(0)), inner, lab;
  std::vector<std::vector<cv::Point>> outline;
  cv::findContours(face_mask(img), outline, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  cv::drawContours(face, outline, -1, cv::Scalar(255), cv::FILLED);
  cv::erode(face, face, cv::getStructuringElement(cv::MORPH_ELLIPSE, {5, 5}));
  cv::erode(face, inner, cv::getStructuringElement(cv::MORPH_ELLIPSE, {17, 17}));
  const cv::Mat ring = face & ~inner;
  cv::cvtColor(img, lab, cv::COLOR_BGR2Lab);
  std::vector<int> a, b;
  for (int y = 0; y < lab.rows; ++y)
    for (int x = 0; x < lab.cols; ++x)
      if (inner.at<uint8_t>(y, x))
        a.push_back(lab.at<cv::Vec3b>(y, x)[1]), b.push_back(lab.at<cv::Vec3b>(y, x)[2]);
  std::nth_element(a.begin(), a.begin() + long(a.size() / 2), a.end());
  std::nth_element(b.begin(), b.begin() + long(b.size() / 2), b.end());
  int n = 0;
  *ring_px = cv::countNonZero(ring);
  for (int y = 0; y < lab.rows; ++y)
    for (int x = 0; x < lab.cols; ++x)
      if (ring.at<uint8_t>(y, x)) {
        const cv::Vec3b c = lab.at<cv::Vec3b>(y, x);
        n += std::hypot(c[1] - a[a.size() / 2], c[2] - b[b.size() / 2]) > 12;
      }
  return n;
}

TEST(AvatarFace, BorderShowsSkinNotTheWallBehind) {
  const auto& c = corpus();
  const Fixture& fx = fixture();
  AvatarFaceOptions direct;  // the previous rule: the direct view wherever it saw, no fill
  direct.grazing_cos = 0;
  direct.background_chroma = 0;
  AvatarFace old;
  ASSERT_TRUE(build_avatar_face(c.model, c.mesh, fx.textures, direct, &old).ok());
  EXPECT_EQ(old.stats.squarer_view, 0);
  EXPECT_EQ(old.stats.border_pixels_filled, 0);
  Painter now(fx.face.mesh, fx.face.textures, true, false),
      before(old.mesh, old.textures, true, false);
  int worse = 0, total = 0, total0 = 0;
  for (const auto& [name, p] : postures()) {
    int ring = 0, ring0 = 0;
    const cv::Mat a = now.draw(p), b = before.draw(p);
    const int n = background_on_border(a, &ring), n0 = background_on_border(b, &ring0);
    if (!keep_dir().empty()) {
      cv::imwrite(keep_dir() + "/border_" + name + ".png", a);
      cv::imwrite(keep_dir() + "/border_direct_" + name + ".png", b);
    }
    std::printf(
        "[avatar-border] %-12s (%s): background-coloured border pixels %d of %d; drawn "
        "from the direct view wherever it saw: %d of %d\n",
        name.c_str(), now.gl() ? "GL" : "CPU", n, ring, n0, ring0);
    worse += n > n0 || (n0 > 0 && n == n0);
    total += n, total0 += n0;
  }
  std::printf(
      "[avatar-border] %d (texture, triangle) pairs drawn from the mirror view, %d wall pixels "
      "filled\n",
      fx.face.stats.squarer_view, fx.face.stats.border_pixels_filled);
  EXPECT_GT(fx.face.stats.squarer_view, 0);
  EXPECT_EQ(worse, 0);
  EXPECT_LE(total, total0 / 5) << "got " << total << " background-coloured border pixels, "
                               << total0 << " before";
  // The fill, where the wall does show in the rim's triangles (the demo's camera-only model has
  // it at the lower jaw's corners; the fixture's true-pose crops end inside the face there): the
  // bottom 8 rows of every direct crop painted wall-grey, as if the chin's triangles reached past
  // it. Filled, the face's border shows far less of it; the face 20 px inside its silhouette is
  // the same picture as without the fill (eyes, brows, nostrils, lips untouched).
  TextureSet walled = fx.textures;
  for (Texture& t : walled.textures) {
    cv::Mat& d = t.views[0].bgr;
    d = d.clone();
    d.rowRange(std::max(0, d.rows - 8), d.rows).setTo(cv::Scalar(176, 178, 178));
  }
  AvatarFace filled, unfilled;
  AvatarFaceOptions nofill;
  nofill.background_chroma = 0;
  ASSERT_TRUE(build_avatar_face(c.model, c.mesh, walled, {}, &filled).ok());
  ASSERT_TRUE(build_avatar_face(c.model, c.mesh, walled, nofill, &unfilled).ok());
  Painter pf(filled.mesh, filled.textures, true, false),
      pu(unfilled.mesh, unfilled.textures, true, false);
  int wall_f = 0, wall_u = 0, changed = 0, inside_px = 0;
  for (const auto& [name, p] : postures()) {
    int ring = 0;
    const cv::Mat a = pf.draw(p), b = pu.draw(p);
    wall_f += background_on_border(a, &ring);
    wall_u += background_on_border(b, &ring);
    cv::Mat inside, diff;
    cv::erode(face_mask(a), inside, cv::getStructuringElement(cv::MORPH_ELLIPSE, {41, 41}));
    cv::absdiff(a, b, diff);
    cv::cvtColor(diff, diff, cv::COLOR_BGR2GRAY);
    changed += cv::countNonZero((diff > 2) & inside);
    inside_px += cv::countNonZero(inside);
    if (!keep_dir().empty()) {
      cv::imwrite(keep_dir() + "/wall_filled_" + name + ".png", a);
      cv::imwrite(keep_dir() + "/wall_unfilled_" + name + ".png", b);
    }
  }
  std::printf(
      "[avatar-border] a painted wall: %d pixels filled in the crops; background-coloured "
      "border pixels %d (unfilled: %d); pixels changed 20 px inside the face %d of %d\n",
      filled.stats.border_pixels_filled, wall_f, wall_u, changed, inside_px);
  EXPECT_GT(filled.stats.border_pixels_filled, 0);
  EXPECT_GT(wall_u, 100);  // the test can fail: the painted wall shows
  EXPECT_LE(wall_f, wall_u / 4);
  EXPECT_EQ(changed, 0);
}

}  // namespace
}  // namespace mother::render
