// Öhman learning on synthetic VCVs made from a known model: w, c, k and the timing come back;
// the file round-trips; generation's order and constraints hold.
#include "speech/coartic.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "speech/evaluate.hpp"
#include "speech/generate.hpp"

namespace mother::speech {
namespace {

const model::Params kC = (model::Params() << -0.5, 0.2, 3, 2, 0.3, 0.1).finished();
const model::Params kW = (model::Params() << 0.6, 0.3, 1, 0.9, 0.5, 0.8).finished();
const Emergence kK{0.06, 0.09, 2};

model::Params vowel(const std::string& v) {
  if (v == "a") return (model::Params() << 2, 0, 0, 0.5, -1, 0).finished();
  if (v == "i") return (model::Params() << 0, -1, -0.5, 0, 0, 1).finished();
  return (model::Params() << 0.5, 1.5, 0, 0, 0.5, -1).finished();
}

// "_ V C V _" per context, one track: p = v + k w (c − v) around the closure centre.
LabelledTrack synthetic(const std::string& cons) {
  LabelledTrack lt;
  lt.name = "synthetic";
  lt.labels.fps = 25;
  int f = 0;
  std::vector<std::pair<int, double>> peaks;  // frame range start, t*
  for (const std::string v : {"a", "i", "u"}) {
    lt.labels.segments.push_back({"_", f, f + 9}), f += 10;
    lt.labels.segments.push_back({v, f, f + 5}), f += 6;
    lt.labels.segments.push_back({cons, f, f + 2});
    peaks.push_back({f - 6, (f + 1) / 25.0}), f += 3;
    lt.labels.segments.push_back({v, f, f + 5}), f += 6;
  }
  lt.labels.segments.push_back({"_", f, f + 9}), f += 10;
  lt.labels.frames = f;
  for (int i = 0; i < f; ++i) {
    TrackRow r;
    r.frame = r.sequence = i;
    size_t ctx = std::min<size_t>(2, std::max(0, i - 10) / 25);
    const model::Params v = vowel(std::string(1, "aiu"[ctx]));
    const double t = i / 25.0;
    for (int x = 0; x < model::kParams; ++x)
      r.params[x] = v[x] + kK.at(t - peaks[ctx].second) * kW[x] * (kC[x] - v[x]);
    lt.track.rows.push_back(r);
  }
  return lt;
}

TEST(Learn, RecoversOhmanParameters) {
  Coartic co;
  LearnReport rep;
  std::string why;
  ASSERT_TRUE(learn_coartic({synthetic("p"), synthetic("f")}, {}, &co, &rep, &why)) << why;
  ASSERT_EQ(rep.tokens.size(), 6u);
  ASSERT_EQ(co.consonants.count("p"), 1u);
  for (const std::string c : {"p", "f"}) {
    const ConsonantModel& cm = co.consonants.at(c);
    EXPECT_EQ(cm.tokens.size(), 3u);
    for (int x = 0; x < model::kParams; ++x) {
      EXPECT_NEAR(cm.w[x], kW[x], 0.05) << c << " " << x;
      EXPECT_NEAR(cm.w[x] * (cm.c[x] - 0.7), kW[x] * (kC[x] - 0.7), 0.1) << c << " " << x;
      EXPECT_NEAR(cm.k[x].at(0.0), 1.0, 1e-12);
      EXPECT_NEAR(cm.k[x].at(-0.06), kK.at(-0.06), 0.15) << c << " " << x;
      EXPECT_NEAR(cm.k[x].at(0.08), kK.at(0.08), 0.15) << c << " " << x;
    }
  }
  // Timing: t* is the closure's centre frame; for a stop the landmark is the closure centre
  // (half a frame later), for [f] the onset (a frame earlier).
  EXPECT_NEAR(co.consonants.at("p").offset_s, -0.02, 1e-9);
  EXPECT_NEAR(co.consonants.at("f").offset_s, 0.04, 1e-9);
  // Vowel targets from the vowel centres (perturbed a little by the consonant's tails).
  EXPECT_NEAR(co.vowels.at("a").params[0], 2.0, 0.1);
  EXPECT_EQ(co.vowels.at("a").count, 4);  // 2 segments per token, 2 tracks
}

TEST(Learn, RefusesLabelsWithoutVcv) {
  LabelledTrack lt = synthetic("p");
  for (auto& s : lt.labels.segments)
    if (s.name == "p") s.name = "x";
  Coartic co;
  LearnReport rep;
  std::string why;
  EXPECT_FALSE(learn_coartic({lt}, {}, &co, &rep, &why));
  EXPECT_NE(why.find("no VCV"), std::string::npos);
}

TEST(Learn, DropsTokensWithLostFrames) {
  LabelledTrack lt = synthetic("p");
  lt.track.rows[18].status = "lost";  // inside the first token
  Coartic co;
  LearnReport rep;
  std::string why;
  ASSERT_TRUE(learn_coartic({lt}, {}, &co, &rep, &why)) << why;
  EXPECT_EQ(rep.tokens.size(), 2u);
  ASSERT_EQ(rep.notes.size(), 1u);
  EXPECT_NE(rep.notes[0].find("lost"), std::string::npos);
}

TEST(CoarticFile, RoundTrips) {
  Coartic co;
  LearnReport rep;
  std::string why;
  ASSERT_TRUE(learn_coartic({synthetic("t")}, {}, &co, &rep, &why)) << why;
  const std::string path = testing::TempDir() + "/coartic_test.yaml";
  ASSERT_TRUE(save_coartic(path, co).ok());
  Coartic back;
  base::Status s = load_coartic(path, &back);
  ASSERT_TRUE(s.ok()) << s.message;
  const ConsonantModel &a = co.consonants.at("t"), &b = back.consonants.at("t");
  EXPECT_LT((a.w - b.w).norm(), 1e-4);
  EXPECT_LT((a.c - b.c).norm(), 1e-3);
  EXPECT_NEAR(a.k[2].sigma_r, b.k[2].sigma_r, 1e-6);
  EXPECT_NEAR(a.offset_s, b.offset_s, 1e-5);
  EXPECT_EQ(back.vowels.size(), co.vowels.size());
  EXPECT_FALSE(load_coartic("/nonexistent.yaml", &back).ok());
}

Coartic two_consonants() {
  Coartic co;
  co.vowels["a"] = {vowel("a"), 1};
  co.vowels["i"] = {vowel("i"), 1};
  co.vowels["_"] = {model::Params::Zero(), 1};
  ConsonantModel weak, strong;
  weak.w.setConstant(0.5), weak.c.setConstant(-5);
  strong.w.setConstant(1.0), strong.c.setConstant(5);
  co.consonants["l"] = weak, co.consonants["r"] = strong;
  return co;
}

TEST(Generate, VocalicThroughTargetsAndIncreasingWOrder) {
  Coartic co = two_consonants();
  // _ a (l r at the same instant) i _
  std::vector<Phone> ph = {{"_", "_", 0, 0.3, 0},        {"a", "a", 0.3, 0.5, 0.3},
                           {"l", "l", 0.5, 0.5001, 0.5}, {"R", "r", 0.5001, 0.6, 0.5},
                           {"i", "i", 0.6, 0.8, 0.6},    {"_", "_", 0.8, 1.1, 0.8}};
  Synthesis s;
  std::string why;
  ASSERT_TRUE(generate(co, ph, {0.4, 0.5, 0.7}, {}, &s, &why)) << why;
  EXPECT_LT((s.vocalic[0] - vowel("a")).norm(), 1e-9);  // vowel centre
  EXPECT_LT((s.vocalic[2] - vowel("i")).norm(), 1e-9);
  // Both consonants peak at 0.5 s; w = 1 is applied last, so its target wins exactly.
  for (int x = 0; x < model::kParams; ++x) EXPECT_NEAR(s.final[1][x], 5.0, 1e-9);
  // Unknown vowel: error naming it.
  ph[1].category = "y";
  EXPECT_FALSE(generate(co, ph, {0.4}, {}, &s, &why));
  EXPECT_NE(why.find("'y'"), std::string::npos);
}

}  // namespace
}  // namespace mother::speech
