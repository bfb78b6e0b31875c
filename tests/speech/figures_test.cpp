// The figures on stored data (tests/speech/data; data/model.yaml is the model of
// fixtures/corpus.truth.json with 5-mm beads): learn from the TRACKED 24 VCVs (`mother track` of
// fixtures/scenes/vcv.yaml rendered, vcv.track.csv), synthesise from text, compare aligned on
// phoneme events with the tracking of fixtures/apa-ipi-upu.mkv (apa.track.csv) and with the
// ground truth of a sentence not trained on (free.track.csv: model.fit() of the simulator's
// true points of fixtures/scenes/free.yaml rendered).
#include <gtest/gtest.h>

#include <cstdio>

#include "speech/evaluate.hpp"
#include "speech/track.hpp"

#ifndef MOTHER_SOURCE_DIR
#define MOTHER_SOURCE_DIR "."
#endif

namespace mother::speech {
namespace {

const std::string kData = std::string(MOTHER_SOURCE_DIR) + "/tests/speech/data/";

struct Learned {
  model::FaceModel model;
  Coartic co;
};

const Learned& learned() {
  static Learned* l = [] {
    auto* r = new Learned;
    EXPECT_TRUE(model::FaceModel::load(kData + "model.yaml", &r->model).ok());
    LabelledTrack lt;
    EXPECT_TRUE(load_track_csv(kData + "vcv.track.csv", &lt.track).ok());
    EXPECT_TRUE(load_speech_labels(kData + "vcv.labels.yaml", &lt.labels).ok());
    LearnReport rep;
    std::string why;
    EXPECT_TRUE(learn_coartic({lt}, {}, &r->co, &rep, &why)) << why;
    EXPECT_EQ(rep.tokens.size(), 24u);
    fill_vowels_from_model(r->model, &r->co);
    return r;
  }();
  return *l;
}

Comparison run(const std::string& text, const Track& ref, const model::Labels& labels) {
  const Learned& L = learned();
  Utterance u;
  base::Status s = synthesize(text, {}, &u);
  EXPECT_TRUE(s.ok()) << s.message;
  GenerateOptions go;
  go.aperture = lip_aperture_model(L.model);
  Comparison c;
  std::string why;
  EXPECT_TRUE(compare(L.model, L.co, u.phones, ref, labels, go, {}, &c, &why)) << why;
  for (int x = 0; x < model::kParams; ++x)
    std::printf("%-16s final rms %.3f corr %.3f | vocalic rms %.3f corr %.3f\n",
                model::parameter_names()[x].c_str(), c.final[x].rms, c.final[x].corr,
                c.vocalic[x].rms, c.vocalic[x].corr);
  return c;
}

TEST(Figures, ApaIpiUpuAgainstTheFixturesTracking) {
  Track ref;
  ASSERT_TRUE(load_track_csv(kData + "apa.track.csv", &ref).ok());
  model::Labels labels;
  ASSERT_TRUE(load_speech_labels(
                  std::string(MOTHER_SOURCE_DIR) + "/fixtures/apa-ipi-upu.labels.yaml", &labels)
                  .ok());
  const Comparison c = run("apa, ipi, oupou", ref, labels);
  EXPECT_EQ(c.matched, 9);
  // The consonant gestures add what the vowels alone miss: lip closing and raising.
  for (int x : {model::kLipClosing, model::kLipRaising}) {
    EXPECT_GT(c.final[x].corr, c.vocalic[x].corr + 0.15) << x;
    EXPECT_GT(c.final[x].corr, 0.7) << x;
  }
  EXPECT_LT(c.final[model::kLipRaising].rms, c.vocalic[model::kLipRaising].rms);
  EXPECT_GT(c.final[model::kJawOpening].corr, 0.75);
  EXPECT_GT(c.final[model::kLipProtrusion].corr, 0.75);
  ASSERT_EQ(c.closures.size(), 3u);
  for (const ClosureCheck& k : c.closures) {
    EXPECT_GE(k.fraction, 0.95) << k.t;
    EXPECT_GT(k.vocalic_aperture_mm, 4.0) << k.t;  // there was something to close
  }
}

TEST(Figures, FreeSentenceNotTrainedOn) {
  Track ref;
  ASSERT_TRUE(load_track_csv(kData + "free.track.csv", &ref).ok());
  model::Labels labels;
  ASSERT_TRUE(load_speech_labels(kData + "free.labels.yaml", &labels).ok());
  const Comparison c =
      run("Il a pou faire la tour, teu laque. Et la selle peur sa fille. Qui a pris lè clés.", ref,
          labels);
  EXPECT_GE(c.matched, 38);
  double rf = 0, rv = 0;
  for (int x = 0; x < model::kParams; ++x) {
    rf += c.final[x].rms, rv += c.vocalic[x].rms;
    EXPECT_GT(c.final[x].corr, c.vocalic[x].corr) << model::parameter_names()[x];
  }
  // Summed over the six parameters; learned from the oracle (model.fit() of the true points) the
  // ratio is 0.80, from the tracker 0.86: its pharyngeal and jaw_advance (0.3 % of the corpus
  // variance each) are biased against the truth's.
  EXPECT_LT(rf, 0.9 * rv);
  EXPECT_GT(c.final[model::kLipClosing].corr, 0.65);
  ASSERT_EQ(c.closures.size(), 3u);  // pou, peur, pris
  for (const ClosureCheck& k : c.closures) EXPECT_GE(k.fraction, 0.95) << k.t;
  ASSERT_EQ(c.labiodentals.size(), 2u);  // faire, fille
  for (const LabiodentalCheck& k : c.labiodentals) EXPECT_GT(k.raise_mm, 2.0) << k.t;
}

TEST(Figures, ClosureHeldOnTheFrameGrid) {
  // At 25 fps every [p] has a frame with the lips (nearly) touching, not only the exact t*.
  const Learned& L = learned();
  Utterance u;
  ASSERT_TRUE(synthesize("papa a pu partir", {}, &u).ok());
  GenerateOptions go;
  go.aperture = lip_aperture_model(L.model);
  Synthesis s;
  std::string why;
  ASSERT_TRUE(generate(L.co, u.phones, frame_times(u.duration_s(), 25), go, &s, &why)) << why;
  int closures = 0;
  for (const PlacedConsonant& pc : s.consonants) {
    if (pc.category != "p") continue;
    ++closures;
    double best = 1e9;
    for (size_t i = 0; i < s.t.size(); ++i)
      if (std::fabs(s.t[i] - pc.t_peak) <= 0.021)
        best = std::min(best, lip_aperture_model(L.model).at(s.final[i]));
    EXPECT_LT(best, 0.5) << pc.t_peak;
  }
  EXPECT_EQ(closures, 4);
}

}  // namespace
}  // namespace mother::speech
