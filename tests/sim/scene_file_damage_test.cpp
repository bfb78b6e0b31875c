// Damaged scene files for `mother simulate`: NaN head yaw, NaN motion and other non-finite
// numbers are refused at load with one line naming the file and the key (they used to render a
// recording of NaN poses and exit 0).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <tuple>

#include "sim/scene.hpp"
#include "tests/common/run_command.hpp"

namespace mother::sim {
namespace {

namespace fs = std::filesystem;

std::string write_scene(const std::string& name, const std::string& text) {
  const std::string path =
      (fs::temp_directory_path() /
       ("mother_scene_damage_" + std::to_string(::getpid()) + "_" + name + ".yaml"));
  std::ofstream(path) << text;
  return path;
}

// A short utterance scene plus `extra` top-level YAML.
std::string scene_with(const std::string& extra) {
  return "name: damaged\nframes: 3\nmotion: {utterance: apa}\n" + extra;
}

void expect_refused(const std::string& name, const std::string& text, const std::string& key) {
  const std::string path = write_scene(name, text);
  Scene s;
  std::string why;
  EXPECT_FALSE(load_scene(path, &s, &why)) << name << " was accepted";
  EXPECT_EQ(why.rfind(path + ": ", 0), 0u) << why;
  EXPECT_NE(why.find(key), std::string::npos) << name << ": " << why;
  EXPECT_EQ(why.find('\n'), std::string::npos) << why;
  std::remove(path.c_str());
}

TEST(SceneFileDamage, TheUndamagedSceneLoads) {
  const std::string path = write_scene("good", scene_with("head: {yaw_deg: 10}\n"));
  Scene s;
  std::string why;
  ASSERT_TRUE(load_scene(path, &s, &why)) << why;
  EXPECT_DOUBLE_EQ(s.head_yaw_deg, 10);
  std::remove(path.c_str());
}

TEST(SceneFileDamage, NonFiniteHeadPlacementAndMotion) {
  expect_refused("yaw_nan", scene_with("head: {yaw_deg: .nan}\n"), "'head.yaw_deg'");
  expect_refused("pitch_inf", scene_with("head: {pitch_deg: -.inf}\n"), "'head.pitch_deg'");
  expect_refused("yaw_wild", scene_with("head: {yaw_deg: 400}\n"), "yaw_deg");
  expect_refused("position_nan", scene_with("head: {position_mm: [.nan, 0, 470]}\n"),
                 "'head.position_mm'");
  expect_refused("motion_scale_nan", scene_with("head_motion: {scale: .nan}\n"),
                 "'head_motion.scale'");
  expect_refused("motion_rot_nan", scene_with("head_motion: {rotation_deg: [1, .nan, 3]}\n"),
                 "'head_motion.rotation_deg'");
  expect_refused("motion_tr_inf", scene_with("head_motion: {translation_mm: [.inf, 0, 0]}\n"),
                 "'head_motion.translation_mm'");
  expect_refused("motion_rot_wild", scene_with("head_motion: {rotation_deg: [1, 1e9, 3]}\n"),
                 "head_motion.rotation_deg");
}

TEST(SceneFileDamage, NonFiniteScriptNumbers) {
  expect_refused("tempo_nan", "motion: {utterance: apa, tempo: .nan}\n", "'motion.tempo'");
  expect_refused("duration_nan", "motion: {phonemes: [[a, .nan]]}\n", "'motion.phonemes[0]'");
  expect_refused("articulator_nan",
                 "motion: {postures: [{name: a, articulators: {jaw_rotation_deg: .nan}}]}\n",
                 "'motion.postures[0].articulators.jaw_rotation_deg'");
  expect_refused("target_articulator_inf",
                 scene_with("target: {articulators: {lip_spread: .inf}}\n"),
                 "'target.articulators.lip_spread'");
}

TEST(SceneFileDamage, NonFiniteRigLightsAndCamera) {
  expect_refused("k_nan", scene_with("rig: {K: [[600, 0, .nan], [0, 600, 240], [0, 0, 1]]}\n"),
                 "'rig.K'");
  expect_refused("dist_nan", scene_with("rig: {dist: [0, .nan, 0, 0, 0]}\n"), "'rig.dist'");
  expect_refused("mirror_nan", scene_with("rig: {mirror: {angle_deg: .nan}}\n"),
                 "'rig.mirror.angle_deg'");
  expect_refused("fps_inf", scene_with("rig: {fps: .inf}\n"), "'rig.fps'");
  expect_refused("ambient_nan", scene_with("lights: {ambient: .nan}\n"), "'lights.ambient'");
  expect_refused("key_dir_nan", scene_with("lights: {key: {direction: [0, .nan, 1]}}\n"),
                 "'lights.key.direction'");
  expect_refused("noise_nan", scene_with("sensor: {noise_sigma: .nan}\n"), "'sensor.noise_sigma'");
  expect_refused("gain_nan", scene_with("camera: {preset: webcam, gain: .nan}\n"), "camera.gain");
}

// The scene's target layout goes through the simulator's own layout reader.
TEST(SceneFileDamage, NonFiniteTargetLayout) {
  std::ifstream in(std::string(MOTHER_SOURCE_DIR) + "/fixtures/target.yaml");
  std::string layout((std::istreambuf_iterator<char>(in)), {});
  for (const auto& [from, to, key] :
       {std::tuple{"[1, 0, 0, -45]", "[1, 0, 0, .nan]", "target_from_head"},
        std::tuple{"- [12.15, -81, -81.5]", "- [.nan, -81, -81.5]", "corner spacing"},
        std::tuple{"center: [-33.5, 0, -1.5]", "center: [-33.5, .nan, -1.5]", "bite_plate"}}) {
    std::string text = layout;
    const size_t at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    text.replace(at, std::string(from).size(), to);
    const std::string lp = write_scene(std::string("layout_") + key, text);
    expect_refused(std::string("target_") + key, scene_with("target: {layout: " + lp + "}\n"), key);
    std::remove(lp.c_str());
  }
}

TEST(SceneFileDamage, SimulateExitsTwoOnANaNYaw) {
  const std::string path = write_scene("cli", scene_with("head: {yaw_deg: .nan}\n"));
  const std::string out = (fs::temp_directory_path() /
                           ("mother_scene_damage_cli_" + std::to_string(::getpid()) + ".mkv"))
                              .string();
  const testing_util::CommandRun r =
      testing_util::run_command(std::string(MOTHER_BIN) + " simulate " + path + " --out " + out);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find(path), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("head.yaw_deg"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(out));
  std::remove(path.c_str());
}

}  // namespace
}  // namespace mother::sim
