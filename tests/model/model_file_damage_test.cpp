// Damaged model.yaml files: every one is refused at load with one line naming the file and the
// key (lip grid sizes that disagree with the quads used to crash the renderers; NaN or zero
// scales and jaw axes used to run on), and `mother model show` / `mother track` exit 2 on them.
#include <gtest/gtest.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>

#include "calib/rig.hpp"
#include "model/build.hpp"
#include "model/face_model.hpp"
#include "tests/common/run_command.hpp"
#include "tests/model/synth_util.hpp"

namespace mother::model {
namespace {

namespace fs = std::filesystem;

const double kNaN = std::nan("");

// One valid model, built once and saved; each case edits a copy of its YAML.
class ModelFileDamage : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(
        (fs::temp_directory_path() / ("mother_model_damage_" + std::to_string(::getpid())))
            .string());
    fs::remove_all(*dir_);
    fs::create_directories(*dir_);
    FaceModel m;
    BuildReport r;
    std::string why;
    BuildOptions o;
    o.leave_one_out = false;
    ASSERT_TRUE(build_model(synth::corpus(20, 21), std::vector<bool>(64, false), o, &m, &r, &why))
        << why;
    ASSERT_TRUE(m.save(good()).ok());
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static std::string good() { return *dir_ + "/good.yaml"; }

  // Writes good.yaml edited by `edit` as NAME.yaml and returns its path.
  static std::string damaged(const std::string& name, const std::function<void(YAML::Node)>& edit) {
    YAML::Node root = YAML::LoadFile(good());
    edit(root);
    YAML::Emitter e;
    e.SetDoublePrecision(9);
    e << root;
    const std::string path = *dir_ + "/" + name + ".yaml";
    std::ofstream(path) << e.c_str() << "\n";
    return path;
  }

  // Loads a damaged file: refused, as bad input, in one line naming the file and each of `keys`.
  static void expect_refused(const std::string& path, const std::vector<std::string>& keys) {
    FaceModel m;
    const base::Status s = FaceModel::load(path, &m);
    ASSERT_FALSE(s.ok()) << path << " was accepted";
    EXPECT_EQ(s.code, base::Status::kBadInput) << s.message;
    EXPECT_EQ(s.exit_code(), 2);
    EXPECT_EQ(s.message.rfind(path + ": ", 0), 0u) << s.message;
    EXPECT_EQ(s.message.find('\n'), std::string::npos) << s.message;
    for (const std::string& k : keys)
      EXPECT_NE(s.message.find("'" + k + "'"), std::string::npos)
          << "no '" << k << "' in: " << s.message;
  }

  static std::string* dir_;
};
std::string* ModelFileDamage::dir_ = nullptr;

TEST_F(ModelFileDamage, TheUndamagedFileLoadsAndPassesCheck) {
  FaceModel m;
  const base::Status s = FaceModel::load(good(), &m);
  ASSERT_TRUE(s.ok()) << s.message;
  std::string why;
  EXPECT_TRUE(m.check(&why)) << why;
  EXPECT_TRUE(m.topology.check(&why)) << why;
  EXPECT_NEAR(m.jaw.axis.norm(), 1, 1e-15);
}

TEST_F(ModelFileDamage, LipGridSizesThatDisagreeWithTheQuads) {
  // 13 columns: the renderers would index quad (l·13 + c)·6 of 144 (the SIGSEGV of issue 29).
  expect_refused(damaged("cols13", [](YAML::Node r) { r["topology"]["lip_cols"] = 13; }),
                 {"topology.lip_cols", "topology.lip_rows", "topology.quads"});
  expect_refused(damaged("rows5", [](YAML::Node r) { r["topology"]["lip_rows"] = 5; }),
                 {"topology.lip_rows", "topology.quads"});
  expect_refused(damaged("cols_huge", [](YAML::Node r) { r["topology"]["lip_cols"] = 2000000000; }),
                 {"topology.lip_cols"});
  // 0 rows: MouthParts::build read quads[(l·C + c)·0 − 1] (the heap overflow of issue 29).
  expect_refused(damaged("rows0", [](YAML::Node r) { r["topology"]["lip_rows"] = 0; }),
                 {"topology.lip_rows"});
  expect_refused(damaged("cols_neg", [](YAML::Node r) { r["topology"]["lip_cols"] = -12; }),
                 {"topology.lip_cols"});
  expect_refused(damaged("rows_neg", [](YAML::Node r) { r["topology"]["lip_rows"] = -6; }),
                 {"topology.lip_rows"});
  expect_refused(damaged("cols_text", [](YAML::Node r) { r["topology"]["lip_cols"] = "twelve"; }),
                 {"topology.lip_cols"});
  expect_refused(damaged("rows_missing", [](YAML::Node r) { r["topology"].remove("lip_rows"); }),
                 {"topology.lip_rows"});
}

TEST_F(ModelFileDamage, QuadsAndWeightsThatDisagreeWithTheGrid) {
  expect_refused(damaged("quad_dropped",
                         [](YAML::Node r) {
                           YAML::Node q = r["topology"]["quads"];
                           YAML::Node shorter(YAML::NodeType::Sequence);
                           for (size_t i = 0; i + 1 < q.size(); ++i) shorter.push_back(q[i]);
                           r["topology"]["quads"] = shorter;
                         }),
                 {"topology.quads"});
  // Same count, but one quad is not the grid's: the renderers read rows and columns by index.
  expect_refused(damaged("quad_swapped",
                         [](YAML::Node r) {
                           YAML::Node q = r["topology"]["quads"][7];
                           const int a = q[0].as<int>();
                           q[0] = q[2].as<int>();
                           q[2] = a;
                         }),
                 {"topology.quads"});
  expect_refused(damaged("weights_short",
                         [](YAML::Node r) {
                           YAML::Node w = r["topology"]["lip_weights"];
                           YAML::Node shorter(YAML::NodeType::Sequence);
                           for (size_t i = 0; i + 1 < w.size(); ++i) shorter.push_back(w[i]);
                           r["topology"]["lip_weights"] = shorter;
                         }),
                 {"topology.lip_weights"});
  expect_refused(
      damaged("sewing_index", [](YAML::Node r) { r["topology"]["sewing"][3][1] = 9999; }),
      {"topology.sewing"});
}

TEST_F(ModelFileDamage, NaNOrZeroScaleAndJawAxis) {
  expect_refused(damaged("scale_nan", [](YAML::Node r) { r["scale"][2] = kNaN; }), {"scale"});
  expect_refused(damaged("scale_zero", [](YAML::Node r) { r["scale"][0] = 0.0; }), {"scale"});
  expect_refused(damaged("scale_neg", [](YAML::Node r) { r["scale"][5] = -1.5; }), {"scale"});
  expect_refused(damaged("axis_nan", [](YAML::Node r) { r["jaw"]["axis"][1] = kNaN; }),
                 {"jaw.axis"});
  expect_refused(damaged("axis_zero",
                         [](YAML::Node r) {
                           for (int i = 0; i < 3; ++i) r["jaw"]["axis"][i] = 0.0;
                         }),
                 {"jaw.axis"});
  expect_refused(damaged("axis_long", [](YAML::Node r) { r["jaw"]["axis"][1] = 3.0; }),
                 {"jaw.axis"});
  expect_refused(damaged("advance_zero",
                         [](YAML::Node r) {
                           for (int i = 0; i < 3; ++i) r["jaw"]["advance_dir"][i] = 0.0;
                         }),
                 {"jaw.advance_dir"});
}

TEST_F(ModelFileDamage, NonFiniteNumbersAnywhereInTheArrays) {
  const double inf = std::numeric_limits<double>::infinity();
  expect_refused(damaged("mean_nan", [](YAML::Node r) { r["mean"][100] = kNaN; }), {"mean"});
  expect_refused(damaged("basis_inf", [&](YAML::Node r) { r["basis"][3][17] = inf; }), {"basis"});
  expect_refused(
      damaged("weights_nan", [](YAML::Node r) { r["topology"]["lip_weights"][5][4] = kNaN; }),
      {"topology.lip_weights"});
  expect_refused(damaged("posture_nan", [](YAML::Node r) { r["postures"][2]["params"][1] = kNaN; }),
                 {"postures.params"});
  expect_refused(
      damaged("condyle_nan", [](YAML::Node r) { r["jaw"]["condyle_in_head"][0] = kNaN; }),
      {"jaw.condyle_in_head"});
  expect_refused(damaged("rad_inf", [&](YAML::Node r) { r["jaw"]["rad_per_param"][0] = -inf; }),
                 {"jaw.rad_per_param"});
  expect_refused(damaged("lt_nan", [](YAML::Node r) { r["jaw"]["lt_rest"][2] = kNaN; }),
                 {"jaw.lt_rest"});
  expect_refused(damaged("rms_nan", [](YAML::Node r) { r["jaw"]["rms_mm"] = kNaN; }),
                 {"jaw.rms_mm"});
  expect_refused(damaged("total_nan", [](YAML::Node r) { r["variance"]["total"] = kNaN; }),
                 {"variance.total"});
  expect_refused(damaged("steps_big", [](YAML::Node r) { r["variance"]["steps"][0] = 7.0; }),
                 {"variance.steps"});
  expect_refused(damaged("mean_text", [](YAML::Node r) { r["mean"][0] = "x"; }), {"mean"});
}

// The commands that build meshes from a model: exit 2 with the key, no crash (exit 139 before).
TEST_F(ModelFileDamage, CommandsExitTwoOnABadModel) {
  const std::string bad =
      damaged("cli_cols13", [](YAML::Node r) { r["topology"]["lip_cols"] = 13; });
  testing_util::CommandRun run = testing_util::run_command(
      std::string(MOTHER_BIN) + " model show " + bad + " --out " + *dir_ + "/pictures --size 96");
  EXPECT_EQ(run.exit_code, 2) << run.out;
  EXPECT_NE(run.out.find("topology.lip_cols"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find(bad), std::string::npos) << run.out;

  calib::Rig rig;
  rig.image_size = {640, 480};
  rig.K = cv::Matx33d(650, 0, 321.3, 0, 652, 238.2, 0, 0, 1);
  rig.split = capture::SplitGeometry::halves(640, 480);
  rig.mirror_normal = Eigen::Vector3d(std::cos(M_PI / 4), 0, std::sin(M_PI / 4));
  rig.mirror_distance_mm = 450;
  const std::string rig_path = *dir_ + "/rig.yaml";
  ASSERT_TRUE(rig.save(rig_path).ok());
  const std::string rows0 =
      damaged("cli_rows0", [](YAML::Node r) { r["topology"]["lip_rows"] = 0; });
  run = testing_util::run_command(std::string(MOTHER_BIN) + " track --source " + MOTHER_SOURCE_DIR +
                                  "/fixtures/apa-ipi-upu.mkv --rig " + rig_path + " --model " +
                                  rows0 + " --out " + *dir_ + "/t.csv");
  EXPECT_EQ(run.exit_code, 2) << run.out;
  EXPECT_NE(run.out.find("topology.lip_rows"), std::string::npos) << run.out;
  const std::string nan_scale = damaged("cli_scale", [](YAML::Node r) { r["scale"][1] = kNaN; });
  run = testing_util::run_command(std::string(MOTHER_BIN) + " model show " + nan_scale + " --out " +
                                  *dir_ + "/pictures --size 96");
  EXPECT_EQ(run.exit_code, 2) << run.out;
  EXPECT_NE(run.out.find("'scale'"), std::string::npos) << run.out;
}

}  // namespace
}  // namespace mother::model
