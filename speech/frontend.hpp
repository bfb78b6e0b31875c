// speech/frontend.hpp — the text front end: espeak-ng (libespeak-ng, synchronous mode) gives the
// audio samples and the phoneme events; each event's phoneme is mapped to one of the training
// set's categories (10 vowels, 8 consonants, '_' pause) by a fixed, documented table.
//
//   speech::FrontEndOptions opt;                 // voice "fr"
//   speech::Utterance u;
//   base::Status s = speech::synthesize("apa ipi oupou", opt, &u);
//   for (const speech::Phone& p : u.phones) ...  // p.category: "a", "p", "_", ...
//   s = speech::write_wav("say.wav", u.samples, u.sample_rate);
//
// Category table (espeak-ng French mnemonics → category; stress ' , and length : are dropped):
//   oral vowels  a A→a  E→E  e→e  i→i  W→W  Y→Y  y→y  O→O  o→o  u→u  @ @- (schwa)→W
//   nasal vowels A~→a  E~→E  O~→o  W~→W           (the oral vowel of nearest lip/jaw posture)
//   semivowels   j→i  w→u  H (ɥ)→y
//   consonants   p b m→p   t d n→t   k g N n^ (ŋ ɲ)→k   f v→f   s z→s   S Z→S   r R x h→r   l→l
//   pauses       _ _: _! _| ; (any '_…' or ';')→'_' when ≥ min_pause_s, else dropped
// Anything else is dropped with a warning (its time goes to the preceding phone).
// Timing: a phone lasts from its event to the next one. espeak-ng fires a stop's event at the
// burst (the closure lies in the preceding interval): for p t k the landmark is the centre of the
// silence before the burst (5-ms RMS below 10 % of the utterance's 90th percentile, searched
// back up to 200 ms; 30 ms before the burst when no silence is found); generation places a
// consonant's maximum at landmark + the learned offset, see speech/coartic.hpp.
// The utterance is framed by lead_s / tail_s of silence (the prephonatory posture): samples are
// padded with zeros and every time is shifted by lead_s.
//
// Errors (base::Status, kBadInput): empty text, an unknown voice, text espeak switches to
// another language for (non-French words or script), text that yields no speech phoneme.
// Pitfalls: espeak-ng is a process-wide singleton; synthesize() serialises calls with a mutex.
// Orthography: intervocalic "s" is [z] ("asa" → az'a; write "assa"), "u" is [y] ("ou" is [u]).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "base/status.hpp"

namespace mother::speech {

struct Phone {
  std::string espeak;    // the event's mnemonic ("A~", "p", "_:")
  std::string category;  // "a" … "l", or "_"
  double start_s = 0, end_s = 0;
  // Where the consonant's gesture is anchored: its event (onset) for continuants; for stops the
  // centre of the acoustic closure (the silence before the burst event), found in the audio.
  double landmark_s = 0;
};

struct Utterance {
  int sample_rate = 22050;
  std::vector<int16_t> samples;  // mono
  std::vector<Phone> phones;     // categorised, contiguous, starting with the lead pause
  std::vector<std::string> warnings;
  double duration_s() const { return double(samples.size()) / sample_rate; }
};

struct FrontEndOptions {
  std::string voice = "fr";    // espeak-ng voice name
  int rate_wpm = 150;          // speaking rate, words per minute, 80..450 (espeak default 175)
  double lead_s = 0.4;         // silence (prephonatory posture) before the speech, 0..5 s
  double tail_s = 0.4;         // and after it
  double min_pause_s = 0.08;   // shorter pauses (word junctures) are dropped, 0..1 s
  bool allow_foreign = false;  // accept language switches instead of refusing the text
  bool check(std::string* why) const;
};

// Maps one espeak-ng mnemonic to its category ("" when unknown; "_" for pauses).
std::string phone_category(const std::string& espeak_name);

// progress(fraction of the text consumed), called from the synthesis loop (may be null).
base::Status synthesize(const std::string& text, const FrontEndOptions& options, Utterance* out,
                           const std::function<void(double)>& progress = nullptr);

base::Status write_wav(const std::string& path, const std::vector<int16_t>& samples,
                          int sample_rate);

}  // namespace mother::speech
