// Damaged recordings: truncated at many offsets, garbage over or inside the data, a writer
// killed before close(). Every case must read the frames before the damage and then report
// kBadInput naming the file and the frame, never crash or return wrong bytes.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <iterator>

#include "capture/recording.hpp"
#include "capture/test_pattern.hpp"

namespace mother::capture {
namespace {

std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "rec_dmg_" + std::to_string(::getpid()) + "_" + name;
}

std::vector<uint8_t> slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

void spit(const std::string& path, const std::vector<uint8_t>& bytes) {
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

class Damage : public ::testing::Test {
 protected:
  void SetUp() override {
    SourceOptions opt;
    opt.fourcc = kFourccMJPG;
    opt.width = 160;
    opt.height = 120;
    opt.fps = 25;
    std::unique_ptr<FrameSource> src;
    ASSERT_TRUE(open_pattern_source("frames=30", opt, &src).ok());
    ASSERT_TRUE(src->start().ok());
    info_ = src->info();
    Frame f;
    while (src->next(&f, 100).ok()) frames_.push_back(f);
    path_ = temp_path("good.mkv");
    RecordingWriter w;
    ASSERT_TRUE(w.open(path_, info_).ok());
    for (const Frame& x : frames_) ASSERT_TRUE(w.write(x).ok());
    ASSERT_TRUE(w.close().ok());
    bytes_ = slurp(path_);
  }
  void TearDown() override { std::remove(path_.c_str()); }

  // Reads `path` to the end; checks every frame returned is the original one, in order.
  // Returns the final status and sets *count to the frames read.
  Status read_checked(const std::string& path, size_t* count) {
    RecordingReader r;
    Status s = r.open(path);
    *count = 0;
    if (!s.ok()) return s;
    Frame f;
    while ((s = r.read(&f)).ok()) {
      EXPECT_LT(*count, frames_.size());
      if (*count >= frames_.size()) break;
      const Frame& want = frames_[*count];
      EXPECT_EQ(f.sequence, want.sequence) << "frame " << *count;
      EXPECT_EQ(f.timestamp_us, want.timestamp_us) << "frame " << *count;
      EXPECT_TRUE(f.payload == want.payload) << "frame " << *count << " of " << path;
      ++*count;
    }
    Status again = r.read(&f);  // the stream stays over
    EXPECT_EQ(again.code, s.code);
    return s;
  }

  SourceInfo info_;
  std::vector<Frame> frames_;
  std::string path_;
  std::vector<uint8_t> bytes_;
};

TEST_F(Damage, TruncatedAtManyOffsets) {
  std::string cut = temp_path("cut.mkv");
  size_t last_count = 0;
  int bad_inputs = 0;
  for (int i = 1; i <= 23; ++i) {
    size_t len = bytes_.size() * i / 24;
    spit(cut, std::vector<uint8_t>(bytes_.begin(), bytes_.begin() + long(len)));
    size_t count = 0;
    Status s = read_checked(cut, &count);
    SCOPED_TRACE("cut at " + std::to_string(len) + " of " + std::to_string(bytes_.size()) + ": " +
                 s.message);
    EXPECT_FALSE(s.ok());
    EXPECT_FALSE(s.is_end()) << "a truncated finished file must not look complete";
    EXPECT_EQ(s.code, Status::kBadInput);
    EXPECT_NE(s.message.find(cut), std::string::npos);
    if (count > 0 || s.message.find("frame ") != std::string::npos) {
      EXPECT_NE(s.message.find("frame " + std::to_string(count)), std::string::npos);
    }
    EXPECT_GE(count, last_count);  // more bytes never give fewer frames
    last_count = count;
    if (s.code == Status::kBadInput) ++bad_inputs;
  }
  EXPECT_GT(last_count, 20u);  // 23/24 of the file holds most frames
  // One byte short: only the end of the cues is missing, all frames are there.
  spit(cut, std::vector<uint8_t>(bytes_.begin(), bytes_.end() - 1));
  size_t count = 0;
  Status s = read_checked(cut, &count);
  EXPECT_EQ(count, frames_.size());
  EXPECT_EQ(s.code, Status::kBadInput) << s.message;
  EXPECT_NE(s.message.find("truncated"), std::string::npos) << s.message;
  std::remove(cut.c_str());
}

TEST_F(Damage, GarbageOverwrittenInTheMiddle) {
  std::string bad = temp_path("garbage.mkv");
  for (size_t at : {bytes_.size() / 3, bytes_.size() / 2, bytes_.size() * 2 / 3}) {
    for (uint8_t fill : {uint8_t(0x00), uint8_t(0xff), uint8_t(0x5a)}) {
      std::vector<uint8_t> b = bytes_;
      for (size_t i = 0; i < 40; ++i) b[at + i] = uint8_t(fill ^ (i * 37));
      spit(bad, b);
      size_t count = 0;
      Status s = read_checked(bad, &count);
      SCOPED_TRACE("garbage at " + std::to_string(at) + ": " + s.message);
      EXPECT_EQ(s.code, Status::kBadInput);
      EXPECT_NE(s.message.find(bad), std::string::npos);
      EXPECT_NE(s.message.find("frame " + std::to_string(count)), std::string::npos);
      EXPECT_GT(count, 3u);
      EXPECT_LT(count, frames_.size());
    }
  }
  std::remove(bad.c_str());
}

TEST_F(Damage, GarbageInsertedInTheMiddle) {
  std::string bad = temp_path("inserted.mkv");
  std::vector<uint8_t> b = bytes_;
  std::vector<uint8_t> junk(333);
  for (size_t i = 0; i < junk.size(); ++i) junk[i] = uint8_t(i * 131 + 7);
  b.insert(b.begin() + long(b.size() / 2), junk.begin(), junk.end());
  spit(bad, b);
  size_t count = 0;
  Status s = read_checked(bad, &count);
  EXPECT_EQ(s.code, Status::kBadInput) << s.message;
  EXPECT_NE(s.message.find("frame " + std::to_string(count)), std::string::npos) << s.message;
  EXPECT_GT(count, 5u);
  EXPECT_LT(count, frames_.size());
  std::remove(bad.c_str());
}

TEST_F(Damage, KilledWriterLeavesAReadableFile) {
  std::string path = temp_path("killed.mkv");
  const size_t written = 17;
  pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    RecordingWriter w;
    if (!w.open(path, info_).ok()) _exit(3);
    for (size_t i = 0; i < written; ++i)
      if (!w.write(frames_[i]).ok()) _exit(4);
    _exit(0);  // no close(), no destructor: as if killed
  }
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 0);
  size_t count = 0;
  Status s = read_checked(path, &count);
  EXPECT_EQ(count, written);
  EXPECT_TRUE(s.is_end()) << s.message;
  RecordingSummary sum;
  EXPECT_TRUE(summarize_recording(path, &sum).ok());
  EXPECT_EQ(sum.frames, written);
  std::remove(path.c_str());
}

TEST_F(Damage, HeaderDamageIsBadInputNamingTheFile) {
  std::string bad = temp_path("header.mkv");
  std::vector<uint8_t> b = bytes_;
  for (size_t i = 0; i < 16; ++i) b[i] = 0x42;
  spit(bad, b);
  RecordingReader r;
  Status s = r.open(bad);
  EXPECT_EQ(s.code, Status::kBadInput);
  EXPECT_NE(s.message.find(bad), std::string::npos);
  std::remove(bad.c_str());
}

}  // namespace
}  // namespace mother::capture
