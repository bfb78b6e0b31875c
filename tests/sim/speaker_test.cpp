// Tests of the virtual speaker (sim/speaker.hpp). A tiny orthographic z-buffer rasteriser below
// lets the tests look at the head the way a camera would (front view and the +y profile the
// mirror sees); set MOTHER_SPEAKER_PNG=/some/dir to also write the pictures as PNGs.
#include "sim/speaker.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdlib>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <string>

namespace mother::sim {
namespace {

constexpr float kDeg = 3.14159265f / 180.f;

// Orthographic render: view 0 looks at the face from +x (image right = +y), view 1 looks at
// the speaker's left side from +y (image right = -x). 1 px = 1 / scale mm.
// `window` = (left, top, width, height) in mm of image coordinates (u right, v = -z down).
cv::Mat render(const Mesh& m, int view, float scale, const PointArray* pts = nullptr,
               cv::Rect2f window = {}) {
  if (window.width == 0) window = cv::Rect2f(view == 0 ? -110.f : -60.f, 185.f, 220.f, 340.f);
  const float u0 = window.x, v0 = window.y;
  const int w = int(window.width * scale), h = int(window.height * scale);
  cv::Mat img(h, w, CV_32FC3, cv::Scalar(0.25, 0.2, 0.2)), zbuf(h, w, CV_32F, cv::Scalar(-1e9));
  auto proj = [&](const Eigen::Vector3f& p) {
    return view == 0 ? Eigen::Vector3f((p.y() - u0) * scale, (v0 - p.z()) * scale, p.x())
                     : Eigen::Vector3f((-p.x() - u0) * scale, (v0 - p.z()) * scale, p.y());
  };
  const Eigen::Vector3f dir = view == 0 ? Eigen::Vector3f(1, 0, 0) : Eigen::Vector3f(0, 1, 0);
  const Eigen::Vector3f light = (dir + Eigen::Vector3f(0.3f, -0.3f, 0.6f)).normalized();
  for (size_t i = 0; i < m.triangles.size(); ++i) {
    const auto& t = m.triangles[i];
    Eigen::Vector3f a = proj(m.positions[t[0]]), b = proj(m.positions[t[1]]),
                    c = proj(m.positions[t[2]]);
    float area = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
    if (std::fabs(area) < 1e-9f) continue;
    int x0 = std::max(0, int(std::floor(std::min({a.x(), b.x(), c.x()}))));
    int x1 = std::min(w - 1, int(std::ceil(std::max({a.x(), b.x(), c.x()}))));
    int y0 = std::max(0, int(std::floor(std::min({a.y(), b.y(), c.y()}))));
    int y1 = std::min(h - 1, int(std::ceil(std::max({a.y(), b.y(), c.y()}))));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        float px = x + 0.5f, py = y + 0.5f;
        float wa = ((b.x() - px) * (c.y() - py) - (c.x() - px) * (b.y() - py)) / area;
        float wb = ((c.x() - px) * (a.y() - py) - (a.x() - px) * (c.y() - py)) / area;
        float wc = 1 - wa - wb;
        if (wa < 0 || wb < 0 || wc < 0) continue;
        float z = wa * a.z() + wb * b.z() + wc * c.z();
        if (z <= zbuf.at<float>(y, x)) continue;
        zbuf.at<float>(y, x) = z;
        Eigen::Vector3f n =
            (wa * m.normals[t[0]] + wb * m.normals[t[1]] + wc * m.normals[t[2]]).normalized();
        Eigen::Vector3f col = wa * m.colors[t[0]] + wb * m.colors[t[1]] + wc * m.colors[t[2]];
        if (m.texture[i] >= 0) {
          const cv::Mat& tex = m.textures[m.texture[i]];
          Eigen::Vector2f uv = wa * m.uv[t[0]] + wb * m.uv[t[1]] + wc * m.uv[t[2]];
          int tx = std::clamp(int(uv.x() * tex.cols), 0, tex.cols - 1);
          int ty = std::clamp(int(uv.y() * tex.rows), 0, tex.rows - 1);
          cv::Vec3f tc = tex.at<cv::Vec3f>(ty, tx);  // BGR
          col = col.cwiseProduct(Eigen::Vector3f(tc[2], tc[1], tc[0]));
        }
        float shade = 0.35f + 0.65f * std::max(0.f, n.dot(light));
        col *= shade;
        img.at<cv::Vec3f>(y, x) = cv::Vec3f(col.z(), col.y(), col.x());
      }
  }
  if (pts)
    for (int i = 0; i < kPointCount; ++i) {
      Eigen::Vector3f q = proj((*pts)[i]);
      cv::circle(img, cv::Point(int(q.x()), int(q.y())), 1,
                 i < 32 ? cv::Scalar(1, 0, 1) : cv::Scalar(0, 1, 1), -1);
    }
  return img;
}

void maybe_write(const cv::Mat& linear, const std::string& name) {
  const char* dir = std::getenv("MOTHER_SPEAKER_PNG");
  if (!dir) return;
  cv::Mat g, out;
  cv::pow(cv::max(linear, 0.0), 1 / 2.2, g);
  g.convertTo(out, CV_8UC3, 255.0);
  cv::imwrite(std::string(dir) + "/" + name + ".png", out);
}

// Pixels of `img` (linear BGR) inside `roi` matching a colour class.
int count_pixels(const cv::Mat& img, const cv::Rect& roi, bool (*pred)(const cv::Vec3f&)) {
  int n = 0;
  for (int y = roi.y; y < roi.y + roi.height; ++y)
    for (int x = roi.x; x < roi.x + roi.width; ++x) n += pred(img.at<cv::Vec3f>(y, x));
  return n;
}
bool toothy(const cv::Vec3f& c) { return c[0] > 0.45f && c[1] > 0.45f && c[2] > 0.45f; }
bool bluish(const cv::Vec3f& c) { return c[0] > 2.5f * c[2] && c[0] > 1.8f * c[1] && c[0] > 0.08f; }
bool greenish(const cv::Vec3f& c) {
  return c[1] > 2.5f * c[2] && c[1] > 2.5f * c[0] && c[1] > 0.15f;
}

class SpeakerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    SpeakerOptions o;
    o.texture_size = 512;
    speaker_ = new Speaker(o);
  }
  static void TearDownTestSuite() { delete speaker_; }
  static PointArray points(const Articulators& a, Mesh* mesh = nullptr) {
    Mesh local;
    PointArray p;
    speaker_->pose(a, mesh ? mesh : &local, &p);
    return p;
  }
  static float aperture(const PointArray& p) {
    return (p[32 + 16] - p[32 + 21]).norm();
  }                                                                                 // L17-L22
  static float mouth_width(const PointArray& p) { return (p[32] - p[33]).norm(); }  // L01-L02
  static Speaker* speaker_;
};
Speaker* SpeakerTest::speaker_ = nullptr;

TEST_F(SpeakerTest, DetailedHeadOfHumanSize) {
  Mesh m;
  PointArray p;
  speaker_->pose(Articulators{}, &m, &p);
  EXPECT_GE(m.vertex_count(), 5000u);
  ASSERT_EQ(m.normals.size(), m.vertex_count());
  ASSERT_EQ(m.colors.size(), m.vertex_count());
  ASSERT_EQ(m.uv.size(), m.vertex_count());
  ASSERT_EQ(m.texture.size(), m.triangle_count());
  ASSERT_EQ(m.specular.size(), m.triangle_count());
  ASSERT_EQ(m.textures.size(), 1u);
  EXPECT_EQ(m.textures[0].type(), CV_32FC3);
  Eigen::Vector3f lo = m.positions[0], hi = lo;
  for (const auto& q : m.positions) lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k) ASSERT_LT(size_t(t[k]), m.vertex_count());
  // Nose tip ahead of the incisors, occiput ~19 cm behind the brow, ~15 cm wide skull (+ ears),
  // crown ~17 cm above the occlusal plane, neck below the chin.
  EXPECT_GT(hi.x(), 25.f);
  EXPECT_LT(hi.x(), 45.f);
  EXPECT_LT(lo.x(), -160.f);
  EXPECT_GT(lo.x(), -200.f);
  EXPECT_GT(hi.y(), 70.f);
  EXPECT_LT(hi.y(), 100.f);
  EXPECT_NEAR(lo.y(), -hi.y(), 1.f);
  EXPECT_GT(hi.z(), 150.f);
  EXPECT_LT(hi.z(), 190.f);
  EXPECT_LT(lo.z(), -90.f);
  // Face: the mouth is ~50 mm wide at rest.
  EXPECT_NEAR(mouth_width(p), 50.f, 6.f);
  maybe_write(render(m, 0, 3.f, &p), "rest_front");
  maybe_write(render(m, 1, 3.f, &p), "rest_side");
}

TEST_F(SpeakerTest, PointNamesAndRigidSet) {
  const auto& n = Speaker::point_names();
  ASSERT_EQ(n.size(), size_t(kPointCount));
  EXPECT_EQ(n[0], "B01");
  EXPECT_EQ(n[31], "B32");
  EXPECT_EQ(n[32], "L01");
  EXPECT_EQ(n[61], "L30");
  EXPECT_EQ(n[62], "UT");
  EXPECT_EQ(n[63], "LT");
  EXPECT_EQ(std::set<std::string>(n.begin(), n.end()).size(), n.size());
  const auto& r = Speaker::rigid_points();
  ASSERT_EQ(r.size(), size_t(kPointCount));
  int rigid = 0;
  for (int i = 0; i < kPointCount; ++i) rigid += r[i];
  EXPECT_GE(rigid, 6);
  for (int i = 32; i < kPointCount; ++i) EXPECT_FALSE(r[i]) << n[i];
}

std::vector<Articulators> extremes() {
  std::vector<Articulators> v;
  Articulators a;
  a.jaw_rotation_deg = 25, a.jaw_forward_mm = 4;
  v.push_back(a);
  a = {};
  a.lip_protrusion_mm = 10, a.lip_spread = -1;
  v.push_back(a);
  a = {};
  a.lip_spread = 1, a.lip_closure = 1, a.upper_lip_raise_mm = 5;
  v.push_back(a);
  a = {};
  a.lower_lip_raise_mm = 8, a.larynx_mm = -5, a.jaw_forward_mm = -2;
  v.push_back(a);
  a = {};
  a.asymmetry = 1, a.cheek_puff = 1, a.blink = 1, a.larynx_mm = 5;
  v.push_back(a);
  return v;
}

TEST_F(SpeakerTest, RigidBeadsNeverMoveOthersDo) {
  const PointArray rest = points(Articulators{});
  const auto& rigid = Speaker::rigid_points();
  std::vector<float> moved(kPointCount, 0.f);
  for (const Articulators& a : extremes()) {
    const PointArray p = points(a);
    for (int i = 0; i < kPointCount; ++i) moved[i] = std::max(moved[i], (p[i] - rest[i]).norm());
  }
  for (int i = 0; i < 32; ++i) {
    if (rigid[i]) {
      EXPECT_LT(moved[i], 1e-4f) << Speaker::point_names()[i];
    } else {
      EXPECT_GT(moved[i], 0.5f) << Speaker::point_names()[i];
    }
  }
  // Rigid beads are spread out and not coplanar: a good head pose basis.
  Eigen::Vector3f c = Eigen::Vector3f::Zero();
  int n = 0;
  for (int i = 0; i < 32; ++i)
    if (rigid[i]) c += rest[i], ++n;
  c /= float(n);
  Eigen::Matrix3f cov = Eigen::Matrix3f::Zero();
  for (int i = 0; i < 32; ++i)
    if (rigid[i]) cov += (rest[i] - c) * (rest[i] - c).transpose();
  Eigen::Vector3f ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f>(cov / float(n)).eigenvalues();
  EXPECT_GT(std::sqrt(ev(0)), 5.f);  // mm of spread off the best plane
  EXPECT_GT(std::sqrt(ev(2)), 20.f);
}

TEST_F(SpeakerTest, IncisorsFollowTheCondyleRotation) {
  const PointArray rest = points(Articulators{});
  EXPECT_LT(rest[62].norm(), 1e-6f);
  Articulators a;
  a.jaw_rotation_deg = 15;
  const PointArray p = points(a);
  EXPECT_LT(p[62].norm(), 1e-6f);  // UT is rigid with the skull
  // LT turns about the condyle axis (x = -85, z = 10): down ~21 mm, back ~5 mm.
  const Eigen::Vector2f c(-85.f, 10.f), r0(rest[63].x() - c.x(), rest[63].z() - c.y());
  const float th = 15 * kDeg;
  const Eigen::Vector2f expect(c.x() + std::cos(th) * r0.x() + std::sin(th) * r0.y(),
                               c.y() - std::sin(th) * r0.x() + std::cos(th) * r0.y());
  EXPECT_NEAR(p[63].x(), expect.x(), 1e-3f);
  EXPECT_NEAR(p[63].z(), expect.y(), 1e-3f);
  EXPECT_LT(p[63].z() - rest[63].z(), -18.f);
  EXPECT_LT(p[63].x() - rest[63].x(), -2.f);
  EXPECT_NEAR(p[63].y(), 0.f, 1e-5f);
  a.jaw_forward_mm = 3;
  EXPECT_NEAR(points(a)[63].x() - p[63].x(), 3.f, 1e-3f);
}

TEST_F(SpeakerTest, LipApertureOpensWithJawAndClosesWithEffort) {
  Articulators a;
  const float rest = aperture(points(a));
  EXPECT_LT(rest, 1.5f);
  float prev = rest;
  for (float jaw : {3.f, 6.f, 10.f, 15.f}) {
    a.jaw_rotation_deg = jaw;
    float ap = aperture(points(a));
    EXPECT_GT(ap, prev + 1.f) << jaw;
    prev = ap;
  }
  for (float jaw : {0.f, 4.f, 8.f}) {
    a = {};
    a.jaw_rotation_deg = jaw;
    a.lip_closure = 1;
    EXPECT_LT(aperture(points(a)), 0.2f) << jaw;
    a.lip_closure = 0.5f;
    if (jaw > 0) {
      EXPECT_GT(aperture(points(a)), 0.5f) << jaw;
    }
  }
}

TEST_F(SpeakerTest, SpreadingWidensRoundingNarrows) {
  Articulators a;
  const float rest = mouth_width(points(a));
  a.lip_spread = 1;
  const float spread = mouth_width(points(a));
  a.lip_spread = -1;
  const float round = mouth_width(points(a));
  EXPECT_GT(spread, rest + 5.f);
  EXPECT_LT(round, rest - 8.f);
  // Rounding also brings the corners forward; spreading takes them back.
  Articulators r;
  r.lip_spread = -1;
  EXPECT_GT(points(r)[33].x(), points(Articulators{})[33].x() + 1.f);
  r.lip_spread = 1;
  EXPECT_LT(points(r)[33].x(), points(Articulators{})[33].x() - 1.f);
}

TEST_F(SpeakerTest, NasoGenianWrinkleDarkensWhenSpreading) {
  Mesh rest, spread;
  PointArray p;
  speaker_->pose(Articulators{}, &rest, &p);
  Articulators a;
  a.lip_spread = 1;
  speaker_->pose(a, &spread, &p);
  int darker = 0;
  for (size_t v = 0; v < rest.vertex_count(); ++v) {
    const float r = rest.colors[v].sum(), s = spread.colors[v].sum();
    if (s < 0.8f * r) {
      ++darker;
      const auto& q = rest.positions[v];
      EXPECT_TRUE(std::fabs(q.y()) > 12 && std::fabs(q.y()) < 40 && q.z() > -20 && q.z() < 30)
          << q.transpose();
    }
  }
  EXPECT_GT(darker, 20);
}

TEST_F(SpeakerTest, DeformationIsNonlinear) {
  Mesh m0, ma, mb, mab, m2a;
  PointArray p;
  Articulators zero, a, b, ab, a2;
  a.jaw_rotation_deg = 12;
  b.lip_spread = -1, b.lip_protrusion_mm = 8;
  ab.jaw_rotation_deg = 12, ab.lip_spread = -1, ab.lip_protrusion_mm = 8;
  a2.jaw_rotation_deg = 24;
  speaker_->pose(zero, &m0, &p);
  speaker_->pose(a, &ma, &p);
  speaker_->pose(b, &mb, &p);
  speaker_->pose(ab, &mab, &p);
  speaker_->pose(a2, &m2a, &p);
  float sup = 0, hom = 0;
  for (size_t v = 0; v < m0.vertex_count(); ++v) {
    const auto& o = m0.positions[v];
    sup = std::max(sup,
                   ((mab.positions[v] - o) - (ma.positions[v] - o) - (mb.positions[v] - o)).norm());
    hom = std::max(hom, ((m2a.positions[v] - o) - 2.f * (ma.positions[v] - o)).norm());
  }
  EXPECT_GT(sup, 1.f);
  EXPECT_GT(hom, 1.f);
}

TEST_F(SpeakerTest, TopologyFixedAndDeterministic) {
  Mesh m1, m2;
  PointArray p1, p2;
  speaker_->pose(Articulators{}, &m1, &p1);
  Articulators a;
  a.jaw_rotation_deg = 10, a.lip_protrusion_mm = 5, a.blink = 1;
  speaker_->pose(a, &m1, &p1);  // reuse
  speaker_->pose(a, &m2, &p2);  // fresh
  ASSERT_EQ(m1.triangles.size(), m2.triangles.size());
  for (size_t i = 0; i < m1.triangles.size(); ++i) ASSERT_EQ(m1.triangles[i], m2.triangles[i]);
  for (size_t v = 0; v < m1.vertex_count(); ++v) ASSERT_EQ(m1.positions[v], m2.positions[v]);
  for (int i = 0; i < kPointCount; ++i) ASSERT_EQ(p1[i], p2[i]);

  SpeakerOptions o;
  o.texture_size = 256;
  Speaker s1(o), s2(o);
  o.seed = 2;
  Speaker s3(o);
  Mesh a1, a2, a3;
  s1.pose(a, &a1, &p1);
  s2.pose(a, &a2, &p2);
  s3.pose(a, &a3, &p2);
  EXPECT_EQ(cv::norm(a1.textures[0], a2.textures[0], cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a1.textures[0], a3.textures[0], cv::NORM_INF), 0.01);
}

TEST_F(SpeakerTest, GreenBeadsBlueLips) {
  Mesh m;
  PointArray p;
  speaker_->pose(Articulators{}, &m, &p);
  // Every bead centre has green sphere vertices around it, on the speaker's left or midline.
  for (int b = 0; b < 32; ++b) {
    int green = 0;
    for (size_t v = 0; v < m.vertex_count(); ++v)
      if ((m.positions[v] - p[b]).norm() < 1.6f) {
        const auto& c = m.colors[v];
        green += c.y() > 0.5f && c.x() < 0.2f && c.z() < 0.2f;
      }
    EXPECT_GT(green, 20) << b;
    EXPECT_GT(p[b].y(), -1.f) << b;
  }
  // Lip points are on blue vertices.
  for (int i = 32; i < 62; ++i) {
    bool found = false;
    for (size_t v = 0; v < m.vertex_count() && !found; ++v)
      if ((m.positions[v] - p[i]).norm() < 1e-5f) {
        const auto& c = m.colors[v];
        found = c.z() > 3 * c.x() && c.z() > 2 * c.y();
      }
    EXPECT_TRUE(found) << Speaker::point_names()[i];
  }
}

TEST_F(SpeakerTest, PicturesShowTeethBlueLipsAndBeads) {
  Mesh m;
  PointArray p;
  speaker_->pose(Articulators{}, &m, &p);
  const float s = 3.f;
  const cv::Rect mouth(int((-20 + 110) * s), int((185 - 8) * s), int(40 * s), int(30 * s));
  cv::Mat front = render(m, 0, s), side = render(m, 1, s);
  EXPECT_LT(count_pixels(front, mouth, toothy), 20);
  EXPECT_GT(count_pixels(front, mouth, bluish), 1500);
  EXPECT_GT(count_pixels(side, cv::Rect(0, 0, side.cols, side.rows), greenish), 150);
  Articulators a;
  a.jaw_rotation_deg = 15;
  speaker_->pose(a, &m, &p);
  front = render(m, 0, s, &p);
  maybe_write(render(m, 0, 8.f, &p, cv::Rect2f(-45, 40, 90, 70)), "jaw15_mouth");
  maybe_write(front, "jaw15_front");
  maybe_write(render(m, 1, s, &p), "jaw15_side");
  EXPECT_GT(count_pixels(render(m, 0, s), mouth, toothy), 300);
  for (const auto& [name, art] :
       std::vector<std::pair<std::string, Articulators>>{{"spread",
                                                          [] {
                                                            Articulators x;
                                                            x.lip_spread = 1;
                                                            x.jaw_rotation_deg = 4;
                                                            return x;
                                                          }()},
                                                         {"round",
                                                          [] {
                                                            Articulators x;
                                                            x.lip_spread = -1;
                                                            x.lip_protrusion_mm = 8;
                                                            return x;
                                                          }()},
                                                         {"closure",
                                                          [] {
                                                            Articulators x;
                                                            x.lip_closure = 1;
                                                            x.jaw_rotation_deg = 6;
                                                            return x;
                                                          }()},
                                                         {"labiodental",
                                                          [] {
                                                            Articulators x;
                                                            x.lower_lip_raise_mm = 6;
                                                            x.upper_lip_raise_mm = 2;
                                                            x.jaw_rotation_deg = 3;
                                                            return x;
                                                          }()},
                                                         {"nuisance", [] {
                                                            Articulators x;
                                                            x.blink = 1;
                                                            x.cheek_puff = 1;
                                                            x.asymmetry = 1;
                                                            return x;
                                                          }()}}) {
    speaker_->pose(art, &m, &p);
    maybe_write(render(m, 0, 8.f, &p, cv::Rect2f(-45, 40, 90, 70)), name + "_front");
    maybe_write(render(m, 1, 8.f, &p, cv::Rect2f(-40, 40, 90, 70)), name + "_side");
    maybe_write(render(m, 0, 6.f, &p, cv::Rect2f(-55, 80, 110, 60)), name + "_eyes");
  }
}

// Closed parts face outward (a renderer may cull back faces): their signed volume is positive.
TEST_F(SpeakerTest, ClosedPartsFaceOutward) {
  Mesh m;
  PointArray p;
  speaker_->pose(Articulators{}, &m, &p);
  auto volume = [&](auto pred) {
    double v = 0;
    int n = 0;
    for (const auto& t : m.triangles) {
      if (!pred(m.colors[t[0]]) || !pred(m.colors[t[1]]) || !pred(m.colors[t[2]])) continue;
      v += m.positions[t[0]].cast<double>().dot(
               m.positions[t[1]].cast<double>().cross(m.positions[t[2]].cast<double>())) /
           6.0;
      ++n;
    }
    EXPECT_GT(n, 100);
    return v;
  };
  const Eigen::Vector3f tooth(0.86f, 0.83f, 0.74f), tongue(0.62f, 0.20f, 0.21f),
      bead(0.05f, 0.6f, 0.1f), blue(0.05f, 0.12f, 0.55f);
  auto is = [](const Eigen::Vector3f& ref) {
    return [ref](const Eigen::Vector3f& c) { return (c - ref).norm() < 1e-4f; };
  };
  EXPECT_GT(volume(is(tooth)), 2000.0);  // 16 teeth of ~0.3 cm^3
  EXPECT_GT(volume(is(tongue)), 3000.0);
  EXPECT_GT(volume(is(bead)), 32 * 0.8 * 4.0 / 3.0 * M_PI * 1.5 * 1.5 * 1.5);
  // The skin (nearly closed: mouth and eye openings) encloses the head's volume (~4 litres).
  double skin = 0;
  for (size_t i = 0; i < m.triangles.size(); ++i) {
    if (m.texture[i] < 0) continue;
    const auto& t = m.triangles[i];
    skin += m.positions[t[0]].cast<double>().dot(
                m.positions[t[1]].cast<double>().cross(m.positions[t[2]].cast<double>())) /
            6.0;
  }
  EXPECT_GT(skin, 3.0e6);
  EXPECT_LT(skin, 8.0e6);
}

TEST(SpeakerOptionsTest, NoBeadsNaturalLips) {
  SpeakerOptions o;
  o.texture_size = 256;
  o.beads = false;
  o.lip_makeup = false;
  Speaker plain(o);
  o.beads = true;
  o.lip_makeup = true;
  Speaker marked(o);
  Mesh a, b;
  PointArray pa, pb;
  plain.pose(Articulators{}, &a, &pa);
  marked.pose(Articulators{}, &b, &pb);
  EXPECT_LT(a.vertex_count(), b.vertex_count());
  for (int i = 0; i < kPointCount; ++i) EXPECT_LT((pa[i] - pb[i]).norm(), 1e-5f) << i;
  int green = 0, blue = 0;
  for (const auto& c : a.colors) {
    green += c.y() > 0.5f && c.x() < 0.2f;
    blue += c.z() > 0.5f && c.x() < 0.1f;
  }
  EXPECT_EQ(green, 0);
  EXPECT_EQ(blue, 0);
  // A mesh posed by another speaker is replaced, not patched.
  plain.pose(Articulators{}, &b, &pb);
  EXPECT_EQ(b.vertex_count(), a.vertex_count());
}

TEST(SpeakerOptionsTest, Check) {
  SpeakerOptions o;
  std::string why;
  EXPECT_TRUE(o.check(&why));
  o.bead_diameter_mm = 9;
  EXPECT_FALSE(o.check(&why));
  EXPECT_NE(why.find("bead"), std::string::npos);
  o = {};
  o.texture_size = 10;
  EXPECT_FALSE(o.check(&why));
  o = {};
  o.wrinkle_strength = -1;
  EXPECT_FALSE(o.check(&why));
}

TEST(ArticulatorsTest, NamesValuesLerp) {
  Articulators a, b;
  b.jaw_rotation_deg = 10, b.blink = 1;
  ASSERT_EQ(Articulators::names().size(), a.values().size());
  EXPECT_EQ(Articulators::names()[0], "jaw_rotation_deg");
  Articulators m = Articulators::lerp(a, b, 0.5f);
  EXPECT_FLOAT_EQ(m.jaw_rotation_deg, 5.f);
  EXPECT_FLOAT_EQ(m.to_map().at("blink"), 0.5f);
}

}  // namespace
}  // namespace mother::sim
