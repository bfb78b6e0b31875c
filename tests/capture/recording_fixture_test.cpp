// fixtures/pattern.mkv (scripts/regen-pattern.sh): what the other rooms and the demo rely on.
#include <gtest/gtest.h>

#include "capture/decode.hpp"
#include "capture/recording.hpp"

namespace mother::capture {
namespace {

const std::string kFixture = std::string(MOTHER_SOURCE_DIR) + "/fixtures/pattern.mkv";

TEST(PatternFixture, SummaryMatchesTheRegenScript) {
  RecordingSummary sum;
  Status s = summarize_recording(kFixture, &sum);
  ASSERT_TRUE(s.ok()) << s.message;
  EXPECT_EQ(sum.frames, 50u);
  EXPECT_EQ(sum.fourcc, kFourccMJPG);
  EXPECT_EQ(sum.width, 320);
  EXPECT_EQ(sum.height, 240);
  EXPECT_EQ(sum.gaps, 2u);
  EXPECT_EQ(sum.missing, 3u);
  EXPECT_EQ(sum.corrupt, 1u);
  EXPECT_NEAR(sum.duration_s, 52 * 0.04 * 50 / 49.0, 1e-6);  // sequences 0..52, 49 intervals
  EXPECT_EQ(sum.tags.at("pattern"), "frames=50,drop=12:13:30,corrupt=40");
}

TEST(PatternFixture, EveryIntactFrameDecodesAndTheCorruptOneIsRefused) {
  RecordingReader r;
  ASSERT_TRUE(r.open(kFixture).ok());
  Decoder dec;
  cv::Mat bgr;
  Frame f;
  int decoded = 0, refused = 0;
  Status s;
  while ((s = r.read(&f)).ok()) {
    EXPECT_EQ(f.timestamp_us, 1000000 + int64_t(f.sequence) * 40000);
    Status d = dec.to_bgr(f, &bgr);
    if (f.corrupt) {
      EXPECT_EQ(f.sequence, 40u);
      EXPECT_EQ(d.code, Status::kBadInput);
      ++refused;
    } else {
      ASSERT_TRUE(d.ok()) << d.message;
      EXPECT_EQ(bgr.cols, 320);
      ++decoded;
    }
  }
  EXPECT_TRUE(s.is_end()) << s.message;
  EXPECT_EQ(decoded, 49);
  EXPECT_EQ(refused, 1);
}

}  // namespace
}  // namespace mother::capture
