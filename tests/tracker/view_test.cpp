// The live view of `mother track --view`: the fitted mesh projected into both views
// (render::MeshOverlay) lands on the true points; under a display (Xvfb: scripts/test.sh starts
// one) the window shows the avatar beside the camera frame with the mesh drawn over it, the CSV
// is complete, and closing the window stops the tracking cleanly with every output written;
// without a display --view fails at once with exit 2 and writes nothing.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "render/avatar_mesh_overlay.hpp"
#include "render/gl_context.hpp"
#include "tests/common/run_command.hpp"
#include "tests/common/truth_files.hpp"
#include "tests/tracker/tracker_fixture_util.hpp"
#include "tracker/writers.hpp"

namespace {

namespace fs = std::filesystem;
using namespace mother;
using tracker_test::fixture;
using tracker_test::inputs;

std::string run(const std::string& cmd, int* code) {
  const mother::testing_util::CommandRun r = mother::testing_util::run_command(cmd);
  *code = r.exit_code;
  return r.out;
}

std::vector<std::vector<std::string>> read_csv(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream f(path);
  for (std::string line; std::getline(f, line);) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    rows.push_back(cells);
  }
  return rows;
}

TEST(MeshOverlay, FittedMeshLandsOnTheTruePointsInBothViews) {
  const auto& in = inputs();
  render::MeshOverlay mo(in.mesh, in.rig);
  const int V = mo.vertex_count();
  ASSERT_GT(V, model::kPoints);
  EXPECT_GT(mo.edge_count(), V);  // a triangulated surface has more edges than vertices
  const model::TruthFrame& tf = in.apa_truth.frames[22];
  Eigen::Isometry3d pose;
  pose.matrix() = tf.camera_from_head;
  render::AvatarUpdate u;
  mo.fill(in.model.fit(tf.points), pose, &u);
  ASSERT_EQ(u.overlay_px.size(), size_t(2 * V));
  EXPECT_EQ(u.overlay_dots, 2 * model::kPoints);
  int compared[2] = {0, 0};
  double worst[2] = {0, 0};
  for (int i = 0; i < model::kPoints; ++i)
    for (int view = 0; view < 2; ++view) {
      const auto& truth_px = view == 0 ? tf.direct_px[size_t(i)] : tf.mirror_px[size_t(i)];
      const Eigen::Vector2f& px = u.overlay_px[size_t(mo.index(i, view))];
      EXPECT_EQ(mo.index(i, view), view * model::kPoints + i);
      if (!truth_px || !px.allFinite()) continue;
      worst[view] = std::max(worst[view], (px.cast<double>() - *truth_px).norm());
      ++compared[view];
    }
  // The model reproduces the points to a fraction of a mm: about a pixel at this distance.
  EXPECT_GT(compared[0], 50);
  EXPECT_GT(compared[1], 20);
  EXPECT_LT(worst[0], 3.0);
  EXPECT_LT(worst[1], 3.0);
  // Edges join seen vertices of one view only, and both views have some.
  int per_view[2] = {0, 0};
  for (const auto& e : u.overlay_edges) {
    ASSERT_GE(e[0], 0);
    ASSERT_LT(size_t(e[1]), u.overlay_px.size());
    EXPECT_TRUE(u.overlay_px[size_t(e[0])].allFinite() && u.overlay_px[size_t(e[1])].allFinite());
    const bool mirror0 = (e[0] >= model::kPoints && e[0] < 2 * model::kPoints) ||
                         e[0] >= 2 * model::kPoints + (V - model::kPoints);
    const bool mirror1 = (e[1] >= model::kPoints && e[1] < 2 * model::kPoints) ||
                         e[1] >= 2 * model::kPoints + (V - model::kPoints);
    EXPECT_EQ(mirror0, mirror1);
    ++per_view[mirror0 ? 1 : 0];
  }
  EXPECT_GT(per_view[0], mo.edge_count() / 2);
  EXPECT_GT(per_view[1], 0);
  // Refilling a recycled update gives the same picture (no stale state).
  const std::vector<Eigen::Vector2f> first = u.overlay_px;
  mo.fill(in.model.fit(tf.points), pose, &u);
  ASSERT_EQ(u.overlay_px.size(), first.size());
  for (size_t i = 0; i < first.size(); ++i) {
    EXPECT_EQ(first[i].allFinite(), u.overlay_px[i].allFinite()) << i;
    if (first[i].allFinite()) {
      EXPECT_EQ(first[i], u.overlay_px[i]) << i;
    }
  }
}

// The fixture model with its textures, made by the `mother` program once per test process.
class TrackView : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ =
        (fs::temp_directory_path() / ("mother_track_view_" + std::to_string(::getpid()))).string();
    fs::create_directories(dir_);
    const std::string bin = MOTHER_BIN, src = MOTHER_SOURCE_DIR;
    int code = 0;
    const truth_util::TruthFiles tf = corpus_truth();
    std::string out = run(bin + " build-model " + tf.points + " --labels " + src +
                              "/fixtures/corpus.labels.yaml --out " + dir_ + "/model.yaml",
                          &code);
    ASSERT_EQ(code, 0) << out;
    out = run(bin + " textures " + src + "/fixtures/corpus.mkv --model " + dir_ +
                  "/model.yaml --rig " + tf.rig + " --labels " + src +
                  "/fixtures/corpus.labels.yaml --points " + tf.points,
              &code);
    ASSERT_EQ(code, 0) << out;
  }
  static void TearDownTestSuite() {
    if (!std::getenv("MOTHER_KEEP_TEST_FILES")) fs::remove_all(dir_);
  }
  static std::string track_cmd() {
    return std::string(MOTHER_BIN) + " track --source file:" + fixture("apa-ipi-upu.mkv") +
           " --rig " + truth_util::truth_files(fixture("apa-ipi-upu.truth.json")).rig +
           " --model " + dir_ + "/model.yaml --quiet";
  }
  static truth_util::TruthFiles corpus_truth() {
    return truth_util::truth_files(std::string(MOTHER_SOURCE_DIR) + "/fixtures/corpus.truth.json");
  }
  static std::string dir_;
};
std::string TrackView::dir_;

bool have_display() {
  std::string why;
  return render::display_available(&why);
}

TEST_F(TrackView, WindowShowsTheAvatarBesideTheCameraWithTheMesh) {
  if (!have_display()) GTEST_SKIP() << "no display (run under Xvfb: scripts/test.sh does)";
  const std::string shot = dir_ + "/view.png", csv = dir_ + "/view.csv";
  const int n = 8;
  int code = 0;
  const std::string out = run(track_cmd() + " --view --close-at-end --max-frames " +
                                  std::to_string(n) + " --screenshot " + shot + " --out " + csv,
                              &code);
  ASSERT_EQ(code, 0) << out;
  EXPECT_NE(out.find("wrote " + shot), std::string::npos) << out;

  // The CSV is complete: header + one row per fitted frame, in order, all tracked.
  const auto rows = read_csv(csv);
  ASSERT_EQ(rows.size(), size_t(n + 1));
  ASSERT_EQ(rows[0], tracker::csv_columns());
  const size_t status =
      size_t(std::find(rows[0].begin(), rows[0].end(), "status") - rows[0].begin());  // by name
  for (int i = 1; i <= n; ++i) {
    ASSERT_EQ(rows[size_t(i)].size(), rows[0].size()) << i;
    EXPECT_EQ(rows[size_t(i)][0], std::to_string(i - 1));
    EXPECT_EQ(rows[size_t(i)][status], "tracking") << i;
  }

  // Avatar (left 640 × 480) beside the camera panel (right 640 × 480: the frame fills it).
  const cv::Mat img = cv::imread(shot);
  ASSERT_EQ(img.cols, 1280);
  ASSERT_EQ(img.rows, 480);
  const cv::Mat& frame = tracker_test::fixture_frames("apa-ipi-upu.mkv")[size_t(n - 1)];
  const cv::Vec3b bg(48, 40, 36);
  int face = 0, same = 0, cyan = 0, cyan_in_frame = 0, cyan_direct = 0, cyan_mirror = 0;
  auto is_cyan = [](const cv::Vec3b& p) { return p[0] > 180 && p[1] > 160 && p[2] < 130; };
  for (int y = 140; y < 480; ++y)  // below the parameter bars and the status line
    for (int x = 0; x < 640; ++x) {
      const cv::Vec3b a = img.at<cv::Vec3b>(y, x);
      face += cv::norm(cv::Vec3i(a) - cv::Vec3i(bg), cv::NORM_L1) > 30;
      const cv::Vec3b p = img.at<cv::Vec3b>(y, 640 + x), f = frame.at<cv::Vec3b>(y, x);
      same += cv::norm(cv::Vec3i(p) - cv::Vec3i(f), cv::NORM_L1) <= 12;
      if (is_cyan(p)) {
        ++cyan;
        (x < frame.cols / 2 ? cyan_direct : cyan_mirror) += 1;
      }
      cyan_in_frame += is_cyan(f);
    }
  const int area = 340 * 640;
  std::printf("avatar pixels %d, panel = frame %d, mesh pixels %d (direct %d, mirror %d)\n", face,
              same, cyan, cyan_direct, cyan_mirror);
  EXPECT_GT(face, area / 12);      // the textured head is drawn, not just the background
  EXPECT_GT(same, area * 8 / 10);  // the panel is the last tracked frame ...
  EXPECT_LT(same, area);           // ... with the mesh drawn over it
  EXPECT_LT(cyan_in_frame, 50);    // the mesh colour is not in the frame itself
  EXPECT_GT(cyan_direct, 500);     // the fitted mesh over the face in the direct view
  EXPECT_GT(cyan_mirror, 100);     // and in the mirror view
}

TEST_F(TrackView, ClosingTheWindowStopsTrackingAndWritesEverything) {
  if (!have_display()) GTEST_SKIP() << "no display (run under Xvfb: scripts/test.sh does)";
  const std::string csv = dir_ + "/quit.csv", rep = dir_ + "/quit.json", shot = dir_ + "/q.png";
  int code = 0;
  // --realtime paces the recording at 25 fps (6.8 s); the window closes after 10 frames, as if
  // q were pressed, long before the end.
  const std::string out = run(track_cmd() + " --realtime --view --view-frames 10 --screenshot " +
                                  shot + " --out " + csv + " --report " + rep,
                              &code);
  ASSERT_EQ(code, 0) << out;
  EXPECT_TRUE(fs::exists(shot));
  std::ifstream f(rep);
  ASSERT_TRUE(f.good());
  const nlohmann::json j = nlohmann::json::parse(f);
  const int frames = j["frames"].get<int>();
  EXPECT_GT(frames, 0);
  EXPECT_LT(frames, 169);  // stopped early
  const auto rows = read_csv(csv);
  ASSERT_EQ(rows.size(), size_t(frames + 1));  // every fitted frame is in the CSV
  EXPECT_EQ(rows.back().size(), tracker::csv_columns().size());
  EXPECT_NE(out.find("track gn: " + std::to_string(frames) + " frames"), std::string::npos) << out;
}

TEST_F(TrackView, WithoutADisplayViewFailsAtOnce) {
  const std::string csv = dir_ + "/nodisplay.csv";
  int code = 0;
  const std::string out =
      run("env -u DISPLAY -u WAYLAND_DISPLAY " + track_cmd() + " --view --out " + csv, &code);
  EXPECT_EQ(code, 2) << out;
  EXPECT_NE(out.find("--view: no display"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(csv));  // no work done, no output started
  // Options that only make sense with the window are refused without it.
  run(track_cmd() + " --screenshot " + dir_ + "/x.png", &code);
  EXPECT_EQ(code, 2);
}

}  // namespace

namespace {

// rms_training (the paper's 10, Fig. 7): the model's 34 training frames resynthesised at their
// measured postures, compared like tracked frames; below the tracked frames' oracle, as the
// paper's 10 is below its 12.8; the labels' central frames are the postures' frames.
TEST_F(TrackView, ReportHasTheTrainingResynthesisRms) {
  const std::string rep = dir_ + "/train.json", rep2 = dir_ + "/train2.json";
  const std::string train =
      " --training " + fixture("corpus.mkv") + " --training-points " + corpus_truth().points;
  int code = 0;
  std::string out = run(track_cmd() + " --max-frames 4 --truth " +
                            fixture("apa-ipi-upu.truth.json") + train + " --report " + rep,
                        &code);
  ASSERT_EQ(code, 0) << out;
  std::ifstream f(rep);
  const nlohmann::json j = nlohmann::json::parse(f);
  ASSERT_TRUE(j.contains("rms_training")) << j.dump();
  const double tr = j["rms_training"].get<double>();
  EXPECT_EQ(j["training_frames"].get<int>(), 34);
  EXPECT_GT(tr, 3.0);
  EXPECT_LT(tr, j["rms_oracle"].get<double>());
  EXPECT_LT(tr, j["rms_neutral"].get<double>() / 1.5);
  EXPECT_NE(out.find("training resynthesis rms"), std::string::npos) << out;
  out = run(track_cmd() + " --max-frames 1" + train + " --training-labels " +
                fixture("corpus.labels.yaml") + " --report " + rep2,
            &code);
  ASSERT_EQ(code, 0) << out;
  std::ifstream f2(rep2);
  const nlohmann::json j2 = nlohmann::json::parse(f2);
  EXPECT_EQ(j2["training_frames"].get<int>(), 34);
  EXPECT_NEAR(j2["rms_training"].get<double>(), tr, 1e-9);  // same frames, same measure
  // --training needs exactly one source of points and poses.
  run(track_cmd() + " --training " + fixture("corpus.mkv"), &code);
  EXPECT_EQ(code, 2);
  run(track_cmd() + train + " --training-points " + dir_ + "/none.json", &code);
  EXPECT_EQ(code, 2);
}

}  // namespace

namespace {

// Seed's time to gn's error (`--seed-target`): seed stopped on each frame at gn's RMS for the
// same frame reaches it (or runs to its own convergence) in fewer evaluations than untargeted;
// the report's one-core timings are there; bad uses are refused.
TEST_F(TrackView, SeedStopsAtGnsErrorFromItsCsv) {
  const std::string gn_csv = dir_ + "/gn3.csv", seed_csv = dir_ + "/seed3.csv";
  const std::string full_csv = dir_ + "/seedfull3.csv", rep = dir_ + "/gn3.json";
  int code = 0;
  std::string out =
      run(track_cmd() + " --max-frames 3 --out " + gn_csv + " --report " + rep, &code);
  ASSERT_EQ(code, 0) << out;
  std::ifstream f(rep);
  const nlohmann::json j = nlohmann::json::parse(f);
  EXPECT_GT(j["timings_us"]["fit_cpu_median"].get<double>(), 0);
  EXPECT_GT(j["timings_us"]["decode_cpu_median"].get<double>(), 0);
  EXPECT_EQ(j["timings_us"]["fit_cpu_tracking_frames"].get<double>(), 2);  // not the first
  EXPECT_GT(j["fit_fps_tracking"].get<double>(), 0);
  out = run(
      track_cmd() + " --max-frames 3 --method seed --seed-target " + gn_csv + " --out " + seed_csv,
      &code);
  ASSERT_EQ(code, 0) << out;
  out = run(track_cmd() + " --max-frames 3 --method seed --out " + full_csv, &code);
  ASSERT_EQ(code, 0) << out;
  // sequence → (rms, iterations), columns found by name
  auto read = [](const std::string& path) {
    std::map<std::string, std::pair<double, int>> rows;
    std::ifstream in(path);
    std::string line;
    std::vector<std::string> head;
    auto split = [](const std::string& l) {
      std::vector<std::string> v;
      std::stringstream ss(l);
      for (std::string c; std::getline(ss, c, ',');) v.push_back(c);
      return v;
    };
    if (std::getline(in, line)) head = split(line);
    auto col = [&](const char* n) {
      return size_t(std::find(head.begin(), head.end(), n) - head.begin());
    };
    const size_t seq = col("sequence"), rms = col("rms"), it = col("iterations");
    while (std::getline(in, line)) {
      const auto v = split(line);
      if (v.size() == head.size()) rows[v[seq]] = {std::stod(v[rms]), std::stoi(v[it])};
    }
    return rows;
  };
  const auto gn = read(gn_csv), seed = read(seed_csv), full = read(full_csv);
  ASSERT_EQ(gn.size(), 3u);
  ASSERT_EQ(seed.size(), 3u);
  ASSERT_EQ(full.size(), 3u);
  int reached = 0, evals = 0, evals_full = 0;
  for (const auto& [sq, r] : seed) {
    ASSERT_TRUE(gn.count(sq)) << sq;
    reached += r.first <= gn.at(sq).first + 1e-3;  // the CSV's decimals
    evals += r.second, evals_full += full.at(sq).second;
  }
  EXPECT_GE(reached, 2);
  EXPECT_LT(evals, evals_full);
  run(track_cmd() + " --max-frames 1 --seed-target " + gn_csv, &code);  // gn has no target
  EXPECT_EQ(code, 2);
  const std::string never = dir_ + "/never.csv";
  out = run(track_cmd() + " --max-frames 1 --method seed --seed-target " + dir_ +
                "/none.csv --out " + never,
            &code);
  EXPECT_EQ(code, 2);
  EXPECT_NE(out.find("--seed-target"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(never));  // refused before any output was started
}

}  // namespace
