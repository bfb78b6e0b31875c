// Inputs libFuzzer found crashing the scene loader (fuzz/fuzz_scene.cpp, kept in
// fuzz/regressions/scene/): each is refused with a message naming the file, without a crash. (A
// target layout path of ".." made yaml-cpp read a directory, and the std::ios_failure it threw
// was caught nowhere.)
#include <gtest/gtest.h>

#include <filesystem>

#include "sim/scene.hpp"

namespace fs = std::filesystem;

namespace mother::sim {
namespace {

TEST(FuzzRegressions, SceneLoaderRefusesEveryKeptCrash) {
  const fs::path dir = fs::path(MOTHER_SOURCE_DIR) / "fuzz/regressions/scene";
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    Scene scene;
    std::string why;
    EXPECT_FALSE(load_scene(e.path().string(), &scene, &why)) << e.path();
    EXPECT_FALSE(why.empty());
    ++n;
  }
  EXPECT_GT(n, 0);
}

// A directory where a file belongs is refused by the shared readers, not thrown through.
TEST(FuzzRegressions, ADirectoryIsNotAFile) {
  Scene scene;
  std::string why;
  EXPECT_FALSE(load_scene(fs::temp_directory_path().string(), &scene, &why));
  EXPECT_NE(why.find(fs::temp_directory_path().string()), std::string::npos) << why;
}

}  // namespace
}  // namespace mother::sim
