// Damaged track CSVs (`mother learn-coartic`, `mother say --compare`, `mother track
// --seed-target`): NaN/inf values, wrong column counts, repeated sequences, non-monotonic or
// non-finite timestamps, wrong types, out of range, empty or truncated files. Each is refused by
// load_track_csv with one line naming the file, the line and the column.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "speech/track.hpp"

namespace mother::speech {
namespace {

namespace fs = std::filesystem;

class TrackCsvDamage : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = (fs::temp_directory_path() / ("mother_track_damage_" + std::to_string(::getpid())))
               .string();
    fs::create_directories(dir_);
    std::ifstream in(std::string(MOTHER_SOURCE_DIR) + "/tests/speech/data/apa.track.csv");
    good_.assign(std::istreambuf_iterator<char>(in), {});
    ASSERT_NE(good_.find(kRow2), std::string::npos);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    const std::string path = dir_ + "/" + name + ".csv";
    std::ofstream(path) << text;
    return path;
  }
  // The fixture with `from` (which must occur) replaced by `to`.
  std::string damaged(const std::string& name, const std::string& from, const std::string& to) {
    std::string s = good_;
    const size_t at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) s.replace(at, from.size(), to);
    return write(name, s);
  }
  void refused(const std::string& path, int line, const std::string& key) {
    Track t;
    const base::Status s = load_track_csv(path, &t);
    ASSERT_FALSE(s.ok()) << path << " was accepted";
    EXPECT_EQ(s.exit_code(), 2) << s.message;
    const std::string where = line > 0 ? path + ":" + std::to_string(line) + ": " : path + ": ";
    EXPECT_EQ(s.message.rfind(where, 0), 0u) << s.message;
    EXPECT_EQ(s.message.find('\n'), std::string::npos) << s.message;
    if (!key.empty())
      EXPECT_NE(s.message.find("'" + key + "'"), std::string::npos)
          << "no '" << key << "' in: " << s.message;
  }

  // Line 4 of the fixture (frame 2).
  static constexpr const char* kRow2 =
      "2,2,1080000,-1.9145,-0.9874,-0.6857,0.3804,1.1841,-1.8565,83.8906,-2.1851,-74.8424,"
      "-120.298,22.506,475.574,14.9551,6.3607,11.7271,25,tracking,-1";
  std::string dir_, good_;
};

TEST_F(TrackCsvDamage, TheUndamagedFileLoads) {
  Track t;
  const base::Status s = load_track_csv(write("good", good_), &t);
  ASSERT_TRUE(s.ok()) << s.message;
  EXPECT_EQ(t.rows.size(), 169u);
  EXPECT_NEAR(t.fps, 25, 1e-9);
  EXPECT_EQ(t.rows[2].timestamp_us, 1080000);
  // nan on a lost row is what the tracker writes when it has no fit: kept, flagged.
  Track lost;
  const std::string p = damaged("lost_nan", kRow2,
                                "2,2,1080000,nan,nan,nan,nan,nan,nan,nan,nan,nan,nan,nan,nan,"
                                "nan,nan,nan,0,lost,-1");
  ASSERT_TRUE(load_track_csv(p, &lost).ok());
  EXPECT_EQ(lost.at_sequence(2), nullptr);
}

TEST_F(TrackCsvDamage, NaNOrInfinity) {
  refused(damaged("nan_param", "2,2,1080000,-1.9145", "2,2,1080000,nan"), 4, "jaw_opening");
  refused(damaged("inf_param", "2,2,1080000,-1.9145,-0.9874", "2,2,1080000,-1.9145,inf"), 4,
          "lip_protrusion");
  refused(damaged("inf_pose", "83.8906", "-inf"), 4, "rx");
  refused(damaged("nan_rms", "14.9551,6.3607,11.7271", "15.3944,6.1223,nan"), 4, "rms");
  refused(damaged("inf_lost", kRow2,
                  "2,2,1080000,inf,nan,nan,nan,nan,nan,nan,nan,nan,nan,nan,nan,nan,nan,nan,0,"
                  "lost,-1"),
          4, "jaw_opening");
}

TEST_F(TrackCsvDamage, NonMonotonicOrNonFiniteTimestamps) {
  refused(damaged("ts_back", "2,2,1080000", "2,2,1000000"), 4, "timestamp_us");
  refused(damaged("ts_nan", "2,2,1080000", "2,2,nan"), 4, "timestamp_us");
  refused(damaged("ts_inf", "2,2,1080000", "2,2,inf"), 4, "timestamp_us");
  refused(damaged("ts_huge", "2,2,1080000", "2,2,1e300"), 4, "timestamp_us");
}

TEST_F(TrackCsvDamage, WrongColumnCount) {
  refused(damaged("fewer", kRow2, "2,2,1080000,-1.9145"), 4, "");
  refused(damaged("more", kRow2, std::string(kRow2) + ",7"), 4, "");
  refused(damaged("no_param", "pharyngeal,", "pharyngeal_x,"), 0, "pharyngeal");
}

TEST_F(TrackCsvDamage, WrongTypesOutOfRangeRepeats) {
  refused(damaged("text", "2,2,1080000,-1.9145", "2,2,1080000,open"), 4, "jaw_opening");
  refused(damaged("seq_text", "2,2,1080000", "2,two,1080000"), 4, "sequence");
  refused(damaged("seq_neg", "2,2,1080000", "2,-2,1080000"), 4, "sequence");
  refused(damaged("seq_frac", "2,2,1080000", "2,2.5,1080000"), 4, "sequence");
  refused(damaged("seq_repeat", "2,2,1080000", "2,1,1080000"), 4, "sequence");
  refused(damaged("frame_huge", "2,2,1080000", "1e300,2,1080000"), 4, "frame");
}

TEST_F(TrackCsvDamage, EmptyOrTruncated) {
  refused(write("empty", ""), 0, "");
  refused(write("header_only", good_.substr(0, good_.find('\n') + 1)), 0, "");
  const size_t cut = good_.find(kRow2) + 20;
  refused(write("cut", good_.substr(0, cut)), 4, "");
}

}  // namespace
}  // namespace mother::speech
