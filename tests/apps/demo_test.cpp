// `mother demo`, the README's main job, end to end on the bundled fixtures: every step of the
// chain runs and leaves its outputs (rig, model, textures, track CSV with one row per frame, plot,
// summary). Slow-ish (a minute or two): it is the whole product on one machine.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(Demo, RunsTheWholeChainOnTheFixtures) {
  fs::path out = fs::temp_directory_path() / ("mother-demo-test-" + std::to_string(getpid()));
  fs::remove_all(out);
  std::string cmd = std::string(MOTHER_BIN) + " demo --no-live --out " + out.string() + " > " +
                    (out.string() + ".log") + " 2>&1";
  int rc = std::system(cmd.c_str());
  std::string log = slurp(out.string() + ".log");
  ASSERT_EQ(rc, 0) << log;
  for (const char* f : {"capture-summary.txt", "summary.txt", "rig.yaml", "model.yaml", "track.csv",
                        "track.png", "track.json"})
    EXPECT_TRUE(fs::exists(out / f)) << f << " missing\n" << log;
  std::string summary = slurp(out / "summary.txt");
  EXPECT_EQ(summary.find("FAILED"), std::string::npos) << summary;
  // One CSV row per frame of the 169-frame recording, plus the header.
  std::ifstream csv(out / "track.csv");
  int lines = 0;
  for (std::string l; std::getline(csv, l);) ++lines;
  EXPECT_EQ(lines, 170) << "got " << lines << " lines, expected 170 (header + 169 frames)";
  fs::remove_all(out);
  fs::remove(out.string() + ".log");
}

}  // namespace
