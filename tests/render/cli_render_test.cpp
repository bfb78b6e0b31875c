// `mother textures` and `mother resynth` end to end on the corpus fixture (truth points and rig),
// and their bad-input exits.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/common/truth_files.hpp"

namespace {

namespace fs = std::filesystem;

int sh(const std::string& args, std::string* out = nullptr) {
  const std::string log = (fs::temp_directory_path() / "mother_render_cli.log").string();
  const int rc =
      std::system((std::string(MOTHER_BIN) + " " + args + " > " + log + " 2>&1").c_str());
  if (out) {
    std::ifstream f(log);
    out->assign(std::istreambuf_iterator<char>(f), {});
  }
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

TEST(RenderCli, TexturesThenResynth) {
  const fs::path dir = fs::temp_directory_path() / "mother_render_cli";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string F = std::string(MOTHER_SOURCE_DIR) + "/fixtures/";
  const std::string model = (dir / "model.yaml").string(), labels = F + "corpus.labels.yaml";
  // The oracle model: the truth's own points, as files (tests/common/truth_files.hpp).
  const truth_util::TruthFiles tf = truth_util::truth_files(F + "corpus.truth.json");
  std::string out;
  ASSERT_EQ(sh("build-model " + tf.points + " --labels " + labels + " --out " + model + " --no-loo",
               &out),
            0)
      << out;
  const std::string common = " --model " + model + " --rig " + tf.rig + " --labels " + labels;
  // No --points, and the model has no <model>.points.json: bad input.
  EXPECT_EQ(sh("textures " + F + "corpus.mkv" + common, &out), 2) << out;
  ASSERT_EQ(
      sh("textures " + F + "corpus.mkv" + common + " --points " + tf.points + " --count 5", &out),
      0)
      << out;
  EXPECT_NE(out.find("k (1/mm)"), std::string::npos) << out;
  EXPECT_TRUE(fs::exists(dir / "model.textures" / "textures.yaml"));
  const std::string report = (dir / "rs.json").string();
  ASSERT_EQ(sh("resynth " + F + "corpus.mkv" + common + " --points " + tf.points +
                   " --textures 5 --report " + report + " --out " + (dir / "png").string(),
               &out),
            0)
      << out;
  std::ifstream f(report);
  const nlohmann::json j = nlohmann::json::parse(f);
  ASSERT_EQ(j["frames"].size(), 34u);
  EXPECT_TRUE(fs::exists(dir / "png" / "0046_aSa.png"));
  // The neutral texture alone (paper Fig. 3a) against five blended ones (Fig. 3b).
  const std::string report1 = (dir / "rs1.json").string();
  ASSERT_EQ(sh("resynth " + F + "corpus.mkv" + common + " --points " + tf.points +
                   " --textures 1 --report " + report1,
               &out),
            0)
      << out;
  std::ifstream f1(report1);
  const nlohmann::json j1 = nlohmann::json::parse(f1);
  const double m5 = j["mean"].get<double>(), m1 = j1["mean"].get<double>();
  std::printf(
      "resynth mean rms: 1 texture %.2f (expected > 1.12 x 5 textures), 5 textures %.2f "
      "(expected < 9.3)\n",
      m1, m5);
  EXPECT_LT(m5, 9.3);
  EXPECT_GT(m5, 1.0);
  EXPECT_GT(m1, 1.12 * m5);
  // On the textured surface alone (what blending acts on) the gain is much larger.
  const double s5 = j["surface_rms"].get<double>(), s1 = j1["surface_rms"].get<double>();
  std::printf(
      "textured surface rms: 1 texture %.2f, 5 textures %.2f (expected < 0.7 x 1 "
      "texture)\n",
      s1, s5);
  EXPECT_LT(s5, 0.7 * s1);
  // Where the error is: per region and view, the parts seen through open mouths.
  const nlohmann::json& d = j["regions"]["direct"];
  std::printf(
      "direct view: lips %.2f, skin %.2f, inner mouth %.2f (%ld px), teeth %ld px, edge "
      "%.2f\n",
      d["lips"]["rms"].get<double>(), d["skin"]["rms"].get<double>(),
      d["inner"]["rms"].get<double>(), d["inner"]["pixels"].get<long>(),
      d["teeth"]["pixels"].get<long>(), d["edge"]["rms"].get<double>());
  EXPECT_GT(d["teeth"]["pixels"].get<long>(), 300);
  EXPECT_GT(d["inner"]["pixels"].get<long>(), 5000);
  EXPECT_LT(d["skin"]["rms"].get<double>(), 4.0);
  EXPECT_LT(d["lips"]["rms"].get<double>(),
            0.8 * j1["regions"]["direct"]["lips"]["rms"].get<double>());
  double share = 0;
  for (const char* v : {"direct", "mirror"})
    for (const auto& r : j["regions"][v].items()) share += r.value()["share"].get<double>();
  EXPECT_NEAR(share, 1.0, 1e-6);
  // Bad arguments: a texture count other than 1 or 5, a model without textures.
  EXPECT_EQ(
      sh("resynth " + F + "corpus.mkv" + common + " --points " + tf.points + " --textures 3", &out),
      2)
      << out;
  fs::copy_file(model, dir / "bare.yaml");
  EXPECT_EQ(sh("resynth " + F + "corpus.mkv --model " + (dir / "bare.yaml").string() + " --rig " +
                   tf.rig + " --labels " + labels + " --points " + tf.points,
               &out),
            2)
      << out;
  EXPECT_NE(out.find("bare.textures"), std::string::npos) << out;
}

}  // namespace
