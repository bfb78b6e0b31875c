#include "speech/evaluate.hpp"

#include <algorithm>
#include <cmath>

namespace mother::speech {

namespace {
bool known(const std::string& c) {
  const auto& V = vowel_categories();
  const auto& C = consonant_categories();
  return std::find(V.begin(), V.end(), c) != V.end() || std::find(C.begin(), C.end(), c) != C.end();
}
constexpr int kL17 = model::kFirstLip + 16, kL22 = model::kFirstLip + 21;
}  // namespace

std::vector<Landmark> landmarks_from_labels(const model::Labels& labels) {
  std::vector<model::Segment> s = labels.segments;
  std::sort(s.begin(), s.end(), [](auto& a, auto& b) { return a.first_frame < b.first_frame; });
  std::vector<Landmark> out;
  for (const model::Segment& g : s) {
    if (!known(g.name)) continue;
    const int f = is_stop(g.name) ? g.last_frame + 1 : g.first_frame;
    out.push_back({g.name, f / labels.fps});
  }
  return out;
}

std::vector<Landmark> landmarks_from_phones(const std::vector<Phone>& phones) {
  std::vector<Landmark> out;
  for (const Phone& p : phones)
    if (known(p.category)) out.push_back({p.category, p.start_s});
  return out;
}

std::vector<std::pair<double, double>> align_landmarks(const std::vector<Landmark>& a,
                                                       const std::vector<Landmark>& b) {
  const size_t n = a.size(), m = b.size();
  std::vector<std::vector<int>> L(n + 1, std::vector<int>(m + 1, 0));
  for (size_t i = n; i-- > 0;)
    for (size_t j = m; j-- > 0;)
      L[i][j] =
          a[i].category == b[j].category ? L[i + 1][j + 1] + 1 : std::max(L[i + 1][j], L[i][j + 1]);
  std::vector<std::pair<double, double>> out;
  for (size_t i = 0, j = 0; i < n && j < m;) {
    if (a[i].category == b[j].category) {
      out.push_back({a[i].t, b[j].t}), ++i, ++j;
    } else if (L[i + 1][j] >= L[i][j + 1]) {
      ++i;
    } else {
      ++j;
    }
  }
  return out;
}

double warp_time(const std::vector<std::pair<double, double>>& p, double t) {
  if (p.empty()) return t;
  if (t <= p.front().first) return p.front().second + (t - p.front().first);
  if (t >= p.back().first) return p.back().second + (t - p.back().first);
  auto it =
      std::upper_bound(p.begin(), p.end(), t,
                       [](double v, const std::pair<double, double>& q) { return v < q.first; });
  const auto& b = *it;
  const auto& a = *(it - 1);
  const double u = b.first > a.first ? (t - a.first) / (b.first - a.first) : 0;
  return a.second + u * (b.second - a.second);
}

double lip_aperture_mm(const model::FaceModel& m, const model::Params& p) {
  const model::PointSet s = m.points(p);
  return s.x[kL17].z() - s.x[kL22].z();
}

void articulation_checks(const model::FaceModel& m, const Coartic& co,
                         const std::vector<Phone>& phones, const GenerateOptions& gen,
                         std::vector<ClosureCheck>* closures,
                         std::vector<LabiodentalCheck>* labiodentals) {
  closures->clear(), labiodentals->clear();
  Synthesis probe;
  std::string why;
  if (!generate(co, phones, {0.0}, gen, &probe, &why)) return;
  std::vector<double> t;
  for (const PlacedConsonant& c : probe.consonants) t.push_back(c.t_peak);
  Synthesis s;
  if (t.empty() || !generate(co, phones, t, gen, &s, &why)) return;
  for (size_t i = 0; i < t.size(); ++i) {
    const std::string& c = probe.consonants[i].category;
    if (c == "p") {
      ClosureCheck k;
      k.t = t[i];
      k.aperture_mm = lip_aperture_mm(m, s.final[i]);
      k.vocalic_aperture_mm = lip_aperture_mm(m, s.vocalic[i]);
      k.fraction = k.vocalic_aperture_mm > 1e-6 ? 1 - k.aperture_mm / k.vocalic_aperture_mm : 1;
      closures->push_back(k);
    } else if (c == "f") {
      LabiodentalCheck k;
      k.t = t[i];
      const model::PointSet pf = m.points(s.final[i]), pv = m.points(s.vocalic[i]);
      k.raise_mm = pf.x[kL22].z() - pv.x[kL22].z();
      k.lip_to_teeth_mm = (pf.x[kL22] - pf.x[model::kUT]).norm();
      labiodentals->push_back(k);
    }
  }
}

bool CompareOptions::check(std::string* why) const {
  if (!(margin_s >= 0 && margin_s <= 2)) return *why = "margin_s must be in [0, 2] s", false;
  return true;
}

namespace {
Score score(const std::vector<model::Params>& a, const std::vector<model::Params>& b, int x) {
  const size_t n = a.size();
  double ma = 0, mb = 0, e = 0;
  for (size_t i = 0; i < n; ++i) ma += a[i][x] / n, mb += b[i][x] / n;
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < n; ++i) {
    const double da = a[i][x] - ma, db = b[i][x] - mb;
    sab += da * db, saa += da * da, sbb += db * db;
    e += (a[i][x] - b[i][x]) * (a[i][x] - b[i][x]);
  }
  Score s;
  s.rms = n ? std::sqrt(e / n) : 0;
  s.corr = saa > 1e-12 && sbb > 1e-12 ? sab / std::sqrt(saa * sbb) : 0;
  return s;
}
}  // namespace

bool compare(const model::FaceModel& m, const Coartic& co, const std::vector<Phone>& phones,
             const Track& ref, const model::Labels& labels, const GenerateOptions& gen,
             const CompareOptions& o, Comparison* out, std::string* why) {
  if (!o.check(why)) return false;
  const std::vector<Landmark> lr = landmarks_from_labels(labels),
                              ls = landmarks_from_phones(phones);
  const auto pairs = align_landmarks(lr, ls);
  Comparison c;
  c.ref_landmarks = int(lr.size()), c.syn_landmarks = int(ls.size()), c.matched = int(pairs.size());
  if (pairs.size() < 2) {
    *why = "fewer than 2 phoneme events match between the labels and the synthesis";
    return false;
  }
  const double t0 = pairs.front().first - o.margin_s, t1 = pairs.back().first + o.margin_s;
  for (const TrackRow& r : ref.rows) {
    const double t = r.sequence / labels.fps;
    if (r.lost() || t < t0 || t > t1) continue;
    c.t_ref.push_back(t), c.t_syn.push_back(warp_time(pairs, t)), c.reference.push_back(r.params);
  }
  if (c.t_ref.size() < 3) return *why = "fewer than 3 reference frames in the aligned span", false;
  if (!generate(co, phones, c.t_syn, gen, &c.synthesis, why)) return false;
  c.frames = int(c.t_ref.size());
  for (int x = 0; x < model::kParams; ++x) {
    c.final[x] = score(c.synthesis.final, c.reference, x);
    c.vocalic[x] = score(c.synthesis.vocalic, c.reference, x);
  }
  articulation_checks(m, co, phones, gen, &c.closures, &c.labiodentals);
  *out = std::move(c);
  return true;
}

}  // namespace mother::speech
