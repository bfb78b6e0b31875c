// speech/generate.hpp — articulatory trajectories from categorised phones (paper §5.2):
// first the carrying vocalic trajectory v(x,t) through every vowel target of the sentence (and
// the prephonatory posture at pauses), then each consonant's Öhman contribution cumulated into
// it, consonants ordered by increasing w_c(x) for each parameter x:
//   p ← p + k_c(t − t*_c) · w_c(x) · (c(x) − p)
//
//   speech::Utterance u;  speech::synthesize("apa", {}, &u);
//   speech::Synthesis s;  std::string why;
//   if (!speech::generate(coartic, u.phones, speech::frame_times(u.duration_s(), 25), {}, &s,
//                         &why)) die(why);
//   s.final[i], s.vocalic[i]: parameters at s.t[i]
//
// v(x,t): knots at vowel centres (target = the vowel's), and for a pause at its start + h and
// end − h (h = min(0.15 s, duration/3), target = '_'), joined by vocalic_blend() (raised cosine,
// the interpolant learning used); constant before the first and after the last knot.
// t*_c = the phone's landmark (closure centre for stops, onset otherwise) + offset_s.
// Bilabial closure (options.full_bilabial_closure): for [p] (and [b] [m], mapped to it) the
// lip-closing factor is 1, [p] is applied last for that parameter, lip closing is computed after
// every other parameter, and its target is solved from the model so that the inner lips touch at
// t* (options.aperture), held ± bilabial_hold_s; speech/evaluate.hpp checks the result. Pitfalls: a
// consonant with no learned model (not in coartic.yaml) is skipped with a warning; a vowel with no
// target is an error (fill_vowels_from_model() first).
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <string>
#include <vector>

#include "speech/coartic.hpp"
#include "speech/frontend.hpp"

namespace mother::speech {

// Lip aperture z(L17) − z(L22) (inner-lip midpoints, mm) as the exact linear function of the
// parameters it is (the model's points are linear in them): a0 + g · p.
struct LinearAperture {
  bool valid = false;
  double a0 = 0;
  model::Params g = model::Params::Zero();
  double at(const model::Params& p) const { return a0 + g.dot(p); }
};
LinearAperture lip_aperture_model(const model::FaceModel& m);

struct GenerateOptions {
  bool full_bilabial_closure = true;  // w = 1 for [p]'s lip closing, applied last
  double pause_hold_s = 0.15;         // pause knots this far inside the pause, (0, 1] s
  // When valid (lip_aperture_model(model)), [p]'s lip-closing target is solved at each t* so
  // that the aperture, given the other parameters there, is closure_aperture_mm: the closure is
  // reached whatever the jaw does. Invalid: the learned c is used (no geometric guarantee).
  LinearAperture aperture;
  double closure_aperture_mm = 0;  // aperture at [p]'s maximum, mm (≤ 0 presses the lips)
  double bilabial_hold_s = 0.02;   // [p]'s closure held ± this around t* (half a 25-fps
                                   // frame: every sampling shows a closed frame), [0, 0.1] s
  bool check(std::string* why) const;
};

struct PlacedConsonant {
  std::string category;
  double t_peak = 0;  // s, maximal realisation
};

struct Synthesis {
  std::vector<double> t;               // s
  std::vector<model::Params> vocalic;  // v(x,t)
  std::vector<model::Params> final;    // p(x,t)
  std::vector<PlacedConsonant> consonants;
  std::vector<std::string> warnings;
};

// 0, 1/fps, … up to duration (inclusive of the last frame start < duration).
std::vector<double> frame_times(double duration_s, double fps);

bool generate(const Coartic& co, const std::vector<Phone>& phones, const std::vector<double>& t,
              const GenerateOptions& options, Synthesis* out, std::string* why);

}  // namespace mother::speech
