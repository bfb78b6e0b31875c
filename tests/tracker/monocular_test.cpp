// Tracking without a mirror (natural issue): the CPU synthesis skips the mirror view of a
// monocular rig, and `mother track --no-mirror` end to end — a short monocular render of
// apa-ipi-upu (`mother simulate --no-mirror`, the head centred in the whole frame) tracked on the
// oracle model (the corpus truth's points, as latency_test does) with the two-view rig's mirror
// dropped, and again with a monocular rig.yaml (`mirror: none`), against the truth: no frame
// lost, head pose and points within tolerances measured in docs/notes/natural.md. The same
// frames rendered with the mirror and tracked in two views give the comparison figures.
#include "tracker/monocular.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "render/synth.hpp"
#include "tests/common/run_command.hpp"
#include "tests/common/truth_files.hpp"
#include "tests/tracker/tracker_fixture_util.hpp"

namespace {

namespace fs = std::filesystem;
using namespace mother;
using tracker_test::fixture;

TEST(MonocularSynthesis, MirrorViewIsSkippedDirectViewUnchanged) {
  const tracker_test::Inputs& in = tracker_test::inputs();
  calib::Rig mono = in.rig.without_mirror();
  mono.split.direct = in.rig.split.direct;  // the same rectangle: the same direct samples
  render::SynthOptions so;
  so.images = true;
  render::Synthesizer two(in.model, in.mesh, in.textures, in.rig, so);
  render::Synthesizer one(in.model, in.mesh, in.textures, mono, so);
  const model::TruthFrame& f = tracker_test::truth_frame(30);
  const Eigen::Isometry3d pose(f.camera_from_head);
  render::Synthesis a, b;
  two.run(model::Params::Zero(), pose, &a);
  one.run(model::Params::Zero(), pose, &b);
  ASSERT_GT(a.view[render::kMirror].samples.size(), 300u);  // the two-view rig sees the mirror
  EXPECT_TRUE(b.view[render::kMirror].samples.empty());
  EXPECT_EQ(cv::countNonZero(b.view[render::kMirror].mask), 0);
  EXPECT_EQ(b.view[render::kMirror].roi, cv::Rect());
  const auto& da = a.view[render::kDirect].samples;
  const auto& db = b.view[render::kDirect].samples;
  ASSERT_EQ(da.size(), db.size());
  for (size_t i = 0; i < da.size(); i += 37) {
    EXPECT_EQ(da[i].index, db[i].index);
    EXPECT_EQ(da[i].px, db[i].px);
    EXPECT_EQ(da[i].grey, db[i].grey);
  }
  EXPECT_EQ(cv::norm(a.view[render::kDirect].bgr, b.view[render::kDirect].bgr, cv::NORM_INF), 0);
}

constexpr int kFrames = 40;  // rest, then [apa]: the jaw opens and the lips close

TEST(MonocularStart, TurnsTheTrainingPoseToTheMiddleColumnKeepingHeightAndDistance) {
  const render::Texture& t = tracker_test::inputs().textures.textures.at(0);
  Eigen::Isometry3d T, P;
  T.matrix() = t.camera_from_head;
  ASSERT_TRUE(tracker::monocular_start_pose(t, &P));
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3f& v : t.vertices) m += v.cast<double>();
  m /= double(t.vertices.size());
  const Eigen::Vector3d before = T * m, after = P * m;
  EXPECT_LT(before.x(), -50);  // the corpus's face sits in the direct (left) half
  EXPECT_NEAR(after.x(), 0, 1e-9);
  EXPECT_NEAR(after.y(), before.y(), 1e-9);
  EXPECT_NEAR(after.norm(), before.norm(), 1e-9);
  // Still facing the camera: the angle between the forward axis and the line of sight kept.
  const double a0 = std::acos(T.linear().col(0).dot(-before.normalized()));
  const double a1 = std::acos(P.linear().col(0).dot(-after.normalized()));
  EXPECT_NEAR(a0, a1, 1e-9);
  render::Texture none = t;
  none.camera_from_head.setIdentity();  // a texture set saved before poses were stored
  EXPECT_FALSE(tracker::monocular_start_pose(none, &P));
}

class MonocularTrackCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ =
        (fs::temp_directory_path() / ("mother_track_mono_" + std::to_string(::getpid()))).string();
    fs::create_directories(dir_);
    const std::string bin = MOTHER_BIN, src = MOTHER_SOURCE_DIR;
    const truth_util::TruthFiles tf = truth_util::truth_files(src + "/fixtures/corpus.truth.json");
    auto r =
        testing_util::run_command(bin + " build-model " + tf.points + " --labels " + src +
                                  "/fixtures/corpus.labels.yaml --out " + dir_ + "/model.yaml");
    ASSERT_EQ(r.exit_code, 0) << r.out;
    r = testing_util::run_command(bin + " textures " + src + "/fixtures/corpus.mkv --model " +
                                  dir_ + "/model.yaml --rig " + tf.rig + " --labels " + src +
                                  "/fixtures/corpus.labels.yaml --points " + tf.points);
    ASSERT_EQ(r.exit_code, 0) << r.out;
    for (const std::string& v : {std::string("mono"), std::string("two")}) {
      r = testing_util::run_command(
          bin + " simulate " + src + "/fixtures/scenes/apa-ipi-upu.yaml --frames " +
          std::to_string(kFrames) + (v == "mono" ? " --no-mirror" : "") + " --out " + dir_ + "/" +
          v + ".mkv --truth " + dir_ + "/" + v + ".truth.json --quiet");
      ASSERT_EQ(r.exit_code, 0) << r.out;
    }
  }
  static void TearDownTestSuite() {
    if (!std::getenv("MOTHER_KEEP_TEST_FILES")) fs::remove_all(dir_);
  }
  // `mother track` of dir_/VIEW.mkv against its truth; the report.
  static nlohmann::json track(const std::string& view, const std::string& rig,
                              const std::string& flags, const std::string& name) {
    const std::string rep = dir_ + "/" + name + ".json";
    const auto r = testing_util::run_command(
        std::string(MOTHER_BIN) + " track --source file:" + dir_ + "/" + view + ".mkv --rig " +
        rig + " --model " + dir_ + "/model.yaml --truth " + dir_ + "/" + view +
        ".truth.json --quiet --report " + rep + " --out " + dir_ + "/" + name + ".csv " + flags);
    EXPECT_EQ(r.exit_code, 0) << r.out;
    std::cout << name << ": " << r.out;
    std::ifstream f(rep);
    return nlohmann::json::parse(f, nullptr, false);
  }
  static std::string two_view_rig() {
    return truth_util::truth_files(fixture("apa-ipi-upu.truth.json")).rig;
  }
  static std::string dir_;
};
std::string MonocularTrackCli::dir_;

// Tolerances: measured on these 40 frames (docs/notes/natural.md, 2026-12-24): points 2.36 mm,
// head 0.35° and 1.49 mm, RMS 0.94 × the oracle's; guarded with ~25 % margin (2 × for the
// pose, whose per-run mean over 40 frames moves most with the start).
constexpr double kMonoPointsMm = 2.9, kMonoRotDeg = 0.8, kMonoTransMm = 3.0;
constexpr double kMonoOverOracle = 1.1;
// Two views of the same frames: points 0.48 mm over the whole 169 frames.
constexpr double kTwoViewPointsMm = 1.0;

void expect_monocular_within_tolerance(const nlohmann::json& j) {
  ASSERT_TRUE(j.is_object());
  EXPECT_TRUE(j["monocular"].get<bool>());
  EXPECT_EQ(j["frames"].get<int>(), kFrames);
  EXPECT_EQ(j["lost_frames"].get<int>(), 0);
  EXPECT_LT(j["points_rmse_mm"].get<double>(), kMonoPointsMm);
  EXPECT_LT(j["head_rot_err_deg"].get<double>(), kMonoRotDeg);
  EXPECT_LT(j["head_trans_err_mm"].get<double>(), kMonoTransMm);
  EXPECT_LT(j["rms_over_oracle"].get<double>(), kMonoOverOracle);
}

TEST_F(MonocularTrackCli, NoMirrorDropsTheTwoViewRigsMirror) {
  const nlohmann::json j = track("mono", two_view_rig(), "--no-mirror", "mono_flag");
  expect_monocular_within_tolerance(j);
  // The CSV's mirror RMS is 0 on every row: no mirror sample was fitted.
  std::ifstream csv(dir_ + "/mono_flag.csv");
  std::string header, line;
  std::getline(csv, header);
  int col = 0, at = -1;
  for (size_t p = 0, q; p <= header.size(); p = q + 1, ++col) {
    q = header.find(',', p);
    if (q == std::string::npos) q = header.size();
    if (header.substr(p, q - p) == "rms_mirror") at = col;
  }
  ASSERT_GE(at, 0) << header;
  int rows = 0;
  while (std::getline(csv, line)) {
    size_t p = 0;
    for (int c = 0; c < at; ++c) p = line.find(',', p) + 1;
    EXPECT_EQ(std::stod(line.substr(p)), 0.0) << line;
    ++rows;
  }
  EXPECT_EQ(rows, kFrames);
}

TEST_F(MonocularTrackCli, MonocularRigYamlImpliesNoMirrorAndTracksTheSame) {
  const std::string mono_rig = truth_util::truth_files(dir_ + "/mono.truth.json").rig;
  std::ifstream in(mono_rig);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_NE(text.find("mirror: none"), std::string::npos) << text;
  const nlohmann::json j = track("mono", mono_rig, "", "mono_yaml");
  expect_monocular_within_tolerance(j);
  const nlohmann::json k = track("mono", two_view_rig(), "--no-mirror", "mono_flag2");
  // The same camera either way: the same track.
  EXPECT_NEAR(j["points_rmse_mm"].get<double>(), k["points_rmse_mm"].get<double>(), 1e-9);
  EXPECT_NEAR(j["head_trans_err_mm"].get<double>(), k["head_trans_err_mm"].get<double>(), 1e-9);
}

TEST_F(MonocularTrackCli, TwoViewTrackOfTheSameFramesForComparison) {
  const nlohmann::json j = track("two", two_view_rig(), "", "two");
  ASSERT_TRUE(j.is_object());
  EXPECT_FALSE(j["monocular"].get<bool>());
  EXPECT_EQ(j["lost_frames"].get<int>(), 0);
  EXPECT_LT(j["points_rmse_mm"].get<double>(), kTwoViewPointsMm);
}

}  // namespace
