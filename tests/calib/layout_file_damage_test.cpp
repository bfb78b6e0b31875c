// Damaged target layouts: refused at load with one line naming the file and the key — a
// negative, zero or NaN tag size, NaN in target_from_head or the corners, a non-rigid
// target_from_head (they used to load, and calibration ran on).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "calib/layout.hpp"

namespace mother::calib {
namespace {

namespace fs = std::filesystem;

// One tag by its corners, one by centre and axes with its own size.
const std::string kGood = R"(family: tag36h11
tag_size_mm: 26
target_from_head:
  - [1, 0, 0, -45]
  - [0, 1, 0, 0]
  - [0, 0, 1, 0]
  - [0, 0, 0, 1]
tags:
  - id: 0
    corners:
      - [12, -13, -81.5]
      - [12, 13, -81.5]
      - [12, 13, -55.5]
      - [12, -13, -55.5]
  - id: 6
    center: [40, 56, -80]
    x_axis: [1, 0, 0]
    y_axis: [0, 0, -1]
    size_mm: 20
)";

// kGood with the first `from` replaced by `to`, written to a file.
std::string write_layout(const std::string& name, const std::string& from, const std::string& to) {
  std::string text = kGood;
  if (!from.empty()) {
    const size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
  }
  const std::string path =
      (fs::temp_directory_path() /
       ("mother_layout_damage_" + std::to_string(::getpid()) + "_" + name + ".yaml"));
  std::ofstream(path) << text;
  return path;
}

void expect_refused(const std::string& name, const std::string& from, const std::string& to,
                    const std::string& key) {
  const std::string path = write_layout(name, from, to);
  TargetLayout L;
  const base::Status s = TargetLayout::load(path, &L);
  ASSERT_FALSE(s.ok()) << name << " was accepted";
  EXPECT_EQ(s.exit_code(), 2) << s.message;
  EXPECT_EQ(s.message.rfind(path + ": ", 0), 0u) << s.message;
  EXPECT_NE(s.message.find("'" + key + "'"), std::string::npos) << name << ": " << s.message;
  EXPECT_EQ(s.message.find('\n'), std::string::npos) << s.message;
  std::remove(path.c_str());
}

TEST(LayoutFileDamage, TheGoodTextLoads) {
  const std::string path = write_layout("good", "", "");
  TargetLayout L;
  const base::Status s = TargetLayout::load(path, &L);
  ASSERT_TRUE(s.ok()) << s.message;
  ASSERT_EQ(L.tags.size(), 2u);
  EXPECT_DOUBLE_EQ(L.tags[1].size_mm, 20);
  std::remove(path.c_str());
}

TEST(LayoutFileDamage, NegativeZeroOrNaNTagSize) {
  expect_refused("size_neg", "tag_size_mm: 26", "tag_size_mm: -26", "tag_size_mm");
  expect_refused("size_zero", "tag_size_mm: 26", "tag_size_mm: 0", "tag_size_mm");
  expect_refused("size_nan", "tag_size_mm: 26", "tag_size_mm: .nan", "tag_size_mm");
  expect_refused("size_inf", "tag_size_mm: 26", "tag_size_mm: .inf", "tag_size_mm");
  expect_refused("size_text", "tag_size_mm: 26", "tag_size_mm: big", "tag_size_mm");
  expect_refused("tag_size_neg", "size_mm: 20", "size_mm: -20", "tags[1].size_mm");
  expect_refused("tag_size_nan", "size_mm: 20", "size_mm: .nan", "tags[1].size_mm");
}

TEST(LayoutFileDamage, NonFiniteOrNonRigidTargetFromHead) {
  expect_refused("tfh_nan", "[1, 0, 0, -45]", "[1, 0, 0, .nan]", "target_from_head");
  expect_refused("tfh_rot_nan", "[0, 1, 0, 0]", "[0, .nan, 0, 0]", "target_from_head");
  expect_refused("tfh_scaled", "[1, 0, 0, -45]", "[2, 0, 0, -45]", "target_from_head");
  expect_refused("tfh_sheared", "[0, 1, 0, 0]", "[0.3, 1, 0, 0]", "target_from_head");
  expect_refused("tfh_mirror", "[1, 0, 0, -45]", "[-1, 0, 0, -45]", "target_from_head");
  expect_refused("tfh_row3", "[0, 0, 0, 1]", "[0, 0, 1, 1]", "target_from_head");
  expect_refused("tfh_short", "  - [0, 0, 0, 1]\n", "", "target_from_head");
}

TEST(LayoutFileDamage, NonFiniteCornersAndAxes) {
  expect_refused("corner_nan", "[12, -13, -81.5]", "[.nan, -13, -81.5]", "tags[0].corners");
  expect_refused("center_inf", "center: [40, 56, -80]", "center: [40, .inf, -80]",
                 "tags[1].center");
  expect_refused("axis_nan", "x_axis: [1, 0, 0]", "x_axis: [.nan, 0, 0]", "tags[1].x_axis");
  expect_refused("id_text", "id: 6", "id: six", "tags[1].id");
}

}  // namespace
}  // namespace mother::calib
