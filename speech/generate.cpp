#include "speech/generate.hpp"

#include <algorithm>
#include <cmath>

namespace mother::speech {

bool GenerateOptions::check(std::string* why) const {
  if (!(pause_hold_s > 0 && pause_hold_s <= 1))
    return *why = "pause_hold_s must be in (0, 1]", false;
  if (!(bilabial_hold_s >= 0 && bilabial_hold_s <= 0.1))
    return *why = "bilabial_hold_s must be in [0, 0.1] s", false;
  return true;
}

std::vector<double> frame_times(double duration_s, double fps) {
  std::vector<double> t;
  for (int i = 0; i / fps < duration_s; ++i) t.push_back(i / fps);
  return t;
}

LinearAperture lip_aperture_model(const model::FaceModel& m) {
  constexpr int kL17 = model::kFirstLip + 16, kL22 = model::kFirstLip + 21;
  LinearAperture a;
  a.valid = true;
  a.a0 = m.mean[3 * kL17 + 2] - m.mean[3 * kL22 + 2];
  for (int k = 0; k < model::kParams; ++k)
    a.g[k] = m.basis(3 * kL17 + 2, k) - m.basis(3 * kL22 + 2, k);
  a.valid = std::fabs(a.g[model::kLipClosing]) > 1e-6;
  return a;
}

namespace {
struct Knot {
  double t;
  model::Params target;
};
model::Params vocalic_at(const std::vector<Knot>& k, double t) {
  if (t <= k.front().t) return k.front().target;
  if (t >= k.back().t) return k.back().target;
  auto it =
      std::upper_bound(k.begin(), k.end(), t, [](double a, const Knot& b) { return a < b.t; });
  const Knot& b = *it;
  const Knot& a = *(it - 1);
  const double u = b.t > a.t ? (t - a.t) / (b.t - a.t) : 1.0;
  return a.target + vocalic_blend(u) * (b.target - a.target);
}
}  // namespace

bool generate(const Coartic& co, const std::vector<Phone>& phones, const std::vector<double>& t,
              const GenerateOptions& o, Synthesis* out, std::string* why) {
  if (!o.check(why)) return false;
  Synthesis s;
  s.t = t;  // [p] maxima are appended while computing (closure target), removed at the end
  std::vector<Knot> knots;
  for (const Phone& p : phones) {
    const double d = p.end_s - p.start_s;
    if (p.category == "_") {
      auto it = co.vowels.find("_");
      if (it == co.vowels.end())
        return *why = "no prephonatory posture '_' in the coarticulation model", false;
      const double h = std::min(o.pause_hold_s, d / 3);
      knots.push_back({p.start_s + h, it->second.params});
      knots.push_back({p.end_s - h, it->second.params});
      continue;
    }
    const auto& V = vowel_categories();
    if (std::find(V.begin(), V.end(), p.category) != V.end()) {
      auto it = co.vowels.find(p.category);
      if (it == co.vowels.end())
        return *why = "no target for the vowel '" + p.category + "' (espeak '" + p.espeak + "')",
               false;
      knots.push_back({p.start_s + d / 2, it->second.params});
      continue;
    }
    auto it = co.consonants.find(p.category);
    if (it == co.consonants.end()) {
      s.warnings.push_back("no model for the consonant '" + p.category + "': skipped");
      continue;
    }
    s.consonants.push_back({p.category, p.landmark_s + it->second.offset_s});
  }
  if (knots.empty()) return *why = "no vowel or pause to carry the trajectory", false;
  const size_t n_out = t.size();
  std::vector<size_t> peak_row(s.consonants.size(), 0);
  for (size_t j = 0; j < s.consonants.size(); ++j)
    if (s.consonants[j].category == "p")
      peak_row[j] = s.t.size(), s.t.push_back(s.consonants[j].t_peak);
  std::stable_sort(knots.begin(), knots.end(), [](auto& a, auto& b) { return a.t < b.t; });
  const std::vector<double>& T = s.t;
  s.vocalic.resize(T.size());
  for (size_t i = 0; i < T.size(); ++i) s.vocalic[i] = vocalic_at(knots, T[i]);
  s.final = s.vocalic;
  // Lip closing last: its [p] targets depend on every other parameter at t*.
  std::vector<int> xs;
  for (int x = 0; x < model::kParams; ++x)
    if (x != model::kLipClosing) xs.push_back(x);
  xs.push_back(model::kLipClosing);
  for (int x : xs) {
    struct Item {
      double w;
      bool last;
      size_t index;
    };
    std::vector<Item> order;
    for (size_t j = 0; j < s.consonants.size(); ++j) {
      const std::string& c = s.consonants[j].category;
      const bool bil = o.full_bilabial_closure && c == "p" && x == model::kLipClosing;
      order.push_back({bil ? 1.0 : co.consonants.at(c).w[x], bil, j});
    }
    std::stable_sort(order.begin(), order.end(), [](const Item& a, const Item& b) {
      return a.last != b.last ? b.last : a.w < b.w;
    });
    for (const Item& it : order) {
      const PlacedConsonant& pc = s.consonants[it.index];
      const ConsonantModel& cm = co.consonants.at(pc.category);
      if (it.w <= 0) continue;
      // The closing value that makes the aperture the closure's, given the other parameters.
      const bool solve = it.last && o.aperture.valid;
      auto closing_for = [&](const model::Params& q) {
        const double g = o.aperture.g[x];
        return (o.closure_aperture_mm - o.aperture.at(q) + g * q[x]) / g;
      };
      const double target = solve ? closing_for(s.final[peak_row[it.index]]) : cm.c[x];
      for (size_t i = 0; i < T.size(); ++i) {
        double tau = T[i] - pc.t_peak;
        // Hold the closure half a frame each side so every sampling has a closed frame; on the
        // hold the target follows the other parameters (the jaw keeps moving).
        const bool held = it.last && std::fabs(tau) <= o.bilabial_hold_s;
        if (it.last) tau = std::copysign(std::max(0.0, std::fabs(tau) - o.bilabial_hold_s), tau);
        const double k = cm.k[x].at(tau);
        if (k < 1e-4) continue;
        const double goal = held && solve ? closing_for(s.final[i]) : target;
        s.final[i][x] += k * it.w * (goal - s.final[i][x]);
      }
    }
  }
  s.t.resize(n_out), s.vocalic.resize(n_out), s.final.resize(n_out);
  *out = std::move(s);
  return true;
}

}  // namespace mother::speech
