// The model commands end to end: build-model (from points files), model show,
// record-corpus, and their bad-input exits; plus the simulator's corpus when its fixture exists.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "model/build.hpp"
#include "model/eval_truth.hpp"
#include "model/face_model.hpp"
#include "tests/model/synth_util.hpp"

namespace mother::model {
namespace {

namespace fs = std::filesystem;

std::string tmpdir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("mother_model_cli_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

int sh(const std::string& args, std::string* out = nullptr) {
  const std::string log = (fs::temp_directory_path() / "mother_model_cli.log").string();
  const int rc =
      std::system((std::string(MOTHER_BIN) + " " + args + " > " + log + " 2>&1").c_str());
  if (out) {
    std::ifstream f(log);
    out->assign(std::istreambuf_iterator<char>(f), {});
  }
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

PointsFile synthetic_points(int n) {
  PointsFile pf;
  for (const Posture& p : synth::corpus(n, 31))
    pf.frames.push_back({p.frame, p.name, p.points, std::nullopt});
  return pf;
}

TEST(Cli, BuildModelFromPointsThenShow) {
  const std::string d = tmpdir("build");
  ASSERT_TRUE(save_points(d + "/points.json", synthetic_points(34)).ok());
  std::string out;
  ASSERT_EQ(sh("build-model " + d + "/points.json --out " + d + "/model.yaml --report " + d +
                   "/model.json",
               &out),
            0)
      << out;
  EXPECT_NE(out.find("jaw_opening"), std::string::npos);
  std::ifstream f(d + "/model.json");
  const nlohmann::json j = nlohmann::json::parse(f);
  ASSERT_EQ(j["variance"]["steps"].size(), 6u);
  EXPECT_GT(j["variance"]["total"].get<double>(), 0.95);
  EXPECT_LT(j["loo_rmse_mm"].get<double>(), 1.0);
  ASSERT_EQ(sh("model show " + d + "/model.yaml --out " + d + "/fig --size 96", &out), 0) << out;
  EXPECT_TRUE(fs::exists(d + "/fig/figure1.png"));
  EXPECT_TRUE(fs::exists(d + "/fig/param_lip_closing.png"));
  EXPECT_NE(out.find("total"), std::string::npos);
}

// A bead no posture measured (B07: merged in the profile view, or a name the reference never
// gave) is left out of the model — no truth fills it — and the report names it.
TEST(Cli, BuildModelLeavesNeverMeasuredBeadsOut) {
  const std::string d = tmpdir("unused");
  PointsFile pf = synthetic_points(20);
  for (MeasuredFrame& f : pf.frames) f.points.valid[6] = false;  // B07
  ASSERT_TRUE(save_points(d + "/points.json", pf).ok());
  std::string out;
  ASSERT_EQ(sh("build-model " + d + "/points.json --out " + d + "/m.yaml --report " + d + "/m.json",
               &out),
            0)
      << out;
  EXPECT_NE(out.find("B07"), std::string::npos) << out;
  std::ifstream f(d + "/m.json");
  const nlohmann::json j = nlohmann::json::parse(f);
  ASSERT_EQ(j["unused_beads"].size(), 1u) << j["unused_beads"];
  EXPECT_EQ(j["unused_beads"][0], "B07");
  FaceModel m;
  ASSERT_TRUE(FaceModel::load(d + "/m.yaml", &m).ok());
  for (const auto& t : m.topology.skin)
    for (int v : t) EXPECT_NE(v, 6) << "the skin uses the unused bead";
  for (const auto& t : m.topology.sewing)
    for (int v : t) EXPECT_NE(v, 6) << "the sewing uses the unused bead";
}

TEST(Cli, BadInputExitsTwoWithTheReason) {
  const std::string d = tmpdir("bad");
  std::string out;
  ASSERT_TRUE(save_points(d + "/few.json", synthetic_points(5)).ok());
  EXPECT_EQ(sh("build-model " + d + "/few.json --out " + d + "/m.yaml", &out), 2);
  EXPECT_NE(out.find("at least 7"), std::string::npos) << out;
  // One posture of 20 without beads (a frame the head pose missed) is left out and named; three
  // (15 % > BuildOptions::max_dropped_share) are an error naming the first.
  PointsFile pf = synthetic_points(20);
  for (int b = 0; b < 25; ++b) pf.frames[4].points.valid[b] = false;
  ASSERT_TRUE(save_points(d + "/hole.json", pf).ok());
  EXPECT_EQ(sh("build-model " + d + "/hole.json --out " + d + "/m.yaml", &out), 0) << out;
  EXPECT_NE(out.find("posture P4 (frame 4) left out"), std::string::npos) << out;
  for (int f : {9, 14})
    for (int b = 0; b < 25; ++b) pf.frames[size_t(f)].points.valid[b] = false;
  ASSERT_TRUE(save_points(d + "/holes.json", pf).ok());
  EXPECT_EQ(sh("build-model " + d + "/holes.json --out " + d + "/m.yaml", &out), 2);
  EXPECT_NE(out.find("'P4'"), std::string::npos) << out;
  std::ofstream(d + "/labels.yaml") << "segments:\n  - {name: a, first_frame: 0, last_frame: 5}\n"
                                       "  - {name: a, first_frame: 6, last_frame: 9}\n";
  EXPECT_EQ(
      sh("build-model " + d + "/holes.json --labels " + d + "/labels.yaml --out " + d + "/m.yaml",
         &out),
      2);
  EXPECT_NE(out.find("inconsistent labels"), std::string::npos) << out;
  EXPECT_EQ(sh("model show " + d + "/nope.yaml", &out), 2);
  EXPECT_EQ(sh("build-model " + d + "/nope.json --out " + d + "/m.yaml", &out), 2);
}

TEST(Cli, RecordCorpusWritesOneSegmentPerStimulus) {
  const std::string d = tmpdir("rec");
  std::string out;
  ASSERT_EQ(sh("record-corpus --source pattern: --out " + d + " --seconds 0.25 --yes", &out), 0)
      << out;
  Labels l;
  ASSERT_TRUE(load_labels(d + "/corpus.labels.yaml", &l).ok());
  ASSERT_EQ(l.segments.size(), 34u);
  EXPECT_EQ(l.segments[0].name, "a");
  EXPECT_EQ(l.segments[10].name, "apa");
  EXPECT_EQ(l.segments[33].name, "ulu");
  EXPECT_EQ(l.frames, l.segments.back().last_frame + 1);
  EXPECT_TRUE(fs::exists(d + "/corpus.mkv"));
}

// The simulator's corpus: the truth-derived model meets the figures.
TEST(Corpus, TruthDerivedModelMeetsThePaperFigures) {
  const std::string truth = std::string(MOTHER_SOURCE_DIR) + "/fixtures/corpus.truth.json";
  const std::string labels = std::string(MOTHER_SOURCE_DIR) + "/fixtures/corpus.labels.yaml";
  if (!fs::exists(truth) || !fs::exists(labels)) GTEST_SKIP() << "no corpus fixture yet";
  Truth t;
  ASSERT_TRUE(load_truth(truth, &t).ok());
  Labels l;
  ASSERT_TRUE(load_labels(labels, &l).ok());
  PointsFile pf;
  pf.rigid = t.rigid;
  for (const TruthFrame& f : t.frames)
    pf.frames.push_back({f.index, "", f.points, f.camera_from_head});
  std::vector<Posture> ps;
  std::string why;
  ASSERT_TRUE(select_postures(pf, &l, &ps, &why)) << why;
  ASSERT_EQ(ps.size(), 34u);
  FaceModel m;
  BuildReport r;
  ASSERT_TRUE(build_model(ps, pf.rigid, {}, &m, &r, &why)) << why;
  EXPECT_GE(r.variance_total, 0.95);
  for (const LoadingCheck& c : r.loadings) EXPECT_TRUE(c.ok) << c.name << ": " << c.detail;
  EXPECT_LT(r.loo_rmse_mm, 1.0);
}

}  // namespace
}  // namespace mother::model
