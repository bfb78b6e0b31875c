// speech/coartic.hpp — Öhman's (1967) coarticulation model per articulatory parameter, learned
// from tracked VCV sequences (paper §5.1), and its file coartic.yaml.
//
//   p(x,t) = v(x,t) + k_c(t) · w_c(x) · [c(x) − v(x,t)]
// v: the pure vocalic gesture (here: the vocalic interpolant between the two vowel centres,
// vocalic_blend()), c(x): the consonant's target, w_c(x) ∈ [0,1]: the coarticulation factor
// (1 = the consonant reaches c whatever the vowel), k_c(t): its emergence (1 at its maximum).
//
//   std::vector<speech::LabelledTrack> in = {{track, labels, "vcv"}};
//   speech::Coartic co;  speech::LearnReport rep;  std::string why;
//   if (!speech::learn_coartic(in, {}, &co, &rep, &why)) die(why);
//   speech::save_coartic("coartic.yaml", co);
//
// Learning, per VCV token (labels: segments V C V with the same vowel, C one of p t k f s S r l):
//  1. v(x,t) = vocalic_blend() of the tracked values at the two vowel centres;
//  2. the consonant's maximal realisation t* is detected automatically: the frame between the
//     vowel centres where the deviation Σ_x (p − v)² (parameters in corpus SDs) is largest;
//  3. with k = 1 at t*, p* = (1 − w) v* + w c: regressing p* on v* over the symmetric contexts
//     [a_a] [i_i] [u_u] gives slope 1 − w and intercept w c (w clamped to [min_w, 1]; when the
//     vowels barely differ on x, w = 1 and c = mean p*);
//  4. k(τ) = (p − v) / (w (c − v)) around t*; the mean over contexts is the least-squares
//     k(τ) = Σ d n / Σ d² (n = p − v, d = w (c − v)), which ignores tokens where c ≈ v;
//  5. stylisation (the "parametric function"): an asymmetric generalised Gaussian,
//        k(τ) = exp(−(|τ| / σ)^α),  σ = σ_a for τ < 0 (anticipation), σ_r for τ ≥ 0 (carry-over),
//     fitted (weighted by Σ d²) per consonant and parameter by exhaustive search
//     (σ ∈ [10, 400] ms, α ∈ {1, 1.5, 2, 3, 4}); k(0) = 1 by construction.
//  6. timing: t* relative to the consonant's landmark — the centre of the closure for stops
//     p t k (the labelled closure segment; in synthesis the silence before espeak's burst
//     event), the onset (segment start = espeak's event) for the others — averaged: offset_s;
//     generation places the consonant's maximum at landmark + offset_s.
// Vowel targets: the mean tracked parameters at the central frames of every segment of that
// vowel (and of '_', the prephonatory posture) in the tracks.
//
// coartic.yaml: {format: mother-coartic-1, parameter_names [6], stylisation, vowels:
// {name: {params [6], count}}, consonants: {name: {c [6], w [6], sigma_a_s [6], sigma_r_s [6],
// alpha [6], offset_s, landmark: closure_centre|onset, tokens [context...], fit_rms [6], k_rms
// [6]}}}. Pitfalls: w and c are only as good as the vowel contrast: a parameter the three vowels do
// not move cannot separate w from c (w = 1 then). Tokens need every frame between the vowel centres
// tracked (lost frames drop the token, with a note in the report).
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <array>
#include <map>
#include <string>
#include <vector>

#include "base/status.hpp"
#include "model/face_model.hpp"
#include "speech/track.hpp"

namespace mother::speech {

// The 8 consonant categories and 10 vowels of the training set (espeak-ng mnemonics).
const std::vector<std::string>& consonant_categories();  // p t k f s S r l
const std::vector<std::string>& vowel_categories();      // a E e i W Y y O o u
bool is_stop(const std::string& consonant);              // p t k: landmark = closure centre

// The vocalic interpolant between two targets: raised-cosine ease, u ∈ [0,1] → [0,1].
double vocalic_blend(double u);

struct Emergence {
  double sigma_a = 0.1, sigma_r = 0.1;  // s, anticipation (τ < 0) and carry-over widths
  double alpha = 2;                     // shape exponent
  double at(double tau_s) const;        // k(τ), 1 at τ = 0, → 0 far away
};

struct ConsonantModel {
  model::Params c = model::Params::Zero();  // target (corpus SDs)
  model::Params w = model::Params::Zero();  // coarticulation factor per parameter, [0, 1]
  std::array<Emergence, model::kParams> k;
  double offset_s = 0;                            // t* − landmark time
  std::vector<std::string> tokens;                // the VCVs it was learned from ("apa", ...)
  model::Params fit_rms = model::Params::Zero();  // RMS of p* − ((1−w)v* + wc) over tokens
  model::Params k_rms = model::Params::Zero();    // RMS of mean k(τ) − stylised k(τ)
};

struct VowelTarget {
  model::Params params = model::Params::Zero();
  int count = 0;  // segments averaged (0: filled from the model's postures)
};

struct Coartic {
  std::map<std::string, VowelTarget> vowels;  // the 10 vowels and "_" (prephonatory)
  std::map<std::string, ConsonantModel> consonants;
};

struct LabelledTrack {
  Track track;
  model::Labels labels;
  std::string name;  // for messages (file name)
};

struct LearnOptions {
  double window_s = 0.4;  // k(τ) is computed for |τ| ≤ window (and inside the vowel centres)
  double min_contrast = 0.05;  // SD: below this spread of v* over the contexts, w := 1
  // Floor of w, (0, 1]: a deviation that grows with the vowel's value (regression slope > 1)
  // is kept as a near-constant offset (small w, distant c: w·(c − v) ≈ constant) instead of
  // being dropped, as w = 0 would.
  double min_w = 0.05;
  bool check(std::string* why) const;
};

// One VCV token as learned (for plots and reports).
struct Token {
  std::string consonant, vowel, source;
  int first = 0, last = 0, peak = 0;  // vowel centre frames and the detected maximum t*
  double fps = 25;
  std::vector<model::Params> p, v;  // frames first..last
  double landmark_s = 0;            // closure centre / onset time (s, same clock as frame / fps)
};

struct LearnReport {
  std::vector<Token> tokens;
  std::vector<std::string> notes;  // skipped tokens and why
};

bool learn_coartic(const std::vector<LabelledTrack>& input, const LearnOptions& options,
                   Coartic* out, LearnReport* report, std::string* why);

// The mean k(τ) of a consonant for parameter x over its tokens, on the frame grid
// τ = (f − peak) / fps; weight[i] = Σ d² (0 where no token informs it).
void mean_emergence(const std::vector<Token>& tokens, const ConsonantModel& cm, int x,
                    std::vector<double>* tau_s, std::vector<double>* k,
                    std::vector<double>* weight);
// k(τ) of one token for parameter x (NaN where |w (c − v)| is too small to divide by).
std::vector<double> token_emergence(const Token& t, const ConsonantModel& cm, int x);

// Fills vowels the tracks did not contain from the model's postures of the same name.
void fill_vowels_from_model(const model::FaceModel& m, Coartic* co);

base::Status save_coartic(const std::string& path, const Coartic& co);
// Refuses (kBadInput, "FILE: 'consonants.p.w[2]' must be in [0, 1]"): a wrong format, a
// missing or empty consonant map, a vector that is not 6 numbers, ±inf/nan (nan is allowed in
// fit_rms / k_rms only), sigma/alpha ≤ 0, w outside [0, 1], |offset_s| > 10 s, count < 0.
base::Status load_coartic(const std::string& path, Coartic* co);

}  // namespace mother::speech
