// Committed fixtures are reproducible: re-rendering the first frames of each committed scene
// gives the same MJPEG bytes and the same truth, and all fixtures stay under 20 MB.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "capture/recording.hpp"
#include "sim/target.hpp"

namespace mother::sim {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

const fs::path kFixtures = fs::path(MOTHER_SOURCE_DIR) / "fixtures";

std::vector<capture::Frame> read_frames(const std::string& path, int n) {
  capture::RecordingReader r;
  std::vector<capture::Frame> out;
  if (!r.open(path).ok()) return out;
  capture::Frame f;
  while (int(out.size()) < n && r.read(&f).ok()) out.push_back(f);
  return out;
}

class Fixture : public ::testing::TestWithParam<const char*> {};

TEST_P(Fixture, RegeneratingTheFirstFramesReproducesTheCommittedOnes) {
  const std::string name = GetParam();
  const fs::path mkv = kFixtures / (name + ".mkv"), truth = kFixtures / (name + ".truth.json");
  if (!fs::exists(mkv)) GTEST_SKIP() << mkv << " not rendered (scripts/regen-fixtures.sh)";
  ASSERT_TRUE(fs::exists(truth));
  const fs::path d =
      fs::temp_directory_path() / ("mother_fix_" + name + std::to_string(::getpid()));
  fs::create_directories(d);
  const std::string out = (d / "x.mkv").string(), tj = (d / "x.json").string();
  const std::string cmd = std::string(MOTHER_BIN) + " simulate " +
                          (kFixtures / "scenes" / (name + ".yaml")).string() +
                          " --frames 3 --quiet --out " + out + " --truth " + tj;
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const auto a = read_frames(mkv.string(), 3), b = read_frames(out, 3);
  ASSERT_EQ(a.size(), 3u);
  ASSERT_EQ(b.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(a[i].payload, b[i].payload) << name << " frame " << i;
    EXPECT_EQ(a[i].timestamp_us, b[i].timestamp_us);
    EXPECT_EQ(a[i].sequence, b[i].sequence);
  }
  std::ifstream fa(truth), fb(tj);
  const json ja = json::parse(fa), jb = json::parse(fb);
  EXPECT_EQ(ja["rig"], jb["rig"]);
  EXPECT_EQ(ja["point_names"], jb["point_names"]);
  ASSERT_GE(ja["frames"].size(), 3u);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(ja["frames"][i], jb["frames"][i]) << name << " frame " << i;
  fs::remove_all(d);
}

INSTANTIATE_TEST_SUITE_P(Committed, Fixture,
                         ::testing::Values("calib", "corpus", "apa-ipi-upu", "heldout"));

TEST(Fixtures, CommittedFilesStayUnderTwentyMegabytes) {
  uintmax_t total = 0;
  for (const auto& e : fs::directory_iterator(kFixtures))
    if (e.is_regular_file()) total += e.file_size();
  EXPECT_LT(total, 20u * 1000 * 1000) << "fixtures/ holds " << total << " bytes";
}

TEST(Fixtures, TargetLayoutIsTheStandardOne) {
  TargetLayout l;
  std::string why;
  ASSERT_TRUE(load_layout((kFixtures / "target.yaml").string(), &l, &why)) << why;
  const TargetLayout s = TargetLayout::standard();
  ASSERT_EQ(l.tags.size(), s.tags.size());
  EXPECT_LT((l.target_from_head - s.target_from_head).norm(), 1e-9);
  for (size_t i = 0; i < l.tags.size(); ++i) {
    EXPECT_EQ(l.tags[i].id, s.tags[i].id);
    for (int k = 0; k < 4; ++k)
      EXPECT_LT((l.tags[i].corners[k] - s.tags[i].corners[k]).norm(), 1e-9);
  }
  EXPECT_EQ(l.tag_size_mm, s.tag_size_mm);
}

}  // namespace
}  // namespace mother::sim
