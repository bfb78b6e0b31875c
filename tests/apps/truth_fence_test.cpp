// The truth fence: only evaluation code may read the simulator's truth. The truth loaders live
// in evaluation units (a file whose name starts with "eval": model/eval_truth.*, calib/eval_*,
// tracker/evaluation.*, apps/eval_*); no other product source includes them or calls the loaders,
// except the commands listed below, whose --truth only adds figures to their report (the demo
// test checks their outputs are byte-identical with and without it). docs/ARCHITECTURE.md.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

namespace {

// Commands that read a truth for their --truth figures only (and --truth-corners, calibrate's
// documented estimator experiment). Adding a file here needs a reason in this comment.
const std::set<std::string> kFigureOnlyCommands = {"apps/cmd_calibrate.cpp", "apps/cmd_track.cpp"};

bool evaluation_unit(const fs::path& rel) { return rel.filename().string().rfind("eval", 0) == 0; }

// The product's sources that touch the truth loaders, outside evaluation units.
std::vector<std::string> leaks(const fs::path& root) {
  const std::regex touch(
      R"re(#include\s+"(model/eval_truth\.hpp|calib/eval_corners\.hpp)"|\bload_truth\s*\(|)re"
      R"re(\bcorner_errors_vs_truth\s*\()re");
  std::vector<std::string> out;
  for (const char* room : {"apps", "calib", "capture", "model", "render", "speech", "tracker"}) {
    if (!fs::exists(root / room)) continue;
    for (const auto& e : fs::directory_iterator(root / room)) {
      const fs::path p = e.path();
      if (p.extension() != ".cpp" && p.extension() != ".hpp") continue;
      const fs::path rel = fs::relative(p, root);
      if (evaluation_unit(rel) || kFigureOnlyCommands.count(rel.string())) continue;
      std::ifstream in(p);
      std::stringstream ss;
      ss << in.rdbuf();
      const std::string text = ss.str();
      std::smatch m;
      if (std::regex_search(text, m, touch)) out.push_back(rel.string() + ": " + m.str());
    }
  }
  return out;
}

TEST(TruthFence, NoProductSourceOutsideEvaluationReadsTheTruth) {
  const std::vector<std::string> l = leaks(MOTHER_SOURCE_DIR);
  std::string all;
  for (const std::string& s : l) all += "  " + s + "\n";
  EXPECT_TRUE(l.empty()) << "sources outside evaluation units that read the simulator's truth:\n"
                         << all;
}

// The fence can fail: a tree with one product file including the truth loader is caught.
TEST(TruthFence, CatchesALeak) {
  const fs::path root = fs::temp_directory_path() / ("mother_fence_" + std::to_string(::getpid()));
  fs::remove_all(root);
  fs::create_directories(root / "model");
  fs::create_directories(root / "render");
  std::ofstream(root / "model" / "eval_ok.cpp") << "#include \"model/eval_truth.hpp\"\n";
  std::ofstream(root / "render" / "texture.cpp") << "#include \"model/eval_truth.hpp\"\n";
  const std::vector<std::string> l = leaks(root);
  ASSERT_EQ(l.size(), 1u);
  EXPECT_NE(l[0].find("render/texture.cpp"), std::string::npos) << l[0];
  fs::remove_all(root);
}

}  // namespace
