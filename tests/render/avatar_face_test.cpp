// Tests of the avatar's face (render/avatar_face.hpp): the symmetric mesh (welded seam, flipped
// windings, exact mirror images, triangle counts), the cleaned textures (no bead green, no
// make-up blue at several postures, where the measured face has plenty), and the left/right
// symmetry of a frontal render. Renders with OpenGL under a display (xvfb-run -a), else with
// the CPU synthesis on the same mesh and textures. MOTHER_KEEP_TEST_FILES=1 keeps the pictures
// in /tmp/mother_avatar_face/.
#include "render/avatar_face.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "render/avatar_camera.hpp"
#include "render/avatar_outline.hpp"
#include "render/blend.hpp"
#include "render/gl_avatar.hpp"
#include "render/gl_context.hpp"
#include "render/synth.hpp"
#include "tests/render/render_util.hpp"

namespace mother::render {
namespace {

using testing::corpus;
using Counts = testing::ColourCounts;
using testing::count_bead_and_makeup;

const Eigen::Vector3f kKey(255, 0, 255);  // background no face pixel has

// Captured textures of the corpus fixture (5 farthest postures, true poses), and the avatar
// face built from them — once per process.
struct Fixture {
  TextureSet textures;
  AvatarFace face, uncleaned;
};
const Fixture& fixture() {
  static Fixture* f = [] {
    auto* f = new Fixture;
    const auto& c = corpus();
    std::vector<CaptureFrame> frames;
    for (int p : pick_extremes(c.model, 5)) frames.push_back(c.capture_frame(p));
    if (!capture_textures(c.model, c.mesh, c.truth.rig, frames, &f->textures).ok()) std::abort();
    fit_blending(c.model, c.mesh, &f->textures);
    if (!build_avatar_face(c.model, c.mesh, f->textures, {}, &f->face).ok()) std::abort();
    AvatarFaceOptions raw;
    raw.clean = false;
    if (!build_avatar_face(c.model, c.mesh, f->textures, raw, &f->uncleaned).ok()) std::abort();
    return f;
  }();
  return *f;
}

std::string keep_dir() {
  if (!std::getenv("MOTHER_KEEP_TEST_FILES")) return "";
  const std::string d = "/tmp/mother_avatar_face";
  std::filesystem::create_directories(d);
  return d;
}

// The avatar picture of (mesh, textures): OpenGL when there is a display, else the CPU
// synthesis seen by the same camera (as render/offscreen.cpp composes it).
class Painter {
 public:
  Painter(const FaceMesh& mesh, const TextureSet& tex, bool symmetric, bool mirror) {
    const auto& c = corpus();
    AvatarCameraOptions co;
    co.symmetric = symmetric;
    co.mirror = mirror;
    camera_ = AvatarCamera::frontal(c.model, co);
    std::string why;
    if (display_available(&why)) {
      GlContextOptions go;
      go.visible = false;
      if (GlContext::create(go, &gl_).ok()) {
        GlAvatarOptions ao;
        ao.background_bgr = kKey;
        if (!GlAvatarRenderer::create(c.model, mesh, tex, camera_, ao, &glr_).ok()) glr_.reset();
      }
    }
    if (!glr_) {
      rig_ = camera_.rig();
      SynthOptions so;
      so.other_view = true;  // as OpenGL draws the avatar
      synth_ = std::make_unique<Synthesizer>(c.model, mesh, tex, rig_, so);
    }
  }
  ~Painter() {
    if (gl_) gl_->make_current();
    glr_.reset();
  }
  bool gl() const { return glr_ != nullptr; }
  cv::Mat draw(const model::Params& p) {
    cv::Mat img;
    if (glr_) {
      gl_->make_current();
      glr_->draw(p, nullptr);
      glr_->read(&img);
      return img;
    }
    synth_->run(p, camera_.camera_from_head, &out_);
    img.create(camera_.height, camera_.width, CV_8UC3);
    img.setTo(cv::Scalar(kKey[0], kKey[1], kKey[2]));
    out_.view[kDirect].bgr.copyTo(img, out_.view[kDirect].mask);
    if (camera_.mirror) cv::flip(img, img, 1);
    return img;
  }

 private:
  AvatarCamera camera_;
  std::unique_ptr<GlContext> gl_;
  std::unique_ptr<GlAvatarRenderer> glr_;
  calib::Rig rig_;
  std::unique_ptr<Synthesizer> synth_;
  Synthesis out_;
};

cv::Mat face_mask(const cv::Mat& bgr) {
  cv::Mat key;
  cv::inRange(bgr, cv::Scalar(kKey[0], kKey[1], kKey[2]), cv::Scalar(kKey[0], kKey[1], kKey[2]),
              key);
  return key == 0;
}

Counts count_colours(const cv::Mat& bgr) { return count_bead_and_makeup(bgr, face_mask(bgr)); }

// Postures: neutral, [a] (jaw open), [u] (rounded, protruded), [i] (spread), closed [p], and
// the five texture postures.
std::vector<std::pair<std::string, model::Params>> postures() {
  std::vector<std::pair<std::string, model::Params>> out;
  model::Params p = model::Params::Zero();
  out.push_back({"neutral", p});
  p[model::kJawOpening] = 2.5;
  p[model::kLipClosing] = -0.8;
  out.push_back({"a", p});
  p = model::Params::Zero();
  p[model::kLipProtrusion] = 2.5;
  p[model::kJawOpening] = 0.5;
  out.push_back({"u", p});
  p = model::Params::Zero();
  p[model::kLipProtrusion] = -2;
  p[model::kLipRaising] = 1;
  out.push_back({"i", p});
  p = model::Params::Zero();
  p[model::kLipClosing] = 2.5;
  out.push_back({"p", p});
  for (const Texture& t : fixture().textures.textures)
    out.push_back({"tex_" + t.posture, t.params});
  return out;
}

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
    std::vector<Eigen::Vector2d> yz(static_cast<size_t>(W));
    std::vector<uint8_t> lip(size_t(W), 0);
    for (int i = 0; i < W; ++i)
      yz[size_t(i)] = f.mesh.vertex_mean.segment<2>(3 * i + 1).cast<double>();
    for (size_t t = 0; t < f.mesh.triangles.size(); ++t)
      if (f.mesh.triangle_group[t] == 0)
        for (int i : f.mesh.triangles[t]) lip[size_t(i)] = 1;
    const BorderFill again = fill_outline_pockets(yz, f.mesh.triangles, lip, {});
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
