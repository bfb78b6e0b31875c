// Inputs libFuzzer found crashing the rig loader (fuzz/fuzz_rig.cpp, kept in
// fuzz/regressions/rig/): each is refused with one line naming the file, without the library's
// text. (A damaged `rows:` in K once made OpenCV allocate 48 GB; a damaged key made OpenCV's
// parser throw std::length_error, which nothing caught.)
#include <gtest/gtest.h>

#include <filesystem>

#include "calib/rig.hpp"

namespace fs = std::filesystem;

namespace mother::calib {
namespace {

TEST(FuzzRegressions, RigLoaderRefusesEveryKeptCrash) {
  const fs::path dir = fs::path(MOTHER_SOURCE_DIR) / "fuzz/regressions/rig";
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    Rig rig;
    const base::Status s = Rig::load(e.path().string(), &rig, true);
    EXPECT_FALSE(s.ok()) << e.path();
    EXPECT_NE(s.message.find(e.path().string()), std::string::npos) << s.message;
    EXPECT_EQ(s.message.find('\n'), std::string::npos) << s.message;
    EXPECT_EQ(s.message.find("OpenCV("), std::string::npos) << s.message;
    ++n;
  }
  EXPECT_GT(n, 0);
}

}  // namespace
}  // namespace mother::calib
