// Monocular rigs (a camera without a mirror, natural issue): calib::Rig::make_monocular /
// without_mirror, projection and triangulation without a mirror, the `mirror: none` rig.yaml
// (round trip, contradictions refused), and the two-view rig.yaml byte for byte as before.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>

#include "calib/rig.hpp"

namespace mother::calib {
namespace {

// What `Rig::save` wrote for this rig before monocular rigs existed (the code of commit HEAD at
// the time, compiled alone): a two-view rig must keep these bytes.
constexpr const char* kTwoViewBefore = R"YAML(%YAML:1.0
---
image_width: 640
image_height: 480
K: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 6.1250000000000000e+02, 0., 3.2125000000000000e+02, 0.,
       6.1175000000000000e+02, 2.3850000000000000e+02, 0., 0., 1. ]
dist: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -1.2500000000000000e-01, 6.2500000000000000e-02,
       1.0000000000000000e-03, -2.0000000000000000e-03,
       1.0000000000000000e-02 ]
split_direct: [ 0, 0, 320, 480 ]
split_mirror: [ 320, 0, 320, 480 ]
split_flip_mirror: 1
mirror_normal: [ 5.9999999999999998e-01, 0., 8.0000000000000004e-01 ]
mirror_distance_mm: 4.3325000000000000e+02
rms_direct_px: 1.2500000000000000e-01
rms_mirror_px: 2.5000000000000000e-01
rms_all_px: 1.8750000000000000e-01
frames_used: 42
date: "2026-12-13T08:00:00Z"
intrinsics_only: 0
)YAML";

Rig two_view_rig() {
  Rig rig;
  rig.image_size = {640, 480};
  rig.K = cv::Matx33d(612.5, 0, 321.25, 0, 611.75, 238.5, 0, 0, 1);
  rig.dist = {-0.125, 0.0625, 0.001, -0.002, 0.01};
  rig.split.direct = {0, 0, 320, 480};
  rig.split.mirror = {320, 0, 320, 480};
  rig.mirror_normal = Eigen::Vector3d(0.6, 0, 0.8);
  rig.mirror_distance_mm = 433.25;
  rig.rms_direct_px = 0.125, rig.rms_mirror_px = 0.25, rig.rms_all_px = 0.1875;
  rig.frames_used = 42;
  rig.date = "2026-12-13T08:00:00Z";
  return rig;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::string temp(const std::string& name) { return testing::TempDir() + "/" + name; }

void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

TEST(RigMonocular, MadeFromTheIntrinsicsIsOneWholeFrameView) {
  const Rig two = two_view_rig();
  const Rig m = Rig::make_monocular(two.image_size, two.K, two.dist);
  EXPECT_FALSE(m.has_mirror());
  EXPECT_TRUE(two.has_mirror());
  EXPECT_EQ(m.split.direct, (capture::PixelRect{0, 0, 640, 480}));
  EXPECT_EQ(m.split.mirror, capture::PixelRect{});
  EXPECT_FALSE(m.split.has_mirror());
  std::string why;
  EXPECT_TRUE(m.check(&why)) << why;
  // without_mirror keeps the camera: K, dist, size, its direct residual and provenance.
  const Rig w = two.without_mirror();
  EXPECT_FALSE(w.has_mirror());
  EXPECT_EQ(w.image_size, two.image_size);
  for (int i = 0; i < 9; ++i) EXPECT_EQ(w.K.val[i], two.K.val[i]);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(w.dist[i], two.dist[i]);
  EXPECT_EQ(w.split.direct, m.split.direct);
  EXPECT_EQ(w.rms_direct_px, 0.125);
  EXPECT_EQ(w.frames_used, 42);
  EXPECT_EQ(w.date, two.date);
  EXPECT_TRUE(w.check(&why)) << why;
}

TEST(RigMonocular, ProjectsDirectOnlyAndCannotTriangulate) {
  const Rig two = two_view_rig();
  const Rig m = two.without_mirror();
  const Eigen::Vector3d x(-20, 15, 450);
  const Rig::Projection p = m.project(x), q = two.project(x);
  ASSERT_TRUE(p.direct_valid);
  EXPECT_FALSE(p.mirror_valid);
  EXPECT_EQ(p.direct, q.direct);  // the same camera: the same pixel
  // A point right of the old split line is now in the (whole-frame) direct view.
  const Rig::Projection r = m.project(Eigen::Vector3d(60, 0, 450));
  EXPECT_GT(r.direct.x, 320);
  EXPECT_TRUE(r.direct_valid);
  EXPECT_FALSE(two.project(Eigen::Vector3d(60, 0, 450)).direct_valid);
  EXPECT_FALSE(m.triangulate(p.direct, p.direct).ok);
}

TEST(RigMonocular, CheckRefusesAMirrorRectangleOrIntrinsicsOnly) {
  Rig m = two_view_rig().without_mirror();
  std::string why;
  m.split.mirror = {320, 0, 320, 480};
  EXPECT_FALSE(m.check(&why));
  EXPECT_NE(why.find("split_mirror"), std::string::npos) << why;
  m.split.mirror = {};
  m.intrinsics_only = true;
  EXPECT_FALSE(m.check(&why));
  EXPECT_NE(why.find("intrinsics_only"), std::string::npos) << why;
  // A two-view rig with an empty mirror rectangle is still damaged, not monocular.
  Rig two = two_view_rig();
  two.split.mirror = {};
  EXPECT_FALSE(two.check(&why));
  EXPECT_NE(why.find("split_mirror"), std::string::npos) << why;
}

TEST(RigMonocular, SaveLoadRoundTripWritesMirrorNone) {
  const Rig m = two_view_rig().without_mirror();
  const std::string path = temp("rig_mono_roundtrip.yaml");
  ASSERT_TRUE(m.save(path).ok());
  const std::string text = read_text(path);
  EXPECT_NE(text.find("mirror: none"), std::string::npos) << text;
  for (const char* k : {"split_mirror", "mirror_normal", "mirror_distance_mm", "intrinsics_only"})
    EXPECT_EQ(text.find(k), std::string::npos) << k << " in\n" << text;
  Rig back;
  const base::Status s = Rig::load(path, &back, false, /*allow_monocular=*/true);
  ASSERT_TRUE(s.ok()) << s.message;
  EXPECT_FALSE(back.has_mirror());
  EXPECT_EQ(back.image_size, m.image_size);
  for (int i = 0; i < 9; ++i) EXPECT_DOUBLE_EQ(back.K.val[i], m.K.val[i]);
  for (int i = 0; i < 5; ++i) EXPECT_DOUBLE_EQ(back.dist[i], m.dist[i]);
  EXPECT_EQ(back.split.direct, m.split.direct);
  EXPECT_EQ(back.split.mirror, capture::PixelRect{});
  EXPECT_DOUBLE_EQ(back.rms_direct_px, 0.125);
  EXPECT_EQ(back.frames_used, 42);
  EXPECT_EQ(back.date, m.date);
  // Saved again: the same bytes.
  const std::string again = temp("rig_mono_roundtrip2.yaml");
  ASSERT_TRUE(back.save(again).ok());
  EXPECT_EQ(read_text(again), text);
  std::remove(path.c_str());
  std::remove(again.c_str());
}

TEST(RigMonocular, ContradictionsAndBadMirrorValuesAreRefusedNamingTheKey) {
  const std::string good = temp("rig_mono_good.yaml");
  ASSERT_TRUE(two_view_rig().without_mirror().save(good).ok());
  const std::string text = read_text(good);
  struct Case {
    std::string edit, key;
  };
  for (const Case& c : {Case{"mirror_normal: [ 1., 0., 0. ]\n", "mirror_normal"},
                        Case{"split_mirror: [ 320, 0, 320, 480 ]\n", "split_mirror"},
                        Case{"intrinsics_only: 1\n", "intrinsics_only"}}) {
    const std::string path = temp("rig_mono_bad.yaml");
    write_text(path, text + c.edit);
    Rig r;
    const base::Status s = Rig::load(path, &r, false, true);
    EXPECT_FALSE(s.ok()) << c.edit;
    EXPECT_NE(s.message.find(c.key), std::string::npos) << s.message;
    EXPECT_NE(s.message.find(path), std::string::npos) << s.message;
  }
  // `mirror:` with anything but none.
  std::string yes = text;
  yes.replace(yes.find("mirror: none"), 12, "mirror: yes");
  const std::string path = temp("rig_mono_yes.yaml");
  write_text(path, yes);
  Rig r;
  const base::Status s = Rig::load(path, &r, false, true);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message.find("'mirror' must be 'none'"), std::string::npos) << s.message;
  // A two-view file still needs its mirror keys: the old message.
  std::string two = read_text(good);
  two.replace(two.find("mirror: none\n"), 13, "");
  write_text(path, two);
  const base::Status t = Rig::load(path, &r, false, true);
  EXPECT_FALSE(t.ok());
  EXPECT_NE(t.message.find("missing 'split_mirror'"), std::string::npos) << t.message;
  std::remove(path.c_str());
  std::remove(good.c_str());
}

TEST(RigMonocular, TwoViewRigFileKeepsItsBytesAndLoadsAsBefore) {
  const std::string path = temp("rig_two_view_bytes.yaml");
  ASSERT_TRUE(two_view_rig().save(path).ok());
  EXPECT_EQ(read_text(path), std::string(kTwoViewBefore));
  // The old bytes load to the same rig, a two-view one.
  write_text(path, kTwoViewBefore);
  Rig back;
  const base::Status s = Rig::load(path, &back);
  ASSERT_TRUE(s.ok()) << s.message;
  EXPECT_TRUE(back.has_mirror());
  const Rig want = two_view_rig();
  EXPECT_EQ(back.split.direct, want.split.direct);
  EXPECT_EQ(back.split.mirror, want.split.mirror);
  EXPECT_LT((back.mirror_normal - want.mirror_normal).norm(), 1e-15);
  EXPECT_EQ(back.mirror_distance_mm, want.mirror_distance_mm);
  EXPECT_EQ(back.rms_mirror_px, 0.25);
  std::remove(path.c_str());
}

TEST(RigMonocular, RefusedWhereTwoViewsAreNeeded) {
  const std::string path = temp("rig_mono_refused.yaml");
  ASSERT_TRUE(two_view_rig().without_mirror().save(path).ok());
  Rig r;
  const base::Status s = Rig::load(path, &r);  // calibrate, measure, build-model, textures
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.code, base::Status::kBadInput);
  EXPECT_NE(s.message.find("without a mirror"), std::string::npos) << s.message;
  EXPECT_NE(s.message.find(path), std::string::npos) << s.message;
  std::remove(path.c_str());
}

TEST(RigMonocular, IntrinsicsOnlyRigDropsToMonocular) {
  Rig grid = two_view_rig();
  grid.intrinsics_only = true;
  const Rig m = grid.without_mirror();
  EXPECT_FALSE(m.intrinsics_only);
  std::string why;
  EXPECT_TRUE(m.check(&why)) << why;
}

}  // namespace
}  // namespace mother::calib
