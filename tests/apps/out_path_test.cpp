// Every command with an output path refuses one whose directory does not exist before doing
// any work: exit 2, one message naming the option and the missing directory, nothing written
// (the inputs are the real fixtures, so each command would otherwise run).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "tests/common/run_command.hpp"

namespace fs = std::filesystem;

namespace {

struct Case {
  std::string name;  // for messages
  std::string args;  // after `mother`; MISSING stands for the missing directory
  std::string flag;  // the option named in the message
};

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
    s.replace(at, from.size(), to);
  return s;
}

TEST(OutPath, AMissingOutputDirectoryIsRefusedBeforeAnyWork) {
  const std::string fx = std::string(MOTHER_SOURCE_DIR) + "/fixtures/";
  const fs::path tmp = fs::temp_directory_path() / ("mother_out_path_" + std::to_string(getpid()));
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  const std::string missing = (tmp / "no" / "such").string();
  const std::string rig = (tmp / "rig.yaml").string();  // never read: the check comes first
  const std::vector<Case> cases = {
      {"record", "record --source pattern:frames=5 --out MISSING/rec.mkv", "--out"},
      {"simulate", "simulate " + fx + "scenes/calib.yaml --out MISSING/a.mkv", "--out"},
      {"simulate truth",
       "simulate " + fx + "scenes/calib.yaml --out " + (tmp / "a.mkv").string() +
           " --truth MISSING/a.truth.json",
       "--truth"},
      {"target", "target --layout " + fx + "target.yaml --out MISSING/t.pdf", "--out"},
      {"calibrate",
       "calibrate " + fx + "calib.mkv --layout " + fx + "target.yaml --out MISSING/rig.yaml",
       "--out"},
      {"calibrate report",
       "calibrate " + fx + "calib.mkv --layout " + fx + "target.yaml --out " + rig +
           " --report MISSING/c.json",
       "--report"},
      {"build-model",
       "build-model " + fx + "corpus.mkv --rig " + rig + " --labels " + fx +
           "corpus.labels.yaml --calib-rec " + fx + "calib.mkv --layout " + fx +
           "target.yaml --out MISSING/model.yaml",
       "--out"},
      {"track",
       "track --source " + fx + "apa-ipi-upu.mkv --rig " + rig + " --model " +
           (tmp / "m.yaml").string() + " --out MISSING/track.csv",
       "--out"},
      {"track plot",
       "track --source " + fx + "apa-ipi-upu.mkv --rig " + rig + " --model " +
           (tmp / "m.yaml").string() + " --plot MISSING/track.png",
       "--plot"},
      {"model show", "model show " + (tmp / "m.yaml").string() + " --out MISSING/pictures",
       "--out"},
      {"learn-coartic",
       "learn-coartic " + std::string(MOTHER_SOURCE_DIR) +
           "/tests/speech/data/vcv.track.csv --labels " + std::string(MOTHER_SOURCE_DIR) +
           "/tests/speech/data/vcv.labels.yaml --out MISSING/co.yaml",
       "--out"},
      {"record-corpus", "record-corpus --source pattern: --out MISSING/corpus --yes", "--out"},
      {"demo", "demo --no-live --out MISSING/demo-out", "--out"},
  };
  for (const Case& c : cases) {
    const std::string args = replace_all(c.args, "MISSING", missing);
    const auto r = mother::testing_util::run_command(std::string(MOTHER_BIN) + " " + args);
    EXPECT_EQ(r.exit_code, 2) << c.name << ": " << r.out;
    EXPECT_NE(r.out.find(c.flag + " " + missing + "/"), std::string::npos)
        << c.name << ": " << r.out;
    EXPECT_NE(r.out.find("directory " + missing + " does not exist"), std::string::npos)
        << c.name << ": " << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << c.name << ": " << r.out;
  }
  EXPECT_FALSE(fs::exists(tmp / "no")) << "a command created the missing directory";
  EXPECT_FALSE(fs::exists(tmp / "a.mkv")) << "simulate ran before checking --truth";
  fs::remove_all(tmp);
}

}  // namespace
