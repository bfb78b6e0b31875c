// Tests of the avatar's face (render/avatar_face.hpp): the symmetric mesh (welded seam, flipped
// windings, exact mirror images, triangle counts), the cleaned textures (no bead green, no
// make-up blue at several postures, where the measured face has plenty), and the left/right
// symmetry of a frontal render (the border: avatar_border_test.cpp). Renders with OpenGL under a
// display (xvfb-run -a), else with the CPU synthesis on the same mesh and textures.
// MOTHER_KEEP_TEST_FILES=1 keeps the pictures in /tmp/mother_avatar_face/.
#include "render/avatar_face.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "render/avatar_outline.hpp"
#include "tests/render/avatar_util.hpp"

namespace mother::render {
namespace {

using namespace avatar_testing;  // NOLINT: the shared fixture, painter and postures
using Counts = testing::ColourCounts;
using testing::count_bead_and_makeup;

Counts count_colours(const cv::Mat& bgr) { return count_bead_and_makeup(bgr, face_mask(bgr)); }

TEST(AvatarFace, MeshIsTheWeldedMirrorOfTheHalf) {
  const auto& c = corpus();
  const AvatarFace& f = fixture().face;
  const AvatarFaceStats& st = f.stats;
  const FaceMesh& half = c.mesh;
  const int V = half.vertex_count(), W = f.mesh.vertex_count();
  std::printf(
      "[avatar-mesh] half %d vertices %d triangles; full %d vertices %zu triangles: seam %d "
      "vertices, added %d, dropped %d, mirrored %d, on-seam %d, crossing %d, notches %d closed "
      "by %d\n",
      V, int(half.triangles.size()), W, f.mesh.triangles.size(), st.seam_vertices,
      st.added_vertices, st.dropped_triangles, st.mirrored_triangles, st.seam_triangles,
      st.crossing_triangles, st.seam_notches, st.seam_fill_triangles);
  {  // how clear the seam is: the beads' |y| on and off it
    double on = 0, off = 1e9;
    for (int i = 0; i < model::kBeads; ++i) {
      const double y = std::abs(half.vertex_mean[3 * i + 1]);
      (y < AvatarFaceOptions().seam_tolerance_mm ? on : off) =
          y < AvatarFaceOptions().seam_tolerance_mm ? std::max(on, y) : std::min(off, y);
    }
    std::printf("[avatar-mesh] beads on the seam |y| <= %.2f mm, off it >= %.2f mm\n", on, off);
  }
  // The half's vertices keep their indices and positions.
  EXPECT_EQ(W, V + st.added_vertices);
  EXPECT_EQ(f.mesh.vertex_mean.head(3 * V), half.vertex_mean);
  // Counts: the lips once, every kept skin/sewing triangle twice except those on the seam.
  int lips = 0, other = 0;
  for (uint8_t g : half.triangle_group) (g == 0 ? lips : other)++;
  const int kept_other = other - st.dropped_triangles;
  EXPECT_EQ(int(f.mesh.triangles.size()), lips + 2 * kept_other - st.seam_triangles +
                                              st.seam_fill_triangles + st.hole_fill_triangles +
                                              st.outline_fill_triangles);
  // The outline's notches (the forehead's on the midline, the chin's) filled to its hull.
  std::printf(
      "[avatar-mesh] outline: %d pockets filled by %d triangles (deepest %.1f mm), %d left\n",
      st.outline_pockets, st.outline_fill_triangles, st.outline_deepest_mm,
      st.outline_pockets_left);
  EXPECT_GE(st.outline_fill_triangles, st.outline_pockets);
  EXPECT_LE(st.outline_deepest_mm, AvatarFaceOptions().outline.max_depth_mm);
  {  // the outline is convex now (seen from the front): a second pass finds no notch
    const BorderFill again = notches_left(f.mesh);
    std::printf("[avatar-mesh] outline notches left: %d (and %d too deep or folded)\n",
                again.filled, again.skipped);
    EXPECT_EQ(again.filled, 0);
    EXPECT_EQ(again.skipped, 0);
  }
  // The half's two slits beside the nose (one hole each side after mirroring) are closed.
  std::printf("[avatar-mesh] holes closed %d by %d triangles\n", st.holes_closed,
              st.hole_fill_triangles);
  EXPECT_GE(st.holes_closed, 2);
  EXPECT_EQ(st.holes_closed % 2, 0);  // the face is symmetric: holes come in pairs
  EXPECT_GE(st.hole_fill_triangles, st.holes_closed);
  EXPECT_GE(st.seam_notches, 1);  // the corpus's half has them (between the nose and the lip)
  EXPECT_EQ(st.mirrored_triangles, kept_other - st.seam_triangles);
  EXPECT_GT(st.mirrored_triangles, other / 2);  // most of the skin is on the speaker's left
  EXPECT_LE(st.dropped_triangles, 8);
  EXPECT_GE(st.seam_vertices, 8);  // midline beads + the lips' middle column
  // No duplicate seam vertex: no added vertex is on the seam, and no two vertices coincide
  // there; no vertex is both its own mirror and mirrored.
  const AvatarFaceOptions o;
  std::vector<Eigen::Vector3f> v;
  f.mesh.vertices(model::Params::Zero(), &v);
  for (int j = V; j < W; ++j) EXPECT_GE(std::abs(v[size_t(j)].y()), o.seam_tolerance_mm) << j;
  int seam_half = 0, seam_full = 0;  // vertices on the seam: the same ones
  for (int i = 0; i < W; ++i) seam_full += std::abs(v[size_t(i)].y()) < o.seam_tolerance_mm;
  for (int i = 0; i < V; ++i)
    seam_half += std::abs(half.vertex_mean[3 * i + 1]) < o.seam_tolerance_mm;
  EXPECT_EQ(seam_full, seam_half);
  // Windings across the seam: where a kept and a mirrored triangle meet they use their common
  // edge in opposite directions, never the same one (which would be a fold or a flip). The
  // half mesh itself has a few directed edges used twice (its sewing band against the lip
  // contour); mirroring may copy those, but must add none between a kept and a mirrored one.
  std::map<std::pair<int, int>, std::vector<int>> directed;  // edge -> its triangles
  for (size_t t = 0; t < f.mesh.triangles.size(); ++t) {
    const auto& tr = f.mesh.triangles[t];
    for (int k = 0; k < 3; ++k)
      directed[{tr[size_t(k)], tr[size_t((k + 1) % 3)]}].push_back(int(t));
  }
  std::map<std::pair<int, int>, int> half_directed;
  for (const auto& tr : half.triangles)
    for (int k = 0; k < 3; ++k) ++half_directed[{tr[size_t(k)], tr[size_t((k + 1) % 3)]}];
  int half_twice = 0, full_twice = 0, seam_edges = 0;
  for (const auto& [e, n] : half_directed) half_twice += n > 1;
  for (const auto& [e, ts] : directed) {
    if (ts.size() > 1) {
      ++full_twice;
      for (int t : ts)
        EXPECT_EQ(f.triangle_kind[size_t(t)], f.triangle_kind[size_t(ts[0])])
            << "edge " << e.first << "-" << e.second << ": triangles of two kinds";
    }
    const auto back = directed.find({e.second, e.first});
    if (back == directed.end()) continue;
    for (int t : ts)
      for (int u : back->second)
        seam_edges += f.triangle_kind[size_t(t)] < f.triangle_kind[size_t(u)];
  }
  std::printf("[avatar-mesh] directed edges used twice: half %d, full %d\n", half_twice,
              full_twice);
  EXPECT_LE(full_twice, 2 * half_twice);
  std::printf(
      "[avatar-mesh] %d edges shared by triangles of two kinds (kept, mirrored, notch), opposite "
      "ways\n",
      seam_edges);
  EXPECT_GT(seam_edges, 4);
  // Mirror images: at a posture off the mean, each mirrored bead corner is the reflection of
  // its source corner (exactly: linear in the parameters), the mirrored triangles face away
  // from the head like their sources.
  model::Params p;
  p << 1.5, -1, 0.7, 0.5, -0.8, 0.3;
  std::vector<Eigen::Vector3f> hv;
  half.vertices(p, &hv);
  f.mesh.vertices(p, &v);
  double worst = 0;
  int outward = 0, mirrored = 0;
  for (size_t t = 0; t < f.mesh.triangles.size(); ++t) {
    if (f.triangle_kind[t] != 1) continue;
    ++mirrored;
    const auto& tr = f.mesh.triangles[t];
    const auto& src = half.triangles[size_t(f.triangle_source[t])];
    const Eigen::Vector3f n =
        (v[size_t(tr[1])] - v[size_t(tr[0])]).cross(v[size_t(tr[2])] - v[size_t(tr[0])]);
    const Eigen::Vector3f g = (v[size_t(tr[0])] + v[size_t(tr[1])] + v[size_t(tr[2])]) / 3;
    outward += n.dot(Eigen::Vector3f(g.x() + 60, g.y(), 0)) > 0;
    for (int i : tr) {
      const int s = f.source[size_t(i)];
      if (s >= model::kBeads) continue;  // lip corners sit on the measured other side
      EXPECT_TRUE(std::find(src.begin(), src.end(), s) != src.end());
      const Eigen::Vector3f want(hv[size_t(s)].x(), -hv[size_t(s)].y(), hv[size_t(s)].z());
      worst = std::max(worst, double((v[size_t(i)] - (i == s ? hv[size_t(s)] : want)).norm()));
    }
  }
  std::printf("[avatar-mesh] mirrored bead corners off the reflection by %.2g mm; %d/%d face out\n",
              worst, outward, mirrored);
  EXPECT_LT(worst, 1e-4);
  EXPECT_GE(outward, mirrored * 95 / 100);
  // The textures fit the full mesh.
  for (const Texture& t : f.textures.textures)
    for (const ViewTexture& vt : t.views) {
      EXPECT_EQ(vt.uv.size(), size_t(W));
      EXPECT_EQ(vt.triangle_seen.size(), f.mesh.triangles.size());
    }
}

TEST(AvatarFace, NoBeadGreenNorMakeUpBlueAtAnyPosture) {
  const Fixture& fx = fixture();
  const AvatarFaceStats& st = fx.face.stats;
  std::printf("[avatar-clean] %d bead discs inpainted (%d pixels), %d lip pixels recoloured\n",
              st.beads_inpainted, st.inpainted_pixels, st.recoloured_pixels);
  EXPECT_GT(st.beads_inpainted, 5 * 20);  // 5 textures, most of 32 beads in the direct view
  EXPECT_GT(st.recoloured_pixels, 1000);
  Painter clean(fx.face.mesh, fx.face.textures, true, true);
  Painter raw(fx.uncleaned.mesh, fx.uncleaned.textures, true, true);
  const std::string keep = keep_dir();
  for (const auto& [name, p] : postures()) {
    const cv::Mat a = clean.draw(p), b = raw.draw(p);
    const Counts ca = count_colours(a), cb = count_colours(b);
    std::printf(
        "[avatar-clean] %-12s (%s) face %6d px: green %d blue %d; uncleaned: green %d "
        "blue %d\n",
        name.c_str(), clean.gl() ? "GL" : "CPU", ca.face, ca.green, ca.blue, cb.green, cb.blue);
    EXPECT_GT(ca.face, 640 * 480 / 10) << name;
    EXPECT_EQ(ca.green, 0) << name;
    EXPECT_EQ(ca.blue, 0) << name;
    // The counts can fail: the same face with the real textures has beads and make-up.
    EXPECT_GT(cb.green, 50) << name;
    EXPECT_GT(cb.blue, 200) << name;
    if (!keep.empty()) {
      cv::imwrite(keep + "/clean_" + name + ".png", a);
      cv::imwrite(keep + "/uncleaned_" + name + ".png", b);
    }
  }
  if (!keep.empty()) {
    Painter half(corpus().mesh, fx.textures, false, true);
    cv::imwrite(keep + "/measured_neutral.png", half.draw(model::Params::Zero()));
  }
}

TEST(AvatarFace, FrontalRenderMirrorsItself) {
  const Fixture& fx = fixture();
  Painter painter(fx.face.mesh, fx.face.textures, true, false);
  Painter half(corpus().mesh, fx.textures, true, false);
  for (bool avatar : {true, false}) {
    const cv::Mat img = (avatar ? painter : half).draw(model::Params::Zero());
    cv::Mat flipped;
    cv::flip(img, flipped, 1);
    const cv::Mat ma = face_mask(img), mb = face_mask(flipped);
    const double iou = double(cv::countNonZero(ma & mb)) / std::max(1, cv::countNonZero(ma | mb));
    cv::Mat both = ma & mb, diff;
    cv::erode(both, both, cv::Mat());  // edges differ by rasterisation rules
    cv::absdiff(img, flipped, diff);
    const cv::Scalar m = cv::mean(diff, both);
    const double mad = (m[0] + m[1] + m[2]) / 3;
    std::printf(
        "[avatar-symmetry] %s (%s): mask IoU with its mirror image %.4f, mean |flipped - "
        "picture| %.2f grey levels over %d pixels\n",
        avatar ? "avatar face" : "measured half", painter.gl() ? "GL" : "CPU", iou, mad,
        cv::countNonZero(both));
    if (avatar) {
      EXPECT_GT(iou, 0.97);
      EXPECT_LT(mad, 6.0);
    } else {  // the test can fail: the measured half face is far from symmetric
      EXPECT_LT(iou, 0.9);
    }
  }
}

// Beads the model does not place (a camera-only model leaves out the beads it never named): a
// bead-green disc painted on the middle of seen skin triangles, away from every bead vertex, is
// inpainted too; a green patch far larger than a bead (not a bead) is left alone.
TEST(AvatarFace, BeadsTheModelDoesNotPlaceAreCleanedToo) {
  const auto& c = corpus();
  TextureSet set = fixture().textures;
  ViewTexture& vt = set.textures[0].views[0];
  vt.bgr = vt.bgr.clone();
  double px_per_mm = 0;  // the crop's scale from a seen skin triangle's edge
  // The patch's place: the middle of the seen vertices (on the face, so the cleaning looks there).
  Eigen::Vector2f centre = Eigen::Vector2f::Zero();
  int seen = 0;
  for (size_t t = 0; t < c.mesh.triangles.size(); ++t)
    if (vt.triangle_seen[t])
      for (int i : c.mesh.triangles[t]) centre += vt.uv[size_t(i)], ++seen;
  ASSERT_GT(seen, 0);
  centre /= float(seen);
  constexpr int kPatch = 40;  // px: well above a bead at twice its size (~350 px² here)
  std::vector<cv::Point> dots;
  for (size_t t = 0; t < c.mesh.triangles.size() && dots.size() < 6; ++t) {
    const auto& tri = c.mesh.triangles[t];
    if (c.mesh.triangle_group[t] == 0 || !vt.triangle_seen[t]) continue;
    Eigen::Vector2f m = Eigen::Vector2f::Zero();
    for (int i : tri) m += vt.uv[size_t(i)] / 3;
    bool far = true;  // from every bead vertex of the mesh, and from the other dots
    for (int b = 0; b < model::kBeads; ++b)
      far &= !vt.uv[size_t(b)].allFinite() || (vt.uv[size_t(b)] - m).norm() > 14;
    for (const cv::Point& d : dots) far &= std::hypot(d.x - m.x(), d.y - m.y()) > 30;
    far &= (m - centre).norm() > kPatch;
    if (!far) continue;
    const double mm =
        (c.mesh.vertex_mean.segment<3>(3 * tri[0]) - c.mesh.vertex_mean.segment<3>(3 * tri[1]))
            .norm();
    if (mm > 1) px_per_mm = (vt.uv[size_t(tri[0])] - vt.uv[size_t(tri[1])]).norm() / mm;
    dots.push_back(cv::Point(int(std::lround(m.x())), int(std::lround(m.y()))));
  }
  ASSERT_GE(dots.size(), 3u);
  ASSERT_GT(px_per_mm, 0);
  const int r = std::max(2, int(std::lround(1.5 * px_per_mm)));  // a 3 mm bead
  cv::Mat painted(vt.bgr.size(), CV_8U, cv::Scalar(0));
  for (const cv::Point& d : dots) {
    cv::circle(vt.bgr, d, r, cv::Scalar(60, 200, 70), cv::FILLED, cv::LINE_AA);
    cv::circle(painted, d, r + 1, cv::Scalar(255), cv::FILLED);
  }
  // A green patch on the face, far larger than a bead: not a bead.
  const cv::Rect patch(int(centre.x()) - kPatch / 2, int(centre.y()) - kPatch / 2, kPatch, kPatch);
  ASSERT_EQ(patch & cv::Rect(0, 0, vt.bgr.cols, vt.bgr.rows), patch);
  vt.bgr(patch).setTo(cv::Scalar(60, 200, 70));
  auto greens = [](const cv::Mat& bgr, const cv::Mat& where) {
    int n = 0;
    for (int y = 0; y < bgr.rows; ++y)
      for (int x = 0; x < bgr.cols; ++x) {
        const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
        n += where.at<uint8_t>(y, x) && int(p[1]) - std::max<int>(p[0], p[2]) > 15;
      }
    return n;
  };
  const int before = greens(vt.bgr, painted);
  AvatarFaceStats st;
  ASSERT_TRUE(clean_textures(c.mesh, {}, &set, &st).ok());
  const ViewTexture& out = set.textures[0].views[0];
  const int after = greens(out.bgr, painted);
  cv::Mat patch_mask(out.bgr.size(), CV_8U, cv::Scalar(0));
  patch_mask(patch).setTo(255);
  const int patch_after = greens(out.bgr, patch_mask);
  std::printf(
      "[avatar-unplaced] %zu painted beads (r %d px): %d green pixels before, %d after; %d green "
      "blobs no bead placed; the %dx%d patch keeps %d of %d green pixels\n",
      dots.size(), r, before, after, st.unplaced_green_blobs, patch.width, patch.height,
      patch_after, patch.area());
  EXPECT_GT(before, int(dots.size()) * 8);
  EXPECT_EQ(after, 0);
  EXPECT_GE(st.unplaced_green_blobs, int(dots.size()));
  EXPECT_GT(patch_after, patch.area() * 9 / 10);  // (a placed bead's disc may reach into it)
}

TEST(AvatarFace, BadInputsAreErrors) {
  const auto& c = corpus();
  AvatarFace f;
  AvatarFaceOptions o;
  o.seam_tolerance_mm = 0;
  base::Status s = build_avatar_face(c.model, c.mesh, fixture().textures, o, &f);
  EXPECT_EQ(s.code, EINVAL);
  EXPECT_NE(s.message.find("seam_tolerance_mm"), std::string::npos) << s.message;
  TextureSet t = fixture().textures;
  t.textures[1].views[0].uv.pop_back();
  s = build_avatar_face(c.model, c.mesh, t, {}, &f);
  EXPECT_EQ(s.code, base::Status::kBadInput);
  EXPECT_NE(s.message.find("texture 1"), std::string::npos) << s.message;
}

}  // namespace
}  // namespace mother::render
