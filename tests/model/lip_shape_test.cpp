// The generic lip shape (model/lip_shape.hpp): its table is what learn_lip_shape gives on the
// documented sources, it places a speaker's lips from four features, and a lip chart found from
// the images alone lies near the true lips.
#include "model/lip_shape.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <cstdlib>
#include <sstream>

#include "model/eval_truth.hpp"

namespace mother::model {
namespace {

std::string fixture(const std::string& name) {
  return std::string(MOTHER_SOURCE_DIR) + "/fixtures/" + name;
}

// The sources of the generic table: MOTHER_LIP_SHAPE_FROM (':'-separated truth JSONs) when set,
// else the documented default, rendered here: speakers 101..106 of the apa-ipi-upu scene (other
// speakers than the fixtures' speaker 0, on whom the figures are measured).
std::vector<std::string> sources() {
  std::vector<std::string> out;
  if (const char* env = std::getenv("MOTHER_LIP_SHAPE_FROM")) {
    std::stringstream ss(env);
    for (std::string s; std::getline(ss, s, ':');)
      if (!s.empty()) out.push_back(s);
    return out;
  }
  const std::string dir = testing::TempDir() + "/lip_shape_" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  for (int n = 101; n <= 106; ++n) {
    const std::string t = dir + "/apa-" + std::to_string(n) + ".truth.json";
    const std::string cmd = std::string(MOTHER_BIN) + " simulate " +
                            fixture("scenes/apa-ipi-upu.yaml") + " --speaker " +
                            std::to_string(n) + " --out " + dir + "/apa.mkv --truth " + t +
                            " > /dev/null 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    out.push_back(t);
  }
  return out;
}

void truth_lips(const std::string& path, std::vector<LipChart>* lips,
                std::vector<Eigen::Vector3d>* lt) {
  Truth t;
  EXPECT_TRUE(load_truth(path, &t).ok()) << path;
  for (const TruthFrame& f : t.frames) {
    LipChart c;
    if (lip_chart_from(f.points, &c)) lips->push_back(c), lt->push_back(f.points.x[kLT]);
  }
}

TEST(LipShape, GenericShapeIsTheDocumentedLearning) {
  std::vector<LipChart> all;
  std::vector<Eigen::Vector3d> lt;
  for (const std::string& s : sources()) truth_lips(s, &all, &lt);
  LipShape m;
  std::string why;
  ASSERT_TRUE(learn_lip_shape(all, lt, &m, &why)) << why;
  if (std::getenv("MOTHER_PRINT_LIP_SHAPE")) {
    std::printf("constexpr int kFrames = %d;\n", m.frames);
    std::printf("constexpr double kTypical[3] = {%.4f, %.4f, %.4f};\n", m.p_typical, m.w_typical,
                m.z_typical);
    std::printf("constexpr double kLtOffset[3] = {%.4f, %.4f, %.4f};\n", m.lt_offset[0],
                m.lt_offset[1], m.lt_offset[2]);
    for (int i = 0; i < kLipPoints; ++i)
      std::printf("    {%.5f, %.6f, %.5f, %.6f, %.5f, %.6f},  // L%02d\n", m.k[i][0], m.k[i][1],
                  m.k[i][2], m.k[i][3], m.k[i][4], m.k[i][5], i + 1);
  }
  if (std::getenv("MOTHER_LIP_SHAPE_FROM")) GTEST_SKIP() << "printed a table from other sources";
  const LipShape& g = LipShape::generic();
  EXPECT_EQ(m.frames, g.frames);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(m.lt_offset[k], g.lt_offset[k], 2e-4) << "LT " << k;
  for (int i = 0; i < kLipPoints; ++i)
    for (int k = 0; k < 6; ++k) EXPECT_NEAR(m.k[i][k], g.k[i][k], 2e-4) << "L" << i + 1 << " " << k;
}

}  // namespace
}  // namespace mother::model
