// sim/phonetics.hpp — what the virtual speaker says: phoneme targets and trajectories.
//
// Phonemes use espeak-ng's French mnemonics, the notation of the whole project:
//   vowels     a E e i W Y y O o u     (= [a ɛ e i œ ø y ɔ o u])
//   consonants p t k f s S r l         (S = [ʃ])
//   rest       _                        (prephonatory posture / pause)
//
//   auto segs = sim::parse_utterance("_ apa ipi upu _");   // default durations
//   sim::Trajectory traj(segs);                              // Cohen–Massaro dominance blending
//   sim::Articulators a = traj.at(0.52);                     // seconds from the start
//
// The trajectory model is Cohen & Massaro's (1993) dominance blending, *not* Öhman's model that
// speech/ will learn; [p] reaches full lip closure (a hard constraint on top of the blending).
//
// Pitfalls: the mnemonics are espeak-ng's, not IPA (S is [ʃ], W is [œ]); a space between words
// inserts no pause (write "_"); phoneme_target throws on unknown phonemes, so validate text with
// parse_utterance first.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <string>
#include <vector>

#include "sim/speaker.hpp"

namespace mother::sim {

struct PhoneSegment {
  std::string phoneme;  // one mnemonic from the table above
  double start_s = 0;   // seconds from the start of the utterance
  double end_s = 0;
};

// All phonemes the speaker knows (10 vowels, 8 consonants, "_").
const std::vector<std::string>& known_phonemes();
bool is_vowel(const std::string& phoneme);
// The articulatory target of a phoneme; throws std::invalid_argument for unknown ones (a bug:
// inputs are validated by parse_utterance / the scene parser).
Articulators phoneme_target(const std::string& phoneme);

// "apa ipi" or "_ a p a _": one character per phoneme, spaces separate words (a short pause is
// not inserted; write "_" for one). Durations: vowels 0.16 s, consonants 0.10 s, "_" 0.30 s,
// times `tempo`. Returns false and sets *why for unknown characters.
bool parse_utterance(const std::string& text, double tempo, std::vector<PhoneSegment>* out,
                     std::string* why);
// Convenience for literals known to be valid (tests, built-in scenes): throws
// std::invalid_argument with the same message instead of returning false.
std::vector<PhoneSegment> parse_utterance(const std::string& text, double tempo = 1.0);

class Trajectory {
 public:
  explicit Trajectory(std::vector<PhoneSegment> segments);
  Articulators at(double t_s) const;
  // The phoneme whose segment contains t (or "" outside the utterance).
  std::string phoneme_at(double t_s) const;
  double duration_s() const;
  const std::vector<PhoneSegment>& segments() const { return segments_; }

 private:
  std::vector<PhoneSegment> segments_;
};

}  // namespace mother::sim
