// Inputs libFuzzer found crashing the recording reader (fuzz/fuzz_recording.cpp, kept in
// fuzz/regressions/recording/): each is refused with an error naming the file, without a crash.
// Under `scripts/fuzz.sh` the same files run with ASan (a use after free in
// RecordingReader::open on a file whose codec has no decoder).
#include <gtest/gtest.h>

#include <filesystem>

#include "capture/recording.hpp"

namespace fs = std::filesystem;

namespace mother::capture {
namespace {

TEST(FuzzRegressions, RecordingReaderRefusesEveryKeptCrash) {
  const fs::path dir = fs::path(MOTHER_SOURCE_DIR) / "fuzz/regressions/recording";
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    RecordingReader r;
    Status s = r.open(e.path().string());
    Frame f;
    while (s.ok()) s = r.read(&f);
    EXPECT_FALSE(s.ok()) << e.path();
    if (s.code != Status::kEnd) {
      EXPECT_NE(s.message.find(e.path().string()), std::string::npos) << s.message;
    }
    RecordingSummary sum;
    (void)summarize_recording(e.path().string(), &sum);
    ++n;
  }
  EXPECT_GT(n, 0);
}

}  // namespace
}  // namespace mother::capture
