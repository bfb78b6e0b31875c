// Damaged parameter CSVs for the avatar (`mother view --params`, `mother say --params`):
// NaN/inf, wrong column counts, non-monotonic or non-finite timestamps, wrong types, out of
// range, empty or truncated files. Each is refused by load_param_csv with one line naming the
// file, the line and the column.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "render/avatar_params.hpp"

namespace mother::render {
namespace {

namespace fs = std::filesystem;

const std::string kHeader =
    "frame,sequence,timestamp_us,jaw_opening,lip_protrusion,lip_closing,lip_raising,jaw_advance,"
    "pharyngeal,rx,ry,rz,tx,ty,tz\n";
const std::string kRows =
    "0,0,1000000,0.1,0.2,0.3,0.4,0.5,0.6,0.01,0.02,0.03,1,2,480\n"
    "1,1,1040000,0.2,0.2,0.3,0.4,0.5,0.6,0.01,0.02,0.03,1,2,480\n"
    "2,2,1080000,nan,0.2,0.3,0.4,0.5,0.6,nan,nan,nan,nan,nan,nan\n"
    "3,3,1120000,0.4,0.2,0.3,0.4,0.5,0.6,0.01,0.02,0.03,1,2,480\n";

class ParamCsvDamage : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = (fs::temp_directory_path() / ("mother_params_damage_" + std::to_string(::getpid())))
               .string();
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    const std::string path = dir_ + "/" + name + ".csv";
    std::ofstream(path) << text;
    return path;
  }
  // The good file with `from` (which must occur) replaced by `to`.
  std::string damaged(const std::string& name, const std::string& from, const std::string& to) {
    std::string s = kHeader + kRows;
    const size_t at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) s.replace(at, from.size(), to);
    return write(name, s);
  }
  // Refused in one line "FILE:LINE: ... 'key' ..." (line 0: the file as a whole).
  void refused(const std::string& path, int line, const std::string& key) {
    std::vector<ParamSample> seq;
    const base::Status s = load_param_csv(path, &seq);
    ASSERT_FALSE(s.ok()) << path << " was accepted";
    EXPECT_EQ(s.exit_code(), 2) << s.message;
    const std::string where = line > 0 ? path + ":" + std::to_string(line) + ": " : path + ": ";
    EXPECT_EQ(s.message.rfind(where, 0), 0u) << s.message;
    EXPECT_EQ(s.message.find('\n'), std::string::npos) << s.message;
    if (!key.empty()) {
      EXPECT_NE(s.message.find("'" + key + "'"), std::string::npos)
          << "no '" << key << "' in: " << s.message;
    }
  }

  std::string dir_;
};

TEST_F(ParamCsvDamage, TheUndamagedFileLoads) {
  std::vector<ParamSample> seq;
  const base::Status s = load_param_csv(write("good", kHeader + kRows), &seq);
  ASSERT_TRUE(s.ok()) << s.message;
  ASSERT_EQ(seq.size(), 4u);
  EXPECT_EQ(seq[2].params[0], 0.2);  // nan holds the previous value
  EXPECT_FALSE(seq[2].has_pose);
  EXPECT_TRUE(seq[3].has_pose);
}

TEST_F(ParamCsvDamage, InfinityAnywhere) {
  refused(damaged("inf_param", "1040000,0.2,", "1040000,inf,"), 3, "jaw_opening");
  refused(damaged("neg_inf_pose", "2,480\n2,2", "-inf,480\n2,2"), 3, "ty");
  refused(damaged("inf_time", "1080000", "inf"), 4, "timestamp_us");
}

TEST_F(ParamCsvDamage, NonFiniteOrNonMonotonicTimestamps) {
  refused(damaged("nan_time", "1080000", "nan"), 4, "timestamp_us");
  refused(damaged("empty_time", "1080000", ""), 4, "timestamp_us");
  refused(damaged("back_time", "1120000", "1000000"), 5, "");
  refused(damaged("huge_time", "1120000", "1e30"), 5, "timestamp_us");
}

TEST_F(ParamCsvDamage, WrongColumnCount) {
  refused(damaged("extra_field", "1,2,480\n1,", "1,2,480,7\n1,"), 2, "");
  // A line that stops before a required column (optional trailing ones may be left out).
  refused(damaged("missing_field", "\n1,1,1040000,0.2,0.2,0.3,0.4,0.5,0.6,0.01,0.02,0.03,1,2,480",
                  "\n1,1,1040000,0.2,0.2,0.3"),
          3, "lip_raising");
  refused(write("no_column", "frame,timestamp_us,jaw_opening\n0,0,0.1\n"), 1, "");
  refused(write("twice",
                "timestamp_us,jaw_opening,lip_protrusion,lip_closing,lip_raising,"
                "jaw_advance,pharyngeal,jaw_opening\n0,1,2,3,4,5,6,7\n"),
          1, "jaw_opening");
}

TEST_F(ParamCsvDamage, WrongTypesAndOutOfRange) {
  refused(damaged("text", "1040000,0.2,0.2,", "1040000,0.2,high,"), 3, "lip_protrusion");
  refused(damaged("neg_frame", "\n3,3,", "\n-3,3,"), 5, "frame");
  refused(damaged("huge_param", "1120000,0.4", "1120000,4e200"), 5, "jaw_opening");
}

TEST_F(ParamCsvDamage, EmptyOrTruncated) {
  refused(write("empty", ""), 0, "");
  refused(write("header_only", kHeader), 0, "");
  refused(write("cut_line", kHeader + "0,0,1000000,0.1,0.2"), 2, "");
}

}  // namespace
}  // namespace mother::render
