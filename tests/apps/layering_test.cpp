// The house's layering (docs/ARCHITECTURE.md): every room may use base/; rooms use only the
// rooms below them (capture ← calib ← model ← render ← tracker; capture ← landmarks ← tracker;
// speech → model and what it uses; sim → capture's frames and recording writer only; apps →
// all). Checked on the sources' #include lines, so a new include that runs back up the stack
// fails here, not in review.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

// What each room may include, besides itself and base/.
const std::map<std::string, std::set<std::string>> kMayUse = {
    {"base", {}},
    {"capture", {}},
    {"landmarks", {"capture"}},
    {"calib", {"capture"}},
    {"model", {"capture", "calib"}},
    {"render", {"capture", "calib", "model"}},
    {"tracker", {"capture", "landmarks", "calib", "model", "render"}},
    {"speech", {"capture", "calib", "model"}},
    {"sim", {"capture"}},
};
// sim/ may use only these of capture/ (it writes recordings; it never reads the product's rooms).
const std::set<std::string> kSimFromCapture = {"capture/frame.hpp", "capture/recording.hpp"};

std::vector<std::string> violations(const fs::path& root) {
  const std::regex inc(R"re(#include\s+"([a-z_]+)/([A-Za-z0-9_./]+)")re");
  std::vector<std::string> out;
  for (const auto& [room, allowed] : kMayUse) {
    if (!fs::exists(root / room)) continue;
    for (const auto& e : fs::directory_iterator(root / room)) {
      const fs::path p = e.path();
      if (p.extension() != ".cpp" && p.extension() != ".hpp") continue;
      std::ifstream in(p);
      std::string line;
      for (int n = 1; std::getline(in, line); ++n) {
        std::smatch m;
        if (!std::regex_search(line, m, inc)) continue;
        const std::string to = m[1], header = to + "/" + std::string(m[2]);
        if (!kMayUse.count(to) && to != "apps") continue;  // a library's own path
        bool ok = to == room || to == "base" || allowed.count(to);
        if (ok && room == "sim" && to == "capture") ok = kSimFromCapture.count(header) > 0;
        if (!ok)
          out.push_back(fs::relative(p, root).string() + ":" + std::to_string(n) + " includes " +
                        header);
      }
    }
  }
  return out;
}

TEST(Layering, EveryIncludeRunsDownTheStack) {
  const std::vector<std::string> v = violations(MOTHER_SOURCE_DIR);
  std::string all;
  for (const std::string& s : v) all += "  " + s + "\n";
  EXPECT_TRUE(v.empty()) << "includes against the layering of docs/ARCHITECTURE.md:\n" << all;
}

// The check can fail: base/ using capture/, calib/ using model/ and sim/ using capture's decoder
// are caught; model/ using calib/ and base/ is not.
TEST(Layering, CatchesAnIncludeUpTheStack) {
  const fs::path root = fs::temp_directory_path() / ("mother_layers_" + std::to_string(::getpid()));
  fs::remove_all(root);
  for (const char* r : {"base", "calib", "model", "sim"}) fs::create_directories(root / r);
  std::ofstream(root / "base" / "x.hpp") << "#include \"capture/frame.hpp\"\n";
  std::ofstream(root / "calib" / "y.cpp") << "#include <vector>\n#include \"model/points.hpp\"\n";
  std::ofstream(root / "sim" / "z.cpp") << "#include \"capture/decode.hpp\"\n";
  std::ofstream(root / "model" / "ok.cpp")
      << "#include \"calib/rig.hpp\"\n#include \"base/status.hpp\"\n";
  const std::vector<std::string> v = violations(root);
  fs::remove_all(root);
  ASSERT_EQ(v.size(), 3u);
  EXPECT_NE(v[0].find("base/x.hpp:1 includes capture/frame.hpp"), std::string::npos) << v[0];
  EXPECT_NE(v[1].find("calib/y.cpp:2 includes model/points.hpp"), std::string::npos) << v[1];
  EXPECT_NE(v[2].find("sim/z.cpp:1 includes capture/decode.hpp"), std::string::npos) << v[2];
}

}  // namespace
