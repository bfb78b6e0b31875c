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
#include <nlohmann/json.hpp>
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
// recordings, the labels and the target layout — no truth in reach — with --no-truth; and
// build-model with and without --truth writes the same bytes.
TEST(Demo, RunsTheWholeChainFromTheCameraAloneAndTruthOnlyAddsFigures) {
  const fs::path base =
      fs::temp_directory_path() / ("mother-demo-test-" + std::to_string(getpid()));
  fs::remove_all(base);
  fs::create_directories(base / "camera-only");
  const fs::path src = fs::path(MOTHER_SOURCE_DIR) / "fixtures";
  for (const char* f :
       {"calib.mkv", "corpus.mkv", "apa-ipi-upu.mkv", "pattern.mkv", "heldout.mkv",
        "corpus.labels.yaml", "apa-ipi-upu.labels.yaml", "heldout.labels.yaml", "target.yaml"})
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
  // The figures against the truth are in the model's report; bounds a little above today's
  // (beads 0.33 mm, lips 0.64, incisors 1.05, 0 misnamed on the calibrated rig) so that a
  // regression in the chain shows here (a lost mirror-only bead once brought back 8 misnamed).
  const nlohmann::json report = nlohmann::json::parse(slurp(a / "model.json"), nullptr, false);
  ASSERT_TRUE(report.is_object() && report.contains("errors_mm")) << "model.json: no errors_mm";
  const nlohmann::json& e = report["errors_mm"];
  EXPECT_EQ(report.value("misnamed", -1), 0) << "misnamed beads: got " << report["misnamed"];
  EXPECT_LT(e.value("beads", 1e9), 0.36) << "beads: got " << e["beads"] << " mm, expected < 0.36";
  EXPECT_LT(e.value("lips", 1e9), 0.7) << "lips: got " << e["lips"] << " mm, expected < 0.7";
  EXPECT_LT(e.value("incisors", 1e9), 1.2)
      << "incisors: got " << e["incisors"] << " mm, expected < 1.2";
  // Held-out resynthesis (camera-only issue): the 5 blended textures beat the neutral one.
  const nlohmann::json r5 =
      nlohmann::json::parse(slurp(a / "resynth-heldout.json"), nullptr, false);
  const nlohmann::json r1 =
      nlohmann::json::parse(slurp(a / "resynth-heldout-1.json"), nullptr, false);
  ASSERT_TRUE(r5.is_object() && r1.is_object()) << "held-out resynthesis reports missing";
  const double m5 = r5.value("mean", 1e9), m1 = r1.value("mean", 0.0);
  EXPECT_LT(m5, 0.9 * m1) << "held-out resynthesis: 5 textures " << m5 << ", 1 texture " << m1
                          << " grey levels: ratio " << m5 / m1 << ", expected < 0.9";

  const std::string log2 = demo(base / "camera-only", base / "camera-only-out", "--no-truth", &rc);
  ASSERT_EQ(rc, 0) << log2;
  const fs::path b = base / "camera-only-out";
  for (const char* f : {"rig.yaml", "model.yaml", "model.points.json", "model.beads.json",
                        "model.textures/textures.yaml", "track.csv", "coartic.yaml", "say.wav"})
    EXPECT_TRUE(fs::exists(b / f)) << f << " missing from the camera-only run\n" << log2;
  EXPECT_EQ(slurp(b / "model.json").find("errors_mm"), std::string::npos);
  // --truth only adds figures: build-model on one rig with and without it writes the same bytes.
  // (Across two runs of the whole chain, calibration differs in the last digits — Ceres' and
  // the detector's threads — so the comparison holds the rig fixed.)
  auto build = [&](const fs::path& dir, const std::string& extra) {
    fs::create_directories(dir);
    const std::string cmd =
        std::string(MOTHER_BIN) + " build-model " + (src / "corpus.mkv").string() + " --rig " +
        (a / "rig.yaml").string() + " --labels " + (src / "corpus.labels.yaml").string() +
        " --calib-rec " + (src / "calib.mkv").string() + " --layout " +
        (src / "target.yaml").string() + " --no-loo --out " + (dir / "model.yaml").string() +
        " --report " + (dir / "model.json").string() + " " + extra + " > " +
        (dir / "log").string() + " 2>&1";
    return std::system(cmd.c_str());
  };
  ASSERT_EQ(build(base / "bm-truth", "--truth " + (src / "corpus.truth.json").string()), 0);
  ASSERT_EQ(build(base / "bm-plain", ""), 0);
  int compared = 0;
  for (const auto& e : fs::recursive_directory_iterator(base / "bm-truth")) {
    if (!e.is_regular_file()) continue;
    const fs::path rel = fs::relative(e.path(), base / "bm-truth");
    if (rel == "model.json" || rel == "log") continue;  // the report carries the figures
    ASSERT_TRUE(fs::exists(base / "bm-plain" / rel)) << rel << " only with the truth";
    EXPECT_TRUE(slurp(e.path()) == slurp(base / "bm-plain" / rel))
        << rel << " differs with and without truth";
    ++compared;
  }
  EXPECT_GE(compared, 8);
  std::printf("%d outputs of build-model byte-identical with and without --truth\n", compared);
  if (!HasFailure()) fs::remove_all(base);
}

}  // namespace
