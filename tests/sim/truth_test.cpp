// Truth is self-consistent: every visible point's pixel is the projection of
// camera_from_head · points_in_head (direct) or of its reflection (mirror), by our camera model
// and by OpenCV's; beads show in the mirror and lips in both views.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "sim/simulate.hpp"
#include "tests/sim/rig_opencv.hpp"

namespace mother::sim {
namespace {

using json = nlohmann::json;
namespace fs = std::filesystem;

Eigen::Matrix4d mat(const json& j) {
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = j[r][c].get<double>();
  return m;
}

json render_truth(const std::string& scene_file, int frames, const std::string& tag) {
  Scene scene;
  std::string why;
  EXPECT_TRUE(
      load_scene(std::string(MOTHER_SOURCE_DIR) + "/fixtures/scenes/" + scene_file, &scene, &why))
      << why;
  scene.frames = frames;
  const fs::path dir =
      fs::temp_directory_path() / ("mother_truth_" + tag + std::to_string(::getpid()));
  fs::create_directories(dir);
  SimulateOptions o;
  o.out = (dir / "x.mkv").string();
  o.truth = (dir / "x.json").string();
  EXPECT_TRUE(simulate(scene, o, nullptr, &why)) << why;
  std::ifstream f(o.truth);
  json j = json::parse(f);
  fs::remove_all(dir);
  return j;
}

void check_consistency(const json& t, int* direct_beads, int* mirror_beads, int* direct_lips,
                       int* mirror_lips) {
  Rig rig;
  rig.camera.width = t["rig"]["image_size"][0];
  rig.camera.height = t["rig"]["image_size"][1];
  rig.camera.fx = t["rig"]["K"][0][0];
  rig.camera.cx = t["rig"]["K"][0][2];
  rig.camera.fy = t["rig"]["K"][1][1];
  rig.camera.cy = t["rig"]["K"][1][2];
  const auto& d = t["rig"]["dist"];
  rig.camera.k1 = d[0], rig.camera.k2 = d[1], rig.camera.p1 = d[2], rig.camera.p2 = d[3],
  rig.camera.k3 = d[4];
  const Eigen::Vector3d n(t["rig"]["mirror"]["normal"][0], t["rig"]["mirror"]["normal"][1],
                          t["rig"]["mirror"]["normal"][2]);
  const double dm = t["rig"]["mirror"]["distance_mm"];
  cv::Mat K = (cv::Mat_<double>(3, 3) << rig.camera.fx, 0, rig.camera.cx, 0, rig.camera.fy,
               rig.camera.cy, 0, 0, 1);
  cv::Mat dist = (cv::Mat_<double>(1, 5) << rig.camera.k1, rig.camera.k2, rig.camera.p1,
                  rig.camera.p2, rig.camera.k3);
  *direct_beads = *mirror_beads = *direct_lips = *mirror_lips = 0;
  for (const json& f : t["frames"]) {
    const Eigen::Matrix4d cfh = mat(f["camera_from_head"]);
    std::vector<cv::Point3d> xd, xm;
    for (const json& p : f["points_in_head"]) {
      const Eigen::Vector3d x = (cfh * Eigen::Vector4d(p[0], p[1], p[2], 1)).head<3>();
      const Eigen::Vector3d r = x - 2 * (n.dot(x) - dm) * n;  // reflection, independently
      xd.emplace_back(x.x(), x.y(), x.z());
      xm.emplace_back(r.x(), r.y(), r.z());
    }
    std::vector<cv::Point2d> pd, pm;
    const cv::Mat zero = cv::Mat::zeros(3, 1, CV_64F);
    ASSERT_TRUE(testing::reference_project(xd, zero, zero, K, dist, &pd));
    ASSERT_TRUE(testing::reference_project(xm, zero, zero, K, dist, &pm));
    for (int i = 0; i < kPointCount; ++i) {
      for (int view = 0; view < 2; ++view) {
        const json& px = f["points_px"][view ? "mirror" : "direct"][i];
        if (px.is_null()) continue;
        const cv::Point2d& ref = view ? pm[i] : pd[i];
        Eigen::Vector2d own;
        ASSERT_TRUE(rig.camera.project(view ? Eigen::Vector3d(xm[i].x, xm[i].y, xm[i].z)
                                            : Eigen::Vector3d(xd[i].x, xd[i].y, xd[i].z),
                                       &own));
        EXPECT_LT(std::hypot(px[0].get<double>() - ref.x, px[1].get<double>() - ref.y), 0.01) << i;
        EXPECT_LT(std::hypot(px[0].get<double>() - own.x(), px[1].get<double>() - own.y()), 0.01)
            << i;
        const double u = px[0];
        if (view == 0) {
          EXPECT_LT(u, rig.camera.width / 2.0);
          (i < 32 ? *direct_beads : *direct_lips) += i < 62;
        } else {
          EXPECT_GE(u, rig.camera.width / 2.0 - 0.5);
          (i < 32 ? *mirror_beads : *mirror_lips) += i < 62;
        }
      }
    }
  }
}

TEST(Truth, SpeechFramesAreSelfConsistentAndPointsAreSeen) {
  const json t = render_truth("apa-ipi-upu.yaml", 4, "speech");
  ASSERT_EQ(t["frames"].size(), 4u);
  EXPECT_EQ(t["point_names"].size(), size_t(kPointCount));
  EXPECT_EQ(t["rigid"].size(), size_t(kPointCount));
  EXPECT_NE(t["head_frame"].get<std::string>().find("incisors"), std::string::npos);
  int db, mb, dl, ml;
  check_consistency(t, &db, &mb, &dl, &ml);
  // Per frame: most of the 32 beads (right side of the face as seen in the mirror) and most
  // of the 30 lip points in both views.
  EXPECT_GE(mb, 4 * 20) << "beads in the mirror";
  EXPECT_GE(dl, 4 * 15) << "lip points direct";
  EXPECT_GE(ml, 4 * 10) << "lip points in the mirror";
  EXPECT_GE(db, 4 * 8) << "beads seen directly";
  // Frame fields.
  const json& f = t["frames"][2];
  EXPECT_EQ(f["index"], 2);
  EXPECT_EQ(f["sequence"], 2);
  EXPECT_EQ(f["timestamp_us"], 1000000 + 80000);
  EXPECT_EQ(f["points_in_head"].size(), size_t(kPointCount));
  EXPECT_EQ(f["articulators"].size(), Articulators::names().size());
}

TEST(Truth, CalibrationFramesCarryTheTargetPose) {
  const json t = render_truth("calib.yaml", 3, "calib");
  ASSERT_TRUE(t.contains("target_from_head"));
  const Eigen::Matrix4d tfh = mat(t["target_from_head"]);
  for (const json& f : t["frames"]) {
    ASSERT_TRUE(f.contains("camera_from_target"));
    const Eigen::Matrix4d a = mat(f["camera_from_target"]) * tfh;
    EXPECT_LT((a - mat(f["camera_from_head"])).norm(), 1e-3);
    EXPECT_TRUE(f["phoneme"].is_null());
  }
  int db, mb, dl, ml;
  check_consistency(t, &db, &mb, &dl, &ml);
  EXPECT_GE(mb, 3 * 15);
}

TEST(Truth, LabelsYamlListsSegments) {
  const std::string y = labels_to_yaml("x", 25, 10, {{"a", 0, 2, 1}, {"p", 3, 4, -1}}, {});
  EXPECT_NE(y.find("- {name: \"a\", first_frame: 0, last_frame: 2, center: 1}"), std::string::npos)
      << y;
  EXPECT_NE(y.find("- {name: \"p\", first_frame: 3, last_frame: 4}"), std::string::npos);
  EXPECT_NE(y.find("words: []"), std::string::npos);
}

}  // namespace
}  // namespace mother::sim
