#include "sim/phonetics.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace mother::sim {
namespace {

constexpr int kArt = 11;  // Articulators::names().size()
using Vec = std::array<float, kArt>;
// Field order: jaw_rotation_deg, jaw_forward_mm, lip_protrusion_mm, lip_spread, lip_closure,
// lower_lip_raise_mm, upper_lip_raise_mm, larynx_mm, asymmetry, cheek_puff, blink.
constexpr float kLow = 0.02f;  // dominance of an articulator the phoneme leaves unspecified

struct Phone {
  const char* name;
  bool vowel;
  Vec target;
  Vec alpha;    // dominance magnitude per articulator
  float theta;  // dominance rate (1/s): larger = narrower gesture
};

constexpr Vec kAllOne = {1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1};
// Consonants: only what they specify dominates; jaw mostly coarticulated (low alpha).
constexpr Vec cons(float jaw, float prot, float spread, float closure, float llr, float ulr,
                   float larynx, float puff) {
  return {jaw, kLow, prot, spread, closure, llr, ulr, larynx, kLow, puff, kLow};
}

// Targets: phonetically plausible French values for this virtual speaker.
const Phone kPhones[] = {
    //        jaw  fwd  prot spread clos llr  ulr  lar  asym puff blink
    {"_", false, {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0}, kAllOne, 15.f},
    {"a", true, {14, 0.8f, 0, 0.25f, 0, 0, 0.5f, -1.5f, 0, 0, 0}, kAllOne, 18.f},
    {"E", true, {9, 0.3f, 0, 0.5f, 0, 0, 0.3f, 0.5f, 0.05f, 0, 0}, kAllOne, 18.f},
    {"e", true, {6, 0, 0, 0.75f, 0, 0, 0.3f, 1.f, 0.1f, 0, 0}, kAllOne, 18.f},
    {"i", true, {4, 0, 0, 1.f, 0, 0, 0.5f, 1.5f, 0.15f, 0, 0}, kAllOne, 18.f},
    {"W", true, {8, 0, 5, -0.5f, 0, 0, 0, -0.5f, 0, 0, 0}, kAllOne, 18.f},
    {"Y", true, {5, 0, 6.5f, -0.75f, 0, 0, 0, 0, 0, 0, 0}, kAllOne, 18.f},
    {"y", true, {3.5f, 0, 8, -1.f, 0, 0, 0, 0.5f, 0, 0, 0}, kAllOne, 18.f},
    {"O", true, {10, 0.3f, 5, -0.5f, 0, 0, 0, -2.f, 0, 0, 0}, kAllOne, 18.f},
    {"o", true, {6, 0, 7, -0.8f, 0, 0, 0, -2.5f, 0, 0, 0}, kAllOne, 18.f},
    {"u", true, {3.5f, 0, 9, -1.f, 0, 0, 0, -3.f, 0, 0, 0}, kAllOne, 18.f},
    // [p]: the lips close whatever the context (high dominance, narrow); the cheeks puff a bit
    // with the intra-oral pressure.
    {"p",
     false,
     {3, 0, 0, 0, 1, 0, 0, 0, 0, 0.25f, 0},
     cons(0.4f, kLow, kLow, 8, 1, 1, kLow, 2),
     40.f},
    {"t",
     false,
     {3, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0},
     cons(0.8f, kLow, kLow, 0.5f, 1, 1, kLow, 1),
     20.f},
    {"k",
     false,
     {5, 0, 0, 0, 0, 0, 0, 0.5f, 0, 0, 0},
     cons(0.4f, kLow, kLow, 0.5f, 1, 1, 0.5f, 1),
     20.f},
    // [f]: the lower lip rises to the upper incisors; lips must not close (not a [p]).
    {"f",
     false,
     {3, 0, 0, 0, 0, 6, 1.5f, 0, 0, 0, 0},
     cons(0.8f, kLow, kLow, 2, 6, 3, kLow, 1),
     30.f},
    {"s",
     false,
     {1.5f, 0, 0, 0.3f, 0, 0, 0, 0.5f, 0, 0, 0},
     cons(3, kLow, 0.4f, 0.5f, 1, 1, kLow, 1),
     25.f},
    {"S",
     false,
     {3, 0, 7, -0.5f, 0, 0, 0.5f, 0, 0, 0, 0},
     cons(2, 4, 1, 0.5f, 1, 1, kLow, 1),
     25.f},
    {"r",
     false,
     {5, 0, 0, 0, 0, 0, 0, -1.5f, 0, 0, 0},
     cons(0.3f, kLow, kLow, 0.5f, 1, 1, 2, 1),
     20.f},
    {"l",
     false,
     {5, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0},
     cons(0.3f, kLow, kLow, 0.5f, 1, 1, kLow, 1),
     20.f},
};

const Phone* find(const std::string& p) {
  for (const Phone& ph : kPhones)
    if (p == ph.name) return &ph;
  return nullptr;
}

Articulators from_vec(const Vec& v) {
  Articulators a;
  a.jaw_rotation_deg = v[0];
  a.jaw_forward_mm = v[1];
  a.lip_protrusion_mm = v[2];
  a.lip_spread = v[3];
  a.lip_closure = v[4];
  a.lower_lip_raise_mm = v[5];
  a.upper_lip_raise_mm = v[6];
  a.larynx_mm = v[7];
  a.asymmetry = v[8];
  a.cheek_puff = v[9];
  a.blink = v[10];
  return a;
}

float smoothstep(float a, float b, float x) {
  float t = std::clamp((x - a) / (b - a), 0.f, 1.f);
  return t * t * (3 - 2 * t);
}

}  // namespace

const std::vector<std::string>& known_phonemes() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const Phone& p : kPhones) n.push_back(p.name);
    return n;
  }();
  return names;
}

bool is_vowel(const std::string& phoneme) {
  const Phone* p = find(phoneme);
  return p && p->vowel;
}

Articulators phoneme_target(const std::string& phoneme) {
  const Phone* p = find(phoneme);
  if (!p) throw std::invalid_argument("unknown phoneme '" + phoneme + "'");
  return from_vec(p->target);
}

bool parse_utterance(const std::string& text, double tempo, std::vector<PhoneSegment>* out,
                     std::string* why) {
  auto bad = [why](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(tempo > 0) || !std::isfinite(tempo)) return bad("tempo must be a positive number");
  std::vector<PhoneSegment> segs;
  double t = 0;
  for (size_t i = 0; i < text.size(); ++i) {
    const char ch = text[i];
    if (ch == ' ') continue;
    const std::string p(1, ch);
    const Phone* ph = find(p);
    if (!ph)
      return bad("unknown phoneme '" + p + "' at position " + std::to_string(i) + " in \"" + text +
                 "\" (known: a E e i W Y y O o u p t k f s S r l _)");
    const double d = tempo * (p == "_" ? 0.30 : ph->vowel ? 0.16 : 0.10);
    segs.push_back({p, t, t + d});
    t += d;
  }
  if (segs.empty()) return bad("empty utterance \"" + text + "\"");
  *out = std::move(segs);
  return true;
}

std::vector<PhoneSegment> parse_utterance(const std::string& text, double tempo) {
  std::vector<PhoneSegment> segs;
  std::string why;
  if (!parse_utterance(text, tempo, &segs, &why)) throw std::invalid_argument(why);
  return segs;
}

Trajectory::Trajectory(std::vector<PhoneSegment> segments) : segments_(std::move(segments)) {
  for (const auto& s : segments_)
    if (!find(s.phoneme)) throw std::invalid_argument("unknown phoneme '" + s.phoneme + "'");
}

double Trajectory::duration_s() const { return segments_.empty() ? 0 : segments_.back().end_s; }

std::string Trajectory::phoneme_at(double t) const {
  for (size_t i = 0; i < segments_.size(); ++i) {
    const auto& s = segments_[i];
    if (t >= s.start_s && (t < s.end_s || (i + 1 == segments_.size() && t <= s.end_s)))
      return s.phoneme;
  }
  return "";
}

Articulators Trajectory::at(double t_s) const {
  if (segments_.empty()) return Articulators{};
  const double t = std::clamp(t_s, segments_.front().start_s, segments_.back().end_s);
  Vec num{}, den{};
  for (const auto& s : segments_) {
    const Phone& ph = *find(s.phoneme);
    const double tau = t - 0.5 * (s.start_s + s.end_s);
    // Cohen & Massaro (1993): D = alpha exp(-theta |tau|^c), c = 1; the carry-over side decays
    // a little slower than the anticipatory one.
    const double theta = tau < 0 ? ph.theta : 0.8 * ph.theta;
    const float e = float(std::exp(-theta * std::fabs(tau)));
    if (e < 1e-7f) continue;
    for (int j = 0; j < kArt; ++j) {
      const float d = ph.alpha[j] * e;
      num[j] += d * ph.target[j];
      den[j] += d;
    }
  }
  Vec v{};
  for (int j = 0; j < kArt; ++j) v[j] = den[j] > 0 ? num[j] / den[j] : 0.f;
  // Hard constraint: full lip closure in the middle half of every [p], the jaw closing enough
  // for the lips to meet (ramped in and out over the first and last quarters: continuous).
  for (const auto& s : segments_) {
    if (s.phoneme != "p" || t < s.start_s || t > s.end_s) continue;
    const float f = float((t - s.start_s) / (s.end_s - s.start_s));
    const float r = smoothstep(0.f, 0.25f, f) * (1.f - smoothstep(0.75f, 1.f, f));
    v[4] = std::max(v[4], r);
    v[0] -= r * std::max(0.f, v[0] - 6.f);
  }
  return from_vec(v);
}

}  // namespace mother::sim
