// Tests of the phoneme targets and Cohen–Massaro trajectories (sim/phonetics.hpp).
#include "sim/phonetics.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace mother::sim {
namespace {

TEST(PhoneticsTest, KnownPhonemes) {
  EXPECT_EQ(known_phonemes().size(), 19u);
  int vowels = 0;
  for (const auto& p : known_phonemes()) vowels += is_vowel(p);
  EXPECT_EQ(vowels, 10);
  EXPECT_TRUE(is_vowel("a"));
  EXPECT_FALSE(is_vowel("p"));
  EXPECT_FALSE(is_vowel("_"));
  EXPECT_FALSE(is_vowel("x"));
  EXPECT_THROW(phoneme_target("x"), std::invalid_argument);
}

TEST(PhoneticsTest, TargetsArePhoneticallySensible) {
  const Articulators a = phoneme_target("a"), i = phoneme_target("i"), u = phoneme_target("u"),
                     y = phoneme_target("y"), o = phoneme_target("o"), O = phoneme_target("O"),
                     e = phoneme_target("e"), E = phoneme_target("E"), W = phoneme_target("W"),
                     Y = phoneme_target("Y"), rest = phoneme_target("_");
  EXPECT_GE(a.jaw_rotation_deg, 14.f);
  EXPECT_LE(a.jaw_rotation_deg, 18.f);
  EXPECT_NEAR(i.jaw_rotation_deg, 4.f, 1.5f);
  EXPECT_GT(i.lip_spread, 0.8f);
  EXPECT_GT(e.lip_spread, 0.3f);
  EXPECT_GT(E.lip_spread, 0.2f);
  EXPECT_GT(E.jaw_rotation_deg, e.jaw_rotation_deg);
  for (const Articulators& r : {u, y, o, O, W, Y}) {
    EXPECT_LT(r.lip_spread, -0.3f);
    EXPECT_GT(r.lip_protrusion_mm, 3.f);
  }
  EXPECT_GT(u.lip_protrusion_mm, o.lip_protrusion_mm);
  EXPECT_GT(O.jaw_rotation_deg, o.jaw_rotation_deg);
  EXPECT_FLOAT_EQ(phoneme_target("p").lip_closure, 1.f);
  EXPECT_GT(phoneme_target("f").lower_lip_raise_mm, 4.f);
  EXPECT_LT(phoneme_target("s").jaw_rotation_deg, 3.f);
  EXPECT_GT(phoneme_target("S").lip_protrusion_mm, 4.f);
  EXPECT_EQ(rest.values(), Articulators{}.values());
}

TEST(PhoneticsTest, ParseUtterance) {
  std::vector<PhoneSegment> s;
  std::string why;
  ASSERT_TRUE(parse_utterance("_ apa ipi", 1.0, &s, &why)) << why;
  ASSERT_EQ(s.size(), 7u);
  EXPECT_EQ(s[0].phoneme, "_");
  EXPECT_DOUBLE_EQ(s[0].end_s, 0.30);
  EXPECT_EQ(s[1].phoneme, "a");
  EXPECT_NEAR(s[1].end_s - s[1].start_s, 0.16, 1e-12);
  EXPECT_NEAR(s[2].end_s - s[2].start_s, 0.10, 1e-12);
  for (size_t k = 1; k < s.size(); ++k) EXPECT_DOUBLE_EQ(s[k].start_s, s[k - 1].end_s);
  ASSERT_TRUE(parse_utterance("apa", 2.0, &s, &why));
  EXPECT_NEAR(s.back().end_s, 2.0 * (0.16 + 0.10 + 0.16), 1e-12);

  EXPECT_FALSE(parse_utterance("apxa", 1.0, &s, &why));
  EXPECT_NE(why.find("'x'"), std::string::npos) << why;
  EXPECT_FALSE(parse_utterance("a\xc9\x9b", 1.0, &s, &why));  // IPA, not mnemonics
  EXPECT_FALSE(parse_utterance("   ", 1.0, &s, &why));
  EXPECT_FALSE(parse_utterance("apa", 0.0, &s, &why));
  EXPECT_THROW(parse_utterance("a?a"), std::invalid_argument);
  EXPECT_EQ(parse_utterance("ipi").size(), 3u);
}

TEST(PhoneticsTest, TrajectoryPassesNearVowelTargetsAndClosesForP) {
  const Trajectory traj(parse_utterance("_ apa ipi upu _"));
  EXPECT_NEAR(traj.duration_s(), 0.6 + 6 * 0.16 + 3 * 0.10, 1e-9);
  int vowels = 0, stops = 0;
  for (const auto& seg : traj.segments()) {
    const double mid = 0.5 * (seg.start_s + seg.end_s);
    const Articulators a = traj.at(mid), t = phoneme_target(seg.phoneme);
    EXPECT_EQ(traj.phoneme_at(mid), seg.phoneme);
    if (is_vowel(seg.phoneme)) {
      ++vowels;
      EXPECT_NEAR(a.jaw_rotation_deg, t.jaw_rotation_deg, 2.5f) << seg.phoneme << " @" << mid;
      EXPECT_NEAR(a.lip_spread, t.lip_spread, 0.2f) << seg.phoneme;
      EXPECT_NEAR(a.lip_protrusion_mm, t.lip_protrusion_mm, 1.5f) << seg.phoneme;
      EXPECT_LT(a.lip_closure, 0.15f) << seg.phoneme;
    }
    if (seg.phoneme == "p") {
      ++stops;
      // Full closure through the middle half of the segment.
      for (double f = 0.25; f <= 0.75; f += 0.05) {
        const Articulators b = traj.at(seg.start_s + f * (seg.end_s - seg.start_s));
        EXPECT_FLOAT_EQ(b.lip_closure, 1.f);
        EXPECT_LE(b.jaw_rotation_deg, 6.f + 1e-4f);
      }
    }
  }
  EXPECT_EQ(vowels, 6);
  EXPECT_EQ(stops, 3);
  // Coarticulation: [u]'s rounding is anticipated during the [p] of [upu]; [i]'s spreading
  // carries into [ipi]'s [p].
  const auto& segs = traj.segments();
  EXPECT_LT(traj.at(0.5 * (segs[9].start_s + segs[9].end_s)).lip_spread, -0.5f);  // [p] of upu
  EXPECT_GT(traj.at(0.5 * (segs[5].start_s + segs[5].end_s)).lip_spread, 0.5f);   // [p] of ipi
}

TEST(PhoneticsTest, TrajectoryIsContinuous) {
  const Trajectory traj(parse_utterance("_ apa ipi upu fasa SolE kYrW _"));
  const double dt = 0.0005;
  const std::vector<float> max_rate = {400, 100, 250, 50, 100, 300, 100, 150, 20, 40, 40};  // /s
  std::vector<float> prev = traj.at(0).values();
  for (double t = dt; t <= traj.duration_s(); t += dt) {
    const std::vector<float> v = traj.at(t).values();
    for (size_t j = 0; j < v.size(); ++j) {
      ASSERT_TRUE(std::isfinite(v[j]));
      ASSERT_LT(std::fabs(v[j] - prev[j]) / dt, max_rate[j])
          << Articulators::names()[j] << " at t=" << t;
    }
    prev = v;
  }
  EXPECT_EQ(traj.phoneme_at(-1), "");
  EXPECT_EQ(traj.phoneme_at(traj.duration_s() + 1), "");
  EXPECT_EQ(traj.phoneme_at(traj.duration_s()), "_");
}

TEST(PhoneticsTest, SpeakerLipsMeetDuringEachP) {
  SpeakerOptions o;
  o.texture_size = 256;
  const Speaker speaker(o);
  const Trajectory traj(parse_utterance("_ apa ipi upu _"));
  Mesh m;
  PointArray p;
  for (const auto& seg : traj.segments()) {
    const double mid = 0.5 * (seg.start_s + seg.end_s);
    speaker.pose(traj.at(mid), &m, &p);
    const float aperture = (p[32 + 16] - p[32 + 21]).norm();  // L17 - L22
    if (seg.phoneme == "p") {
      EXPECT_LT(aperture, 0.2f) << mid;
    }
    if (seg.phoneme == "a") {
      EXPECT_GT(aperture, 10.f) << mid;
    }
  }
}

TEST(PhoneticsTest, FricativeFIsNotABilabialClosure) {
  const Trajectory traj(parse_utterance("afa"));
  const auto& f = traj.segments()[1];
  const Articulators a = traj.at(0.5 * (f.start_s + f.end_s));
  EXPECT_GT(a.lower_lip_raise_mm, 4.f);
  EXPECT_LT(a.lip_closure, 0.2f);
}

}  // namespace
}  // namespace mother::sim
