// Damaged points.json and truth JSON files: every one is refused at load with one line naming
// the file and the key (short arrays used to be read past their end: the ASan reads of issue 29;
// NaN/inf points, wrong types and wrong sizes used to load). Good files load as before.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>

#include "model/eval_truth.hpp"
#include "model/points.hpp"

namespace mother::model {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

class JsonDamage : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(
        (fs::temp_directory_path() / ("mother_points_damage_" + std::to_string(::getpid())))
            .string());
    fs::remove_all(*dir_);
    fs::create_directories(*dir_);
    // A points file of three frames, one point missing, one pose missing.
    PointsFile pf;
    pf.rigid.assign(kPoints, false);
    pf.rigid[3] = pf.rigid[7] = true;
    for (int f = 0; f < 3; ++f) {
      MeasuredFrame m;
      m.index = 10 + f;
      m.label = f == 1 ? "a" : "";
      for (int i = 0; i < kPoints; ++i)
        if (i != 5) m.points.set(i, Eigen::Vector3d(i, f, 0.5 * i));
      if (f != 2) m.camera_from_head = Eigen::Matrix4d::Identity();
      pf.frames.push_back(m);
    }
    ASSERT_TRUE(save_points(good_points(), pf).ok());
    // The truth fixture cut to its first three frames.
    json t;
    std::ifstream(std::string(MOTHER_SOURCE_DIR) + "/fixtures/corpus.truth.json") >> t;
    t["frames"].erase(t["frames"].begin() + 3, t["frames"].end());
    std::ofstream(good_truth()) << t.dump();
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static std::string good_points() { return *dir_ + "/good.points.json"; }
  static std::string good_truth() { return *dir_ + "/good.truth.json"; }

  // Writes `good` edited by `edit` as NAME.json and returns its path.
  static std::string damaged(const std::string& good, const std::string& name,
                             const std::function<void(json&)>& edit) {
    json j;
    std::ifstream(good) >> j;
    edit(j);
    const std::string path = *dir_ + "/" + name + ".json";
    std::ofstream(path) << j.dump();
    return path;
  }
  static std::string text(const std::string& name, const std::string& content) {
    const std::string path = *dir_ + "/" + name + ".json";
    std::ofstream(path) << content;
    return path;
  }

  // Refused, as bad input, in one line starting with the file and naming `key`.
  static void expect_refused(const base::Status& s, const std::string& path,
                             const std::string& key) {
    ASSERT_FALSE(s.ok()) << path << " was accepted";
    EXPECT_EQ(s.exit_code(), 2) << s.message;
    EXPECT_EQ(s.message.rfind(path + ": ", 0), 0u) << s.message;
    EXPECT_EQ(s.message.find('\n'), std::string::npos) << s.message;
    if (!key.empty()) {  // "": the parser refuses it, naming line and column instead of a key
      EXPECT_NE(s.message.find("'" + key), std::string::npos)
          << "no '" << key << " in: " << s.message;
    }
  }
  static void points_refused(const std::string& path, const std::string& key) {
    PointsFile pf;
    expect_refused(load_points(path, &pf), path, key);
  }
  static void truth_refused(const std::string& path, const std::string& key) {
    Truth t;
    expect_refused(load_truth(path, &t), path, key);
  }

  static std::string* dir_;
};
std::string* JsonDamage::dir_ = nullptr;

TEST_F(JsonDamage, TheUndamagedFilesLoad) {
  PointsFile pf;
  base::Status s = load_points(good_points(), &pf);
  ASSERT_TRUE(s.ok()) << s.message;
  ASSERT_EQ(pf.frames.size(), 3u);
  EXPECT_EQ(pf.frames[1].label, "a");
  EXPECT_EQ(pf.frames[0].points.count_valid(), kPoints - 1);
  EXPECT_FALSE(pf.frames[2].camera_from_head.has_value());
  EXPECT_TRUE(pf.rigid[7]);
  // The whole truth fixture, as before: every non-null pixel, the normalised mirror normal.
  const std::string full = std::string(MOTHER_SOURCE_DIR) + "/fixtures/corpus.truth.json";
  Truth t;
  s = load_truth(full, &t);
  ASSERT_TRUE(s.ok()) << s.message;
  json j;
  std::ifstream(full) >> j;
  ASSERT_EQ(t.frames.size(), j["frames"].size());
  EXPECT_EQ(t.rig.image_size.width, j["rig"]["image_size"][0].get<int>());
  EXPECT_NEAR(t.rig.mirror_normal.norm(), 1, 1e-12);
  EXPECT_EQ(t.rig.K(0, 0), j["rig"]["K"][0][0].get<double>());
  for (size_t f = 0; f < t.frames.size(); f += 17)
    for (int i = 0; i < kPoints; ++i) {
      const json& px = j["frames"][f]["points_px"]["mirror"][size_t(i)];
      ASSERT_EQ(t.frames[f].mirror_px[size_t(i)].has_value(), !px.is_null());
      if (!px.is_null()) {
        EXPECT_EQ(t.frames[f].mirror_px[size_t(i)]->x(), px[0].get<double>());
      }
      EXPECT_EQ(t.frames[f].points.x[size_t(i)].z(),
                j["frames"][f]["points_in_head"][size_t(i)][2].get<double>());
    }
}

TEST_F(JsonDamage, PointsWrongType) {
  const std::string g = good_points();
  points_refused(damaged(g, "p_type_frames", [](json& j) { j["frames"] = "all"; }), "frames");
  points_refused(damaged(g, "p_type_index", [](json& j) { j["frames"][1]["index"] = "one"; }),
                 "frames[1].index");
  points_refused(
      damaged(g, "p_type_coord", [](json& j) { j["frames"][0]["points_in_head"][4][1] = "x"; }),
      "frames[0].points_in_head[4][1]");
  points_refused(damaged(g, "p_type_rigid", [](json& j) { j["rigid"][2] = 1; }), "rigid[2]");
  points_refused(damaged(g, "p_type_label", [](json& j) { j["frames"][0]["label"] = 3; }),
                 "frames[0].label");
}

TEST_F(JsonDamage, PointsNotFinite) {
  // JSON has no NaN: a coordinate written as null inside a point, or overflowing to inf.
  points_refused(damaged(good_points(), "p_null_coord",
                         [](json& j) { j["frames"][2]["points_in_head"][9][0] = nullptr; }),
                 "frames[2].points_in_head[9][0]");
  points_refused(text("p_inf",
                      [] {
                        std::string s;
                        std::ifstream in(*dir_ + "/good.points.json");
                        s.assign(std::istreambuf_iterator<char>(in), {});
                        const size_t at = s.find("\"points_in_head\"");
                        const size_t num =
                            s.find_first_of("-0123456789", s.find('[', s.find('[', at) + 1));
                        return s.replace(num, 1, "1e999");  // refused by the parser (overflow)
                      }()),
                 "");
  points_refused(damaged(good_points(), "p_pose_null",
                         [](json& j) { j["frames"][0]["camera_from_head"][2][3] = nullptr; }),
                 "frames[0].camera_from_head[2][3]");
}

TEST_F(JsonDamage, PointsOutOfRange) {
  points_refused(
      damaged(good_points(), "p_neg_index", [](json& j) { j["frames"][0]["index"] = -4; }),
      "frames[0].index");
  points_refused(
      damaged(good_points(), "p_dup_index", [](json& j) { j["frames"][2]["index"] = 10; }),
      "frames[2].index");
  points_refused(damaged(good_points(), "p_names", [](json& j) { j["point_names"][40] = "L99"; }),
                 "point_names");
}

TEST_F(JsonDamage, PointsSizesThatDisagree) {
  // Short arrays: json_points used to read p[1], p[2] of a one-number point.
  points_refused(damaged(good_points(), "p_short_point",
                         [](json& j) { j["frames"][1]["points_in_head"][3] = {1.0}; }),
                 "frames[1].points_in_head[3]");
  points_refused(damaged(good_points(), "p_63_points",
                         [](json& j) { j["frames"][1]["points_in_head"].erase(63); }),
                 "frames[1].points_in_head");
  points_refused(damaged(good_points(), "p_pose_3rows",
                         [](json& j) { j["frames"][0]["camera_from_head"].erase(3); }),
                 "frames[0].camera_from_head");
  points_refused(damaged(good_points(), "p_pose_short_row",
                         [](json& j) { j["frames"][0]["camera_from_head"][1].erase(0); }),
                 "frames[0].camera_from_head[1]");
  points_refused(damaged(good_points(), "p_rigid_63", [](json& j) { j["rigid"].erase(0); }),
                 "rigid");
}

TEST_F(JsonDamage, PointsTruncatedOrEmpty) {
  PointsFile pf;
  const std::string empty = text("p_empty", "");
  base::Status s = load_points(empty, &pf);
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.message.rfind(empty + ": ", 0), 0u) << s.message;
  points_refused(text("p_object", "{}"), "frames");
  points_refused(damaged(good_points(), "p_no_points",
                         [](json& j) { j["frames"][0].erase("points_in_head"); }),
                 "frames[0].points_in_head");
}

TEST_F(JsonDamage, TruthShortArraysAreRefusedNotReadPast) {
  const std::string g = good_truth();
  truth_refused(damaged(g, "t_size1", [](json& j) { j["rig"]["image_size"] = {640}; }),
                "rig.image_size");
  truth_refused(damaged(g, "t_k2", [](json& j) { j["rig"]["K"].erase(2); }), "rig.K");
  truth_refused(damaged(g, "t_krow", [](json& j) { j["rig"]["K"][1] = {1.0, 2.0}; }), "rig.K[1]");
  truth_refused(damaged(g, "t_dist", [](json& j) { j["rig"]["dist"] = {0.0, 0.0}; }), "rig.dist");
  truth_refused(damaged(g, "t_split",
                        [](json& j) {
                          j["rig"]["split"]["mirror"] = {320, 0};
                        }),
                "rig.split.mirror");
  truth_refused(damaged(g, "t_normal", [](json& j) { j["rig"]["mirror"]["normal"] = {0.7}; }),
                "rig.mirror.normal");
  truth_refused(
      damaged(g, "t_px_short", [](json& j) { j["frames"][1]["points_px"]["direct"][4] = {3.0}; }),
      "frames[1].points_px.direct[4]");
  truth_refused(
      damaged(g, "t_px_count", [](json& j) { j["frames"][1]["points_px"]["mirror"].erase(0); }),
      "frames[1].points_px.mirror");
}

TEST_F(JsonDamage, TruthWrongTypeNotFiniteOutOfRangeMissing) {
  const std::string g = good_truth();
  truth_refused(damaged(g, "t_type", [](json& j) { j["rig"]["K"][0][0] = "f"; }), "rig.K[0][0]");
  truth_refused(damaged(g, "t_null", [](json& j) { j["rig"]["dist"][3] = nullptr; }),
                "rig.dist[3]");
  truth_refused(damaged(g, "t_zero_normal",
                        [](json& j) {
                          j["rig"]["mirror"]["normal"] = {0.0, 0.0, 0.0};
                        }),
                "rig.mirror.normal");
  truth_refused(damaged(g, "t_neg_size", [](json& j) { j["rig"]["image_size"][1] = -480; }),
                "rig.image_size[1]");
  truth_refused(damaged(g, "t_no_rig", [](json& j) { j.erase("rig"); }), "rig");
  truth_refused(damaged(g, "t_rigid", [](json& j) { j["rigid"] = {true}; }), "rigid");
  truth_refused(damaged(g, "t_pose", [](json& j) { j["frames"][0]["camera_from_head"] = 1; }),
                "frames[0].camera_from_head");
}

}  // namespace
}  // namespace mother::model
