// Damaged bead reference files (<model>.beads.json, written by HeadBeads::save): wrong types,
// NaN/inf, out-of-range counts, sizes that disagree, truncated or empty files — each refused
// at load with one line naming the file and the key (short points used to be read past).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>

#include "model/measure.hpp"

namespace mother::model {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

class BeadsDamage : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = (fs::temp_directory_path() / ("mother_beads_damage_" + std::to_string(::getpid())))
               .string();
    fs::create_directories(dir_);
    HeadBeads h;
    for (int b = 0; b < kBeads; ++b)
      if (b != 4) h.x[size_t(b)] = Eigen::Vector3d(b, -b, 2.0 * b), h.valid[size_t(b)] = true;
    h.rigid[1] = h.rigid[2] = true;
    h.rigid_known = true;
    h.frames_used = 12;
    h.mirror_offset_px = {0.25, -0.5};
    h.mirror_offset_n = 40;
    h.mirror_only = {{1, 2, 3}, {4, 5, 6}};
    for (int p = 0; p < kPoints; ++p)
      if (p != 7) h.chart.set(p, Eigen::Vector3d(p, 0, 1));
    h.has_chart = true;
    good_ = dir_ + "/good.beads.json";
    ASSERT_TRUE(h.save(good_).ok());
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string damaged(const std::string& name, const std::function<void(json&)>& edit) {
    json j;
    std::ifstream(good_) >> j;
    edit(j);
    return write(name, j.dump());
  }
  std::string write(const std::string& name, const std::string& text) {
    const std::string path = dir_ + "/" + name + ".json";
    std::ofstream(path) << text;
    return path;
  }
  void refused(const std::string& path, const std::string& key) {
    HeadBeads h;
    const base::Status s = HeadBeads::load(path, &h);
    ASSERT_FALSE(s.ok()) << path << " was accepted";
    EXPECT_EQ(s.exit_code(), 2) << s.message;
    EXPECT_EQ(s.message.rfind(path + ": ", 0), 0u) << s.message;
    EXPECT_EQ(s.message.find('\n'), std::string::npos) << s.message;
    if (!key.empty()) {
      EXPECT_NE(s.message.find("'" + key), std::string::npos)
          << "no '" << key << " in: " << s.message;
    }
  }

  std::string dir_, good_;
};

TEST_F(BeadsDamage, TheUndamagedFileLoads) {
  HeadBeads h;
  const base::Status s = HeadBeads::load(good_, &h);
  ASSERT_TRUE(s.ok()) << s.message;
  EXPECT_FALSE(h.valid[4]);
  EXPECT_EQ(h.x[9].z(), 18);
  EXPECT_EQ(h.mirror_offset_n, 40);
  EXPECT_EQ(h.mirror_only.size(), 2u);
  EXPECT_TRUE(h.has_chart);
  EXPECT_FALSE(h.chart.valid[7]);
}

TEST_F(BeadsDamage, WrongTypes) {
  refused(damaged("type_rigid", [](json& j) { j["rigid"][0] = "yes"; }), "rigid[0]");
  refused(damaged("type_bead", [](json& j) { j["beads_in_head"][3][2] = "z"; }),
          "beads_in_head[3][2]");
  refused(damaged("type_beads", [](json& j) { j["beads_in_head"] = 32; }), "beads_in_head");
  refused(damaged("type_frames", [](json& j) { j["frames_used"] = 1.5; }), "frames_used");
  refused(damaged("type_known", [](json& j) { j["rigid_known"] = "no"; }), "rigid_known");
}

TEST_F(BeadsDamage, NotFinite) {
  refused(damaged("null_coord", [](json& j) { j["beads_in_head"][3][0] = nullptr; }),
          "beads_in_head[3][0]");
  refused(damaged("null_offset", [](json& j) { j["mirror_offset_px"][1] = nullptr; }),
          "mirror_offset_px[1]");
  refused(damaged("null_chart", [](json& j) { j["chart_in_head"][0][1] = nullptr; }),
          "chart_in_head[0][1]");
  std::string t = [&] {
    json j;
    std::ifstream(good_) >> j;
    j["mirror_only_in_head"][1][2] = 12345.5;
    return j.dump();
  }();
  t.replace(t.find("12345.5"), 7, "-1e400");
  refused(write("inf_mirror_only", t), "");  // the parser refuses the overflow, naming it
}

TEST_F(BeadsDamage, OutOfRange) {
  refused(damaged("neg_frames", [](json& j) { j["frames_used"] = -3; }), "frames_used");
  refused(damaged("zero_n", [](json& j) { j["mirror_offset_n"] = 0; }), "mirror_offset_n");
}

TEST_F(BeadsDamage, SizesThatDisagree) {
  refused(damaged("short_bead",
                  [](json& j) {
                    j["beads_in_head"][6] = {1.0, 2.0};
                  }),
          "beads_in_head[6]");
  refused(damaged("31_beads", [](json& j) { j["beads_in_head"].erase(31); }), "beads_in_head");
  refused(damaged("63_rigid", [](json& j) { j["rigid"].erase(63); }), "rigid");
  refused(damaged("chart_63", [](json& j) { j["chart_in_head"].erase(0); }), "chart_in_head");
  refused(damaged("chart_short", [](json& j) { j["chart_in_head"][2] = {1.0}; }),
          "chart_in_head[2]");
  refused(damaged("mirror_only_short", [](json& j) { j["mirror_only_in_head"][0] = {1.0}; }),
          "mirror_only_in_head[0]");
  refused(damaged("offset_short", [](json& j) { j["mirror_offset_px"] = {0.5}; }),
          "mirror_offset_px");
}

TEST_F(BeadsDamage, TruncatedOrEmpty) {
  refused(write("empty", ""), "");
  const std::string all = [&] {
    std::ifstream in(good_);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }();
  refused(write("cut", all.substr(0, all.size() / 2)), "");
  refused(write("object", "{}"), "rigid");
  refused(damaged("no_beads", [](json& j) { j.erase("beads_in_head"); }), "beads_in_head");
}

}  // namespace
}  // namespace mother::model
