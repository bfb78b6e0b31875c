// `mother landmarks` (apps/cmd_landmarks.cpp): arguments, the model's error, the CSV on the
// virtual speaker's fixture recording (dlib finds the direct view's face there), track mode's
// `detected` column, and the NME line on a real annotated photo when ../shared/realdata is
// present.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "landmarks/detector.hpp"
#include "tests/common/run_command.hpp"

namespace mother::landmarks {
namespace {

namespace fs = std::filesystem;
using testing_util::run_command;

const std::string kBin = MOTHER_BIN;
const std::string kFixture = std::string(MOTHER_SOURCE_DIR) + "/fixtures/apa-ipi-upu.mkv";

std::string temp(const std::string& name) {
  return (fs::temp_directory_path() / ("mother_cli_lm_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

std::vector<std::vector<std::string>> read_csv(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) cells.push_back(c);
    if (!line.empty() && line.back() == ',') cells.push_back("");
    rows.push_back(cells);
  }
  return rows;
}

TEST(CliLandmarks, ArgumentsAndModelErrors) {
  auto r = run_command(kBin + " landmarks");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("one of --source or --image"), std::string::npos) << r.out;
  r = run_command(kBin + " landmarks --image /nonexistent/x.png");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("/nonexistent/x.png"), std::string::npos) << r.out;
  r = run_command(kBin + " landmarks --source file:" + kFixture + " --model /nonexistent/m.dat");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("/nonexistent/m.dat"), std::string::npos) << r.out;
  r = run_command(kBin + " landmarks --source file:" + kFixture + " --upsample 9");
  EXPECT_EQ(r.exit_code, 2) << r.out;
}

TEST(CliLandmarks, CsvRowPerFrameOnTheFixture) {
  if (!fs::exists(kDefaultModelPath)) GTEST_SKIP() << kDefaultModelPath << " absent";
  for (const bool track : {false, true}) {
    const std::string csv = temp(track ? "track.csv" : "detect.csv");
    auto r = run_command(kBin + " landmarks --source file:" + kFixture + " --max-frames 6 --out " +
                         csv + (track ? " --track" : ""));
    ASSERT_EQ(r.exit_code, 0) << r.out;
    EXPECT_NE(r.out.find("frames 6, faces found 6 (100.0 %)"), std::string::npos) << r.out;
    const auto rows = read_csv(csv);
    ASSERT_EQ(rows.size(), 7u);
    ASSERT_EQ(rows[0].size(), 9u + 2 * 68 + 3);
    EXPECT_EQ(rows[0][9], "x1");
    EXPECT_EQ(rows[0].back(), "mouth_width_px");
    for (size_t i = 1; i < rows.size(); ++i) {
      ASSERT_EQ(rows[i].size(), rows[0].size()) << i;
      EXPECT_EQ(rows[i][0], std::to_string(i - 1));
      EXPECT_EQ(rows[i][2], "1");
      // The fixture's frames are 25 fps: 40 ms apart.
      if (i > 1) {
        EXPECT_EQ(std::stoll(rows[i][1]) - std::stoll(rows[i - 1][1]), 40000) << i;
      }
      // detected: every frame without --track, only the first one with it (redetect_every 10).
      EXPECT_EQ(rows[i][8], (!track || i == 1) ? "1" : "0") << i;
      const double iod = std::stod(rows[i][rows[0].size() - 3]);
      EXPECT_GT(iod, 30) << i;  // the direct view's face is ~180 px wide
      EXPECT_LT(iod, 200) << i;
      // The box holds the points' centre.
      const double bx = std::stod(rows[i][3]), bw = std::stod(rows[i][5]);
      const double x31 = std::stod(rows[i][9 + 2 * 30]);  // iBUG 31, the nose tip
      EXPECT_GT(x31, bx);
      EXPECT_LT(x31, bx + bw);
    }
    fs::remove(csv);
  }
}

TEST(CliLandmarks, NmeOnARealPhoto) {
  const std::string dir = "/work/shared/realdata/landmarks68";
  if (!fs::exists(dir)) GTEST_SKIP() << dir << " absent";
  if (!fs::exists(kDefaultModelPath)) GTEST_SKIP() << kDefaultModelPath << " absent";
  auto r = run_command(kBin + " landmarks --image " + dir + "/image_0001.png --pts " + dir +
                       "/image_0001.pts");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const size_t at = r.out.find("NME ");
  ASSERT_NE(at, std::string::npos) << r.out;
  const double nme = std::stod(r.out.substr(at + 4));
  EXPECT_GT(nme, 0);
  EXPECT_LT(nme, 0.06) << r.out;
}

}  // namespace
}  // namespace mother::landmarks
