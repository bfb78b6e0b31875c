// `mother demo`, the README's main job, end to end: every step of the chain runs and leaves its
// outputs (rig, model with its points and textures, track CSV with one row per frame, plot,
// coarticulation, speech, summary), from the camera alone. Slow-ish (a few minutes: the chain
// runs twice): it is the whole product on one machine.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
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

// Runs `mother demo` on the fixtures in `fixtures`, outputs in `out`; returns the log.
std::string demo(const fs::path& fixtures, const fs::path& out, const std::string& extra, int* rc) {
  fs::remove_all(out);
  const std::string log = out.string() + ".log";
  const std::string cmd = std::string(MOTHER_BIN) + " demo --no-live --fixtures " +
                          fixtures.string() + " --out " + out.string() + " " + extra + " > " + log +
                          " 2>&1";
  *rc = std::system(cmd.c_str());
  return slurp(log);
}

// The whole chain from the camera alone (camera-only issue): run once on the bundled fixtures
// (the truth beside them adds figures to the reports), once in a folder holding only the
// recordings, the labels and the target layout — no truth in reach — with --no-truth. Every
// output but the reports is byte-identical.
TEST(Demo, RunsTheWholeChainFromTheCameraAloneIdenticallyWithAndWithoutTruth) {
  const fs::path base =
      fs::temp_directory_path() / ("mother-demo-test-" + std::to_string(getpid()));
  fs::remove_all(base);
  fs::create_directories(base / "camera-only");
  const fs::path src = fs::path(MOTHER_SOURCE_DIR) / "fixtures";
  for (const char* f : {"calib.mkv", "corpus.mkv", "apa-ipi-upu.mkv", "pattern.mkv",
                        "corpus.labels.yaml", "apa-ipi-upu.labels.yaml", "target.yaml"})
    fs::copy_file(src / f, base / "camera-only" / f);
  for (const auto& e : fs::directory_iterator(base / "camera-only"))
    ASSERT_EQ(e.path().string().find("truth"), std::string::npos) << e.path();
  int rc = 0;
  const std::string log = demo(src, base / "with-truth", "", &rc);
  ASSERT_EQ(rc, 0) << log;
  const fs::path a = base / "with-truth";
  for (const char* f :
       {"capture-summary.txt", "summary.txt", "rig.yaml", "model.yaml", "model.points.json",
        "model.beads.json", "track.csv", "track.png", "track.json", "coartic.yaml", "say.wav"})
    EXPECT_TRUE(fs::exists(a / f)) << f << " missing\n" << log;
  const std::string summary = slurp(a / "summary.txt");
  EXPECT_EQ(summary.find("FAILED"), std::string::npos) << summary;
  std::printf("%s\n", summary.c_str());
  // One CSV row per frame of the 169-frame recording, plus the header.
  std::ifstream csv(a / "track.csv");
  int lines = 0;
  for (std::string l; std::getline(csv, l);) ++lines;
  EXPECT_EQ(lines, 170) << "got " << lines << " lines, expected 170 (header + 169 frames)";
  // The figures against the truth are in the model's report.
  EXPECT_NE(slurp(a / "model.json").find("errors_mm"), std::string::npos);

  const std::string log2 = demo(base / "camera-only", base / "camera-only-out", "--no-truth", &rc);
  ASSERT_EQ(rc, 0) << log2;
  const fs::path b = base / "camera-only-out";
  EXPECT_EQ(slurp(b / "model.json").find("errors_mm"), std::string::npos);
  int compared = 0;
  for (const auto& e : fs::recursive_directory_iterator(a)) {
    if (!e.is_regular_file()) continue;
    const fs::path rel = fs::relative(e.path(), a);
    const std::string ext = rel.extension().string(), name = rel.filename().string();
    // Reports and summaries carry the figures (and timings); the video's container its date.
    if (ext == ".json" && name != "model.points.json" && name != "model.beads.json") continue;
    if (ext == ".txt" || ext == ".mp4" || ext == ".log") continue;
    if (ext == ".png" && (name == "calib.png" || name == "track.png")) continue;  // figure plots
    ASSERT_TRUE(fs::exists(b / rel)) << rel << " only with the truth";
    EXPECT_TRUE(slurp(e.path()) == slurp(b / rel)) << rel << " differs with and without truth";
    ++compared;
  }
  EXPECT_GT(compared, 20);
  std::printf("%d outputs byte-identical with and without truth\n", compared);
  if (!HasFailure()) fs::remove_all(base);
}

}  // namespace
