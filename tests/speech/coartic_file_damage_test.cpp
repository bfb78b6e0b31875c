// Damaged coartic.yaml files (`mother say --coartic`): wrong types, NaN/inf, out-of-range
// widths and factors, vectors of the wrong size, truncated or empty files. Each is refused by
// load_coartic with one line naming the file and the key.
#include <gtest/gtest.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>

#include "speech/coartic.hpp"

namespace mother::speech {
namespace {

namespace fs = std::filesystem;

class CoarticDamage : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = (fs::temp_directory_path() / ("mother_coartic_damage_" + std::to_string(::getpid())))
               .string();
    fs::create_directories(dir_);
    Coartic co;
    co.vowels["a"] = {model::Params::Constant(0.5), 3};
    co.vowels["_"] = {model::Params::Zero(), 0};
    ConsonantModel p;
    p.c = model::Params::Constant(-1);
    p.w = model::Params::Constant(0.7);
    p.offset_s = 0.02;
    p.tokens = {"apa", "ipi"};
    p.fit_rms = model::Params::Constant(0.1);
    co.consonants["p"] = p;
    good_ = dir_ + "/good.yaml";
    ASSERT_TRUE(save_coartic(good_, co).ok());
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string damaged(const std::string& name, const std::function<void(YAML::Node)>& edit) {
    YAML::Node root = YAML::LoadFile(good_);
    edit(root);
    YAML::Emitter e;
    e << root;
    return write(name, e.c_str());
  }
  std::string write(const std::string& name, const std::string& text) {
    const std::string path = dir_ + "/" + name + ".yaml";
    std::ofstream(path) << text << "\n";
    return path;
  }
  void refused(const std::string& path, const std::string& key) {
    Coartic co;
    const base::Status s = load_coartic(path, &co);
    ASSERT_FALSE(s.ok()) << path << " was accepted";
    EXPECT_EQ(s.exit_code(), 2) << s.message;
    EXPECT_EQ(s.message.rfind(path + ": ", 0), 0u) << s.message;
    EXPECT_EQ(s.message.find('\n'), std::string::npos) << s.message;
    if (!key.empty())
      EXPECT_NE(s.message.find("'" + key + "'"), std::string::npos)
          << "no '" << key << "' in: " << s.message;
  }
  std::string dir_, good_;
};

TEST_F(CoarticDamage, TheUndamagedFileLoads) {
  Coartic co;
  const base::Status s = load_coartic(good_, &co);
  ASSERT_TRUE(s.ok()) << s.message;
  EXPECT_EQ(co.vowels.at("a").count, 3);
  EXPECT_DOUBLE_EQ(co.consonants.at("p").w[2], 0.7);
  EXPECT_EQ(co.consonants.at("p").tokens.size(), 2u);
}

TEST_F(CoarticDamage, WrongTypes) {
  refused(damaged("w_text", [](YAML::Node r) { r["consonants"]["p"]["w"][1] = "half"; }),
          "consonants.p.w[1]");
  refused(damaged("c_map", [](YAML::Node r) { r["consonants"]["p"]["c"] = "low"; }),
          "consonants.p.c");
  refused(damaged("vowels_list",
                  [](YAML::Node r) {
                    r["vowels"] = std::vector<int>{1, 2};
                  }),
          "vowels");
  refused(damaged("count_text", [](YAML::Node r) { r["vowels"]["a"]["count"] = "many"; }),
          "vowels.a.count");
  refused(damaged("offset_text", [](YAML::Node r) { r["consonants"]["p"]["offset_s"] = "soon"; }),
          "consonants.p.offset_s");
  refused(damaged("format", [](YAML::Node r) { r["format"] = "mother-coartic-0"; }), "format");
}

TEST_F(CoarticDamage, NaNOrInfinity) {
  refused(damaged("w_nan", [](YAML::Node r) { r["consonants"]["p"]["w"][3] = std::nan(""); }),
          "consonants.p.w[3]");
  refused(damaged("c_inf", [](YAML::Node r) { r["consonants"]["p"]["c"][0] = INFINITY; }),
          "consonants.p.c[0]");
  refused(
      damaged("sigma_inf", [](YAML::Node r) { r["consonants"]["p"]["sigma_a_s"][2] = INFINITY; }),
      "consonants.p.sigma_a_s[2]");
  refused(damaged("vowel_nan", [](YAML::Node r) { r["vowels"]["a"]["params"][5] = std::nan(""); }),
          "vowels.a.params[5]");
  refused(damaged("offset_inf", [](YAML::Node r) { r["consonants"]["p"]["offset_s"] = -INFINITY; }),
          "consonants.p.offset_s");
  refused(damaged("rms_inf", [](YAML::Node r) { r["consonants"]["p"]["fit_rms"][0] = INFINITY; }),
          "consonants.p.fit_rms[0]");
}

TEST_F(CoarticDamage, OutOfRange) {
  refused(damaged("w_big", [](YAML::Node r) { r["consonants"]["p"]["w"][0] = 1.5; }),
          "consonants.p.w[0]");
  refused(damaged("sigma_zero", [](YAML::Node r) { r["consonants"]["p"]["sigma_r_s"][4] = 0; }),
          "consonants.p.sigma_r_s[4]");
  refused(damaged("alpha_neg", [](YAML::Node r) { r["consonants"]["p"]["alpha"][1] = -2; }),
          "consonants.p.alpha[1]");
  refused(damaged("count_neg", [](YAML::Node r) { r["vowels"]["a"]["count"] = -1; }),
          "vowels.a.count");
  refused(damaged("offset_big", [](YAML::Node r) { r["consonants"]["p"]["offset_s"] = 60; }),
          "consonants.p.offset_s");
}

TEST_F(CoarticDamage, SizesThatDisagree) {
  refused(damaged("w_5",
                  [](YAML::Node r) {
                    YAML::Node w(YAML::NodeType::Sequence);
                    for (int i = 0; i < 5; ++i) w.push_back(0.5);
                    r["consonants"]["p"]["w"] = w;
                  }),
          "consonants.p.w");
  refused(damaged("params_7", [](YAML::Node r) { r["vowels"]["a"]["params"].push_back(0.0); }),
          "vowels.a.params");
  refused(damaged("k_rms_1",
                  [](YAML::Node r) { r["consonants"]["p"]["k_rms"] = std::vector<double>{0.1}; }),
          "consonants.p.k_rms");
}

TEST_F(CoarticDamage, TruncatedOrEmpty) {
  refused(write("empty", ""), "format");
  std::ifstream in(good_);
  const std::string all(std::istreambuf_iterator<char>(in), {});
  refused(write("cut", all.substr(0, all.find("consonants:"))), "consonants");
  refused(damaged("no_w", [](YAML::Node r) { r["consonants"]["p"].remove("w"); }),
          "consonants.p.w");
  refused(damaged("no_consonants",
                  [](YAML::Node r) { r["consonants"] = YAML::Node(YAML::NodeType::Map); }),
          "consonants");
}

}  // namespace
}  // namespace mother::speech
