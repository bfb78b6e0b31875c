// `mother textures` and `mother resynth` end to end on the corpus fixture (truth points and rig),
// and their bad-input exits.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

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
  const std::string model = (dir / "model.yaml").string(), truth = F + "corpus.truth.json",
                    labels = F + "corpus.labels.yaml";
  std::string out;
  ASSERT_EQ(
      sh("build-model " + truth + " --labels " + labels + " --out " + model + " --no-loo", &out), 0)
      << out;
  const std::string common = " --model " + model + " --rig " + truth + " --labels " + labels;
  // Neither --points nor --truth: bad arguments.
  EXPECT_EQ(sh("textures " + F + "corpus.mkv" + common, &out), 2) << out;
  ASSERT_EQ(sh("textures " + F + "corpus.mkv" + common + " --truth " + truth + " --count 5", &out),
            0)
      << out;
  EXPECT_NE(out.find("k (1/mm)"), std::string::npos) << out;
  EXPECT_TRUE(fs::exists(dir / "model.textures" / "textures.yaml"));
  const std::string report = (dir / "rs.json").string();
  ASSERT_EQ(sh("resynth " + F + "corpus.mkv" + common + " --truth " + truth +
                   " --textures 5 --report " + report + " --out " + (dir / "png").string(),
               &out),
            0)
      << out;
  std::ifstream f(report);
  const nlohmann::json j = nlohmann::json::parse(f);
  ASSERT_EQ(j["frames"].size(), 34u);
  EXPECT_LT(j["mean"].get<double>(), 13.0);
  EXPECT_GT(j["mean"].get<double>(), 1.0);
  EXPECT_TRUE(fs::exists(dir / "png" / "0046_aSa.png"));
  // Bad arguments: a texture count other than 1 or 5, a model without textures.
  EXPECT_EQ(
      sh("resynth " + F + "corpus.mkv" + common + " --truth " + truth + " --textures 3", &out), 2)
      << out;
  fs::copy_file(model, dir / "bare.yaml");
  EXPECT_EQ(sh("resynth " + F + "corpus.mkv --model " + (dir / "bare.yaml").string() + " --rig " +
                   truth + " --labels " + labels + " --truth " + truth,
               &out),
            2)
      << out;
  EXPECT_NE(out.find("bare.textures"), std::string::npos) << out;
}

}  // namespace
