// The espeak-ng front end: category table, phone timing, stop landmarks, error messages, WAV.
#include "speech/frontend.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <fstream>

namespace mother::speech {
namespace {

TEST(PhoneCategory, TableMapsEspeakMnemonics) {
  EXPECT_EQ(phone_category("a"), "a");
  EXPECT_EQ(phone_category("'a"), "a");
  EXPECT_EQ(phone_category("A~"), "a");
  EXPECT_EQ(phone_category("O~"), "o");
  EXPECT_EQ(phone_category("E~"), "E");
  EXPECT_EQ(phone_category("W~"), "W");
  EXPECT_EQ(phone_category("@-"), "W");
  EXPECT_EQ(phone_category("b"), "p");
  EXPECT_EQ(phone_category("m"), "p");
  EXPECT_EQ(phone_category("v"), "f");
  EXPECT_EQ(phone_category("Z"), "S");
  EXPECT_EQ(phone_category("z"), "s");
  EXPECT_EQ(phone_category("n^"), "k");
  EXPECT_EQ(phone_category("R"), "r");
  EXPECT_EQ(phone_category("j"), "i");
  EXPECT_EQ(phone_category("w"), "u");
  EXPECT_EQ(phone_category("_:"), "_");
  EXPECT_EQ(phone_category(";"), "_");
  EXPECT_EQ(phone_category("Q"), "");
}

TEST(Synthesize, ApaGivesTimedPhonesAndAudio) {
  FrontEndOptions o;
  Utterance u;
  base::Status s = synthesize("apa", o, &u);
  ASSERT_TRUE(s.ok()) << s.message;
  EXPECT_EQ(u.sample_rate, 22050);
  std::vector<std::string> cats;
  for (const Phone& p : u.phones) cats.push_back(p.category);
  EXPECT_EQ(cats, (std::vector<std::string>{"_", "a", "p", "a", "_"}));
  // Contiguous phones covering the padded audio.
  EXPECT_DOUBLE_EQ(u.phones.front().start_s, 0);
  for (size_t i = 1; i < u.phones.size(); ++i)
    EXPECT_DOUBLE_EQ(u.phones[i].start_s, u.phones[i - 1].end_s);
  EXPECT_NEAR(u.phones.back().end_s, u.duration_s(), 1e-3);
  // The stop's landmark (closure centre) precedes its burst event, inside the previous vowel.
  const Phone& p = u.phones[2];
  EXPECT_LT(p.landmark_s, p.start_s - 0.005);
  EXPECT_GT(p.landmark_s, u.phones[1].start_s);
  // Leading silence really is silent, and there is speech after it.
  const size_t lead = size_t(o.lead_s * u.sample_rate);
  int peak_lead = 0, peak_speech = 0;
  for (size_t i = 0; i < u.samples.size(); ++i)
    (i < lead ? peak_lead : peak_speech) =
        std::max(i < lead ? peak_lead : peak_speech, std::abs(int(u.samples[i])));
  EXPECT_EQ(peak_lead, 0);
  EXPECT_GT(peak_speech, 1000);
}

TEST(Synthesize, ClearErrors) {
  FrontEndOptions o;
  Utterance u;
  base::Status s = synthesize("   ", o, &u);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message.find("empty"), std::string::npos) << s.message;
  o.voice = "no-such-voice";
  s = synthesize("bonjour", o, &u);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message.find("unknown voice"), std::string::npos) << s.message;
  o.voice = "fr";
  s = synthesize("Hello world, my friend", o, &u);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message.find("not French"), std::string::npos) << s.message;
  s = synthesize("...", o, &u);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message.find("nothing to pronounce"), std::string::npos) << s.message;
  o.rate_wpm = 10;
  s = synthesize("bonjour", o, &u);
  EXPECT_FALSE(s.ok());
}

TEST(Synthesize, ProgressReachesOne) {
  double last = -1;
  int calls = 0;
  Utterance u;
  ASSERT_TRUE(synthesize("la tour, la selle, les clés", {}, &u, [&](double f) {
                EXPECT_GE(f, last);
                last = f, ++calls;
              }).ok());
  EXPECT_GE(calls, 2);
  EXPECT_DOUBLE_EQ(last, 1.0);
}

TEST(Wav, HeaderAndSize) {
  const std::string path = testing::TempDir() + "/speech_test.wav";
  std::vector<int16_t> x(1000, 7);
  ASSERT_TRUE(write_wav(path, x, 22050).ok());
  std::ifstream f(path, std::ios::binary);
  std::string all((std::istreambuf_iterator<char>(f)), {});
  ASSERT_EQ(all.size(), 44u + 2000u);
  EXPECT_EQ(all.substr(0, 4), "RIFF");
  EXPECT_EQ(all.substr(8, 8), "WAVEfmt ");
  uint32_t rate;
  std::memcpy(&rate, all.data() + 24, 4);
  EXPECT_EQ(rate, 22050u);
  EXPECT_FALSE(write_wav("/nonexistent-dir/x.wav", x, 22050).ok());
}

}  // namespace
}  // namespace mother::speech
