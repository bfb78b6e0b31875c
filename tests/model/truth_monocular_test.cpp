// The truth loader and a camera without a mirror (sim's `camera: {mirror: false}`): a truth with
// "rig.mirror": null and "rig.split.mirror": null loads as a monocular calib::Rig (K and dist as
// written, no mirror view, no triangulation); half-null rigs are refused; a two-view truth loads
// as before (its mirror rectangle and plane as in the JSON).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "model/eval_truth.hpp"

namespace mother::model {
namespace {

using json = nlohmann::json;

std::string fixture(const std::string& name) {
  return std::string(MOTHER_SOURCE_DIR) + "/fixtures/" + name;
}

// The apa-ipi-upu truth cut to a few frames, as the simulator writes it without a mirror.
json monocular_truth() {
  std::ifstream in(fixture("apa-ipi-upu.truth.json"));
  json j = json::parse(in);
  j["frames"] = json(std::vector<json>(j["frames"].begin(), j["frames"].begin() + 3));
  const int W = j["rig"]["image_size"][0], H = j["rig"]["image_size"][1];
  j["rig"]["split"] = {{"direct", {0, 0, W, H}}, {"mirror", nullptr}};
  j["rig"]["mirror"] = nullptr;
  for (json& f : j["frames"])
    if (f.contains("points_px"))
      f["points_px"]["mirror"] = json(std::vector<json>(size_t(kPoints), nullptr));
  return j;
}

std::string write(const json& j, const std::string& name) {
  const std::string path = testing::TempDir() + "/" + name;
  std::ofstream(path) << j.dump();
  return path;
}

TEST(TruthMonocular, NullMirrorLoadsAsAMonocularRig) {
  const json j = monocular_truth();
  Truth t;
  const base::Status s = load_truth(write(j, "truth_mono.json"), &t);
  ASSERT_TRUE(s.ok()) << s.message;
  EXPECT_FALSE(t.rig.has_mirror());
  EXPECT_EQ(t.rig.split.direct, (capture::PixelRect{0, 0, int(j["rig"]["image_size"][0]),
                                                    int(j["rig"]["image_size"][1])}));
  EXPECT_EQ(t.rig.split.mirror, capture::PixelRect{});
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) EXPECT_EQ(t.rig.K(a, b), double(j["rig"]["K"][a][b]));
  for (int k = 0; k < 5; ++k) EXPECT_EQ(t.rig.dist[k], double(j["rig"]["dist"][k]));
  ASSERT_EQ(t.frames.size(), 3u);
  for (const auto& px : t.frames[0].mirror_px) EXPECT_FALSE(px.has_value());
  EXPECT_TRUE(t.frames[0].direct_px[0].has_value());
  // The camera sees the points where a two-view rig of the same camera does.
  const Eigen::Vector3d x =
      (t.frames[0].camera_from_head * t.frames[0].points.x[0].homogeneous()).head<3>();
  const calib::Rig::Projection p = t.rig.project(x);
  EXPECT_TRUE(p.direct_valid);
  EXPECT_FALSE(p.mirror_valid);
  EXPECT_NEAR(p.direct.x, t.frames[0].direct_px[0]->x(), 0.05);
  EXPECT_FALSE(t.rig.triangulate(p.direct, p.direct).ok);
}

TEST(TruthMonocular, HalfNullMirrorIsRefused) {
  json j = monocular_truth();
  j["rig"]["split"]["mirror"] = {320, 0, 320, 480};
  Truth t;
  base::Status s = load_truth(write(j, "truth_half1.json"), &t);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message.find("both be null"), std::string::npos) << s.message;
  j = monocular_truth();
  j["rig"]["mirror"] = {{"normal", {1, 0, 0}}, {"distance_mm", 300}};
  s = load_truth(write(j, "truth_half2.json"), &t);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message.find("both be null"), std::string::npos) << s.message;
}

TEST(TruthMonocular, TwoViewTruthLoadsAsBefore) {
  std::ifstream in(fixture("apa-ipi-upu.truth.json"));
  const json j = json::parse(in);
  Truth t;
  const base::Status s = load_truth(fixture("apa-ipi-upu.truth.json"), &t);
  ASSERT_TRUE(s.ok()) << s.message;
  EXPECT_TRUE(t.rig.has_mirror());
  const json& m = j["rig"]["split"]["mirror"];
  EXPECT_EQ(t.rig.split.mirror, (capture::PixelRect{m[0], m[1], m[2], m[3]}));
  const json& n = j["rig"]["mirror"]["normal"];
  const Eigen::Vector3d nv(n[0], n[1], n[2]);
  EXPECT_LT((t.rig.mirror_normal - nv.normalized()).norm(), 1e-15);
  EXPECT_EQ(t.rig.mirror_distance_mm, double(j["rig"]["mirror"]["distance_mm"]));
}

}  // namespace
}  // namespace mother::model
