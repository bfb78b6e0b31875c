// Damaged labels YAML files (fixtures/corpus.labels.yaml edited): wrong types, negative,
// reversed or overlapping frame ranges, ranges past the recording, unknown posture names,
// empty files. Each is refused at load with one line naming the file and the key.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "model/points.hpp"

namespace mother::model {
namespace {

namespace fs = std::filesystem;

class LabelsDamage : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = (fs::temp_directory_path() / ("mother_labels_damage_" + std::to_string(::getpid())))
               .string();
    fs::create_directories(dir_);
    std::ifstream in(std::string(MOTHER_SOURCE_DIR) + "/fixtures/corpus.labels.yaml");
    good_.assign(std::istreambuf_iterator<char>(in), {});
    ASSERT_NE(good_.find("{name: \"E\", first_frame: 3, last_frame: 5, center: 4}"),
              std::string::npos);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // The fixture with `from` replaced by `to` (which must occur), written as NAME.yaml.
  std::string damaged(const std::string& name, const std::string& from, const std::string& to) {
    std::string s = good_;
    const size_t at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) s.replace(at, from.size(), to);
    return write(name, s);
  }
  std::string write(const std::string& name, const std::string& text) {
    const std::string path = dir_ + "/" + name + ".yaml";
    std::ofstream(path) << text;
    return path;
  }
  void refused(const std::string& path, const std::string& key, bool unique = true) {
    Labels l;
    const base::Status s = load_labels(path, &l, unique);
    ASSERT_FALSE(s.ok()) << path << " was accepted";
    EXPECT_EQ(s.exit_code(), 2) << s.message;
    EXPECT_EQ(s.message.rfind(path + ": ", 0), 0u) << s.message;
    EXPECT_EQ(s.message.find('\n'), std::string::npos) << s.message;
    if (!key.empty()) {  // "": the parser refuses it, naming line and column instead of a key
      EXPECT_NE(s.message.find("'" + key), std::string::npos)
          << "no '" << key << " in: " << s.message;
    }
  }

  std::string dir_, good_;
};

const std::string kE = "{name: \"E\", first_frame: 3, last_frame: 5, center: 4}";

TEST_F(LabelsDamage, TheUndamagedFileLoads) {
  Labels l;
  const base::Status s = load_labels(write("good", good_), &l);
  ASSERT_TRUE(s.ok()) << s.message;
  EXPECT_EQ(l.segments.size(), 34u);
  EXPECT_EQ(l.segments[1].name, "E");
  EXPECT_EQ(l.segments[1].center, 4);
}

TEST_F(LabelsDamage, WrongTypes) {
  refused(damaged("type_first", kE, "{name: \"E\", first_frame: three, last_frame: 5}"),
          "segments[1].first_frame");
  refused(damaged("type_float", kE, "{name: \"E\", first_frame: 3.5, last_frame: 5}"),
          "segments[1].first_frame");
  refused(damaged("type_name", kE, "{name: [E], first_frame: 3, last_frame: 5}"),
          "segments[1].name");
  refused(damaged("type_segment", "  - " + kE, "  - E"), "segments[1]");
  refused(damaged("type_fps", "fps: 25", "fps: fast"), "fps");
  refused(damaged("type_frames", "frames: 102", "frames: [102]"), "frames");
  refused(damaged("type_segments", "segments:\n", "segments: 3\nx:\n"), "segments");
}

TEST_F(LabelsDamage, NotFiniteOrOutOfRange) {
  refused(damaged("fps_nan", "fps: 25", "fps: .nan"), "fps");
  refused(damaged("fps_inf", "fps: 25", "fps: .inf"), "fps");
  refused(damaged("fps_zero", "fps: 25", "fps: 0"), "fps");
  refused(damaged("neg_first", kE, "{name: \"E\", first_frame: -3, last_frame: 5}"),
          "segments[1].first_frame");
  refused(damaged("huge_last", kE, "{name: \"E\", first_frame: 3, last_frame: 99999999999}"),
          "segments[1].last_frame");
  refused(damaged("frames_neg", "frames: 102", "frames: -1"), "frames");
  refused(damaged("center_out", kE, "{name: \"E\", first_frame: 3, last_frame: 5, center: 9}"),
          "segments[1].center");
  refused(
      damaged("past_end", "first_frame: 99, last_frame: 101", "first_frame: 99, last_frame: 102"),
      "segments[33].last_frame");
}

TEST_F(LabelsDamage, ReversedAndOverlappingRanges) {
  refused(damaged("reversed", kE, "{name: \"E\", first_frame: 5, last_frame: 3}"),
          "segments[1].last_frame");
  // E now runs into e (6..8): the message names both.
  const std::string p = damaged("overlap", kE, "{name: \"E\", first_frame: 3, last_frame: 6}");
  refused(p, "segments");
  Labels l;
  const base::Status s = load_labels(p, &l);
  EXPECT_NE(s.message.find("'E' ends at frame 6, 'e' starts at 6"), std::string::npos) << s.message;
  // The same overlap in an utterance's labels (names may repeat there).
  refused(p, "segments", /*unique=*/false);
}

TEST_F(LabelsDamage, UnknownOrRepeatedPostureNames) {
  refused(damaged("name_space", "name: \"E\"", "name: \"E E\""), "segments[1].name");
  refused(damaged("name_digit", "name: \"E\"", "name: \"E2\""), "segments[1].name");
  refused(damaged("name_q", "name: \"E\"", "name: \"q\""), "segments[1].name");
  refused(damaged("name_empty", "name: \"E\"", "name: \"\""), "segments[1].name");
  refused(damaged("name_twice", "name: \"E\"", "name: \"a\""), "segments");
}

TEST_F(LabelsDamage, TruncatedOrEmpty) {
  refused(write("empty", ""), "segments");
  refused(write("comment_only", "# nothing\n"), "segments");
  refused(write("cut", good_.substr(0, good_.find("segments:"))), "segments");
  refused(write("cut_mid", good_.substr(0, good_.find("last_frame: 5"))), "");
  refused(
      write("cut_line", good_.substr(0, good_.find("  - {name: \"e\"")) + "  - {name: \"e\"}\n"),
      "segments[2].first_frame");
}

}  // namespace
}  // namespace mother::model
