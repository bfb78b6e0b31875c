// Damaged rig.yaml files: refused at load with one line naming the file and the key — NaN
// intrinsics or distortion, absurd focal lengths, a non-unit mirror normal, K not 3×3 (OpenCV's
// assertion text must not reach the user), a wrong dist length, split rectangles off the image.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>

#include "calib/rig.hpp"

namespace mother::calib {
namespace {

namespace fs = std::filesystem;

// The keys of a good rig.yaml (OpenCV FileStorage YAML), as text; a case replaces some.
std::map<std::string, std::string> good_keys() {
  return {
      {"image_width", "640"},
      {"image_height", "480"},
      {"K",
       "!!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
       "   data: [ 650., 0., 321.3, 0., 652., 238.2, 0., 0., 1. ]"},
      {"dist",
       "!!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n"
       "   data: [ -0.06, 0.04, 0.0008, -0.0005, 0. ]"},
      {"split_direct", "[ 0, 0, 320, 480 ]"},
      {"split_mirror", "[ 320, 0, 320, 480 ]"},
      {"split_flip_mirror", "1"},
      {"mirror_normal", "[ 7.0710678118654757e-01, 0., 7.0710678118654746e-01 ]"},
      {"mirror_distance_mm", "450."},
      {"rms_all_px", "0.2"},
  };
}

std::string write_rig(const std::string& name, const std::map<std::string, std::string>& edits) {
  std::map<std::string, std::string> keys = good_keys();
  for (const auto& [k, v] : edits) keys[k] = v;
  const std::string path =
      (fs::temp_directory_path() /
       ("mother_rig_damage_" + std::to_string(::getpid()) + "_" + name + ".yaml"));
  std::ofstream f(path);
  f << "%YAML:1.0\n---\n";
  for (const auto& [k, v] : keys) f << k << ": " << v << "\n";
  return path;
}

std::string matrix(int rows, int cols, const std::string& data) {
  return "!!opencv-matrix\n   rows: " + std::to_string(rows) +
         "\n   cols: " + std::to_string(cols) + "\n   dt: d\n   data: [ " + data + " ]";
}

// Refused as bad input in one line that starts with the file, names `key` and leaks no OpenCV.
void expect_refused(const std::string& name, const std::map<std::string, std::string>& edits,
                    const std::string& key, const std::string& also = "") {
  const std::string path = write_rig(name, edits);
  Rig r;
  const base::Status s = Rig::load(path, &r);
  ASSERT_FALSE(s.ok()) << name << " was accepted";
  EXPECT_EQ(s.exit_code(), 2) << s.message;
  EXPECT_EQ(s.message.rfind(path + ": ", 0), 0u) << s.message;
  EXPECT_NE(s.message.find("'" + key + "'"), std::string::npos) << name << ": " << s.message;
  if (!also.empty()) EXPECT_NE(s.message.find(also), std::string::npos) << s.message;
  EXPECT_EQ(s.message.find("OpenCV"), std::string::npos) << s.message;
  EXPECT_EQ(s.message.find("Assertion"), std::string::npos) << s.message;
  EXPECT_EQ(s.message.find('\n'), std::string::npos) << s.message;
  std::remove(path.c_str());
}

TEST(RigFileDamage, TheGoodTextLoads) {
  const std::string path = write_rig("good", {});
  Rig r;
  const base::Status s = Rig::load(path, &r);
  ASSERT_TRUE(s.ok()) << s.message;
  EXPECT_DOUBLE_EQ(r.K(0, 2), 321.3);
  EXPECT_DOUBLE_EQ(r.dist[0], -0.06);
  EXPECT_NEAR(r.mirror_normal.norm(), 1, 1e-15);
  // A hand-written distortion list is read like the matrix.
  const std::string list =
      write_rig("dist_list", {{"dist", "[ -0.06, 0.04, 0.0008, -0.0005, 0 ]"}});
  ASSERT_TRUE(Rig::load(list, &r).ok());
  EXPECT_DOUBLE_EQ(r.dist[2], 0.0008);
  std::remove(path.c_str());
  std::remove(list.c_str());
}

TEST(RigFileDamage, NonFiniteIntrinsicsAndDistortion) {
  expect_refused("cx_nan", {{"K", matrix(3, 3, "650., 0., .nan, 0., 652., 238.2, 0., 0., 1.")}},
                 "K", "finite");
  expect_refused("fy_inf", {{"K", matrix(3, 3, "650., 0., 321., 0., .inf, 238.2, 0., 0., 1.")}},
                 "K");
  expect_refused("dist_nan", {{"dist", matrix(1, 5, "-0.06, .nan, 0., 0., 0.")}}, "dist");
  expect_refused("dist_huge", {{"dist", matrix(1, 5, "-0.06, 1e9, 0., 0., 0.")}}, "dist");
  expect_refused("distance_nan", {{"mirror_distance_mm", ".nan"}}, "mirror_distance_mm");
  expect_refused("distance_neg", {{"mirror_distance_mm", "-450."}}, "mirror_distance_mm");
  expect_refused("rms_nan", {{"rms_all_px", ".nan"}}, "rms_*_px");
}

TEST(RigFileDamage, AbsurdFocalLengthsAndPrincipalPoints) {
  expect_refused("fx_zero", {{"K", matrix(3, 3, "0., 0., 321.3, 0., 652., 238.2, 0., 0., 1.")}},
                 "K", "focal length");
  expect_refused("fx_neg", {{"K", matrix(3, 3, "-650., 0., 321.3, 0., 652., 238.2, 0., 0., 1.")}},
                 "K", "focal length");
  // > 100 × the width: every projection lands near the principal point, "rms 0.00 lost".
  expect_refused("fx_huge", {{"K", matrix(3, 3, "1e6, 0., 321.3, 0., 652., 238.2, 0., 0., 1.")}},
                 "K", "focal length");
  expect_refused("cx_out", {{"K", matrix(3, 3, "650., 0., 5000., 0., 652., 238.2, 0., 0., 1.")}},
                 "K", "principal point");
  expect_refused("k_last_row",
                 {{"K", matrix(3, 3, "650., 0., 321.3, 0., 652., 238.2, 0., 0., 2.")}}, "K");
}

TEST(RigFileDamage, KNotThreeByThreeAndWrongDistLength) {
  // One row's worth of data missing: OpenCV asserts inside FileStorage (issue 29's leak).
  expect_refused("k_short", {{"K", matrix(3, 3, "650., 0., 321.3, 0., 652., 238.2")}}, "K",
                 "must be 3×3");
  expect_refused("k_2x3", {{"K", matrix(2, 3, "650., 0., 321.3, 0., 652., 238.2")}}, "K",
                 "must be 3×3");
  expect_refused("k_scalar", {{"K", "650"}}, "K");
  expect_refused("dist_4", {{"dist", matrix(1, 4, "-0.06, 0.04, 0.0008, -0.0005")}}, "dist",
                 "5 coefficients");
  expect_refused("dist_list_6", {{"dist", "[ 0, 0, 0, 0, 0, 0 ]"}}, "dist", "5 coefficients");
  expect_refused("width_text", {{"image_width", "wide"}}, "image_width");
}

TEST(RigFileDamage, MirrorNormalNotUnit) {
  expect_refused("normal_short", {{"mirror_normal", "[ 0.5, 0., 0.5 ]"}}, "mirror_normal");
  expect_refused("normal_zero", {{"mirror_normal", "[ 0., 0., 0. ]"}}, "mirror_normal");
  expect_refused("normal_nan", {{"mirror_normal", "[ .nan, 0., 0.7071 ]"}}, "mirror_normal");
  expect_refused("normal_two", {{"mirror_normal", "[ 0.7071, 0.7071 ]"}}, "mirror_normal");
}

TEST(RigFileDamage, SplitRectanglesOutsideTheImage) {
  expect_refused("split_wide", {{"split_direct", "[ 0, 0, 700, 480 ]"}}, "split_direct");
  expect_refused("split_neg", {{"split_mirror", "[ -5, 0, 320, 480 ]"}}, "split_mirror");
  expect_refused("split_empty", {{"split_mirror", "[ 320, 0, 0, 480 ]"}}, "split_mirror");
  // x + w overflows an int: must not wrap around into "inside".
  expect_refused("split_overflow", {{"split_direct", "[ 2147483000, 0, 2000, 480 ]"}},
                 "split_direct");
  expect_refused("split_three", {{"split_direct", "[ 0, 0, 320 ]"}}, "split_direct");
}

TEST(RigFileDamage, UnparsableYamlIsOneCleanLine) {
  const std::string path = (fs::temp_directory_path() /
                            ("mother_rig_damage_syntax_" + std::to_string(::getpid()) + ".yaml"));
  std::ofstream(path) << "%YAML:1.0\n---\nK: [ 1, 2\nimage_width: {\n";
  Rig r;
  const base::Status s = Rig::load(path, &r);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.exit_code(), 2);
  EXPECT_EQ(s.message.rfind(path + ": ", 0), 0u) << s.message;
  EXPECT_EQ(s.message.find("OpenCV("), std::string::npos) << s.message;
  EXPECT_EQ(s.message.find('\n'), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("line 4"), std::string::npos) << s.message;  // where, for the user
  std::remove(path.c_str());
}

}  // namespace
}  // namespace mother::calib
