#include "speech/coartic.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>

#include "base/files.hpp"

namespace mother::speech {

const std::vector<std::string>& consonant_categories() {
  static const std::vector<std::string> c = {"p", "t", "k", "f", "s", "S", "r", "l"};
  return c;
}
const std::vector<std::string>& vowel_categories() {
  static const std::vector<std::string> v = {"a", "E", "e", "i", "W", "Y", "y", "O", "o", "u"};
  return v;
}
bool is_stop(const std::string& c) { return c == "p" || c == "t" || c == "k"; }

namespace {
bool is_vowel(const std::string& s) {
  const auto& v = vowel_categories();
  return std::find(v.begin(), v.end(), s) != v.end();
}
bool is_consonant(const std::string& s) {
  const auto& c = consonant_categories();
  return std::find(c.begin(), c.end(), s) != c.end();
}
}  // namespace

double vocalic_blend(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return 0.5 - 0.5 * std::cos(M_PI * u);
}

double Emergence::at(double tau) const {
  const double s = tau < 0 ? sigma_a : sigma_r;
  return std::exp(-std::pow(std::fabs(tau) / s, alpha));
}

bool LearnOptions::check(std::string* why) const {
  if (!(window_s > 0.04 && window_s <= 2)) return *why = "window_s must be in (0.04, 2] s", false;
  if (!(min_contrast >= 0 && min_contrast < 3))
    return *why = "min_contrast must be in [0, 3) SD", false;
  if (!(min_w > 0 && min_w <= 1)) return *why = "min_w must be in (0, 1]", false;
  return true;
}

std::vector<double> token_emergence(const Token& t, const ConsonantModel& cm, int x) {
  std::vector<double> k(t.p.size(), NAN);
  for (size_t i = 0; i < t.p.size(); ++i) {
    const double d = cm.w[x] * (cm.c[x] - t.v[i][x]);
    if (std::fabs(d) > 0.05) k[i] = (t.p[i][x] - t.v[i][x]) / d;
  }
  return k;
}

void mean_emergence(const std::vector<Token>& tokens, const ConsonantModel& cm, int x,
                    std::vector<double>* tau_s, std::vector<double>* k,
                    std::vector<double>* weight) {
  std::map<int, std::pair<double, double>> acc;  // frame offset → (Σ d n, Σ d²)
  double fps = 25;
  for (const Token& t : tokens) {
    fps = t.fps;
    for (size_t i = 0; i < t.p.size(); ++i) {
      const int off = t.first + int(i) - t.peak;
      const double d = cm.w[x] * (cm.c[x] - t.v[i][x]);
      const double n = t.p[i][x] - t.v[i][x];
      auto& a = acc[off];
      a.first += d * n, a.second += d * d;
    }
  }
  tau_s->clear(), k->clear(), weight->clear();
  for (const auto& [off, a] : acc) {
    tau_s->push_back(off / fps);
    k->push_back(a.second > 1e-9 ? a.first / a.second : 0.0);
    weight->push_back(a.second > 1e-9 ? a.second : 0.0);
  }
}

namespace {

// Exhaustive weighted least-squares fit of the asymmetric generalised Gaussian.
Emergence stylise(const std::vector<double>& tau, const std::vector<double>& k,
                  const std::vector<double>& wt, double* rms) {
  Emergence best;
  double total_w = 0;
  for (double w : wt) total_w += w;
  if (total_w <= 1e-9) return *rms = 0, best;
  double best_err = INFINITY;
  for (double alpha : {1.0, 1.5, 2.0, 3.0, 4.0}) {
    double side_sigma[2] = {0.1, 0.1}, side_err[2] = {0, 0};
    for (int side = 0; side < 2; ++side) {
      double be = INFINITY;
      for (double s = 0.01; s <= 0.4001; s += 0.005) {
        double e = 0;
        for (size_t i = 0; i < tau.size(); ++i) {
          if ((side == 0) != (tau[i] < 0)) continue;
          const double r = k[i] - std::exp(-std::pow(std::fabs(tau[i]) / s, alpha));
          e += wt[i] * r * r;
        }
        if (e < be) be = e, side_sigma[side] = s;
      }
      side_err[side] = be;
    }
    if (side_err[0] + side_err[1] < best_err) {
      best_err = side_err[0] + side_err[1];
      best.sigma_a = side_sigma[0], best.sigma_r = side_sigma[1], best.alpha = alpha;
    }
  }
  *rms = std::sqrt(best_err / total_w);
  return best;
}

void find_tokens(const LabelledTrack& lt, const LearnOptions& o, LearnReport* rep) {
  std::vector<model::Segment> s = lt.labels.segments;
  std::sort(s.begin(), s.end(), [](auto& a, auto& b) { return a.first_frame < b.first_frame; });
  const double fps = lt.labels.fps > 0 ? lt.labels.fps : lt.track.fps;
  for (size_t i = 0; i + 2 < s.size(); ++i) {
    const model::Segment &v1 = s[i], &c = s[i + 1], &v2 = s[i + 2];
    if (!is_vowel(v1.name) || v1.name != v2.name || !is_consonant(c.name)) continue;
    if (c.first_frame > v1.last_frame + 2 || v2.first_frame > c.last_frame + 2) continue;
    Token t;
    t.consonant = c.name, t.vowel = v1.name, t.source = lt.name, t.fps = fps;
    t.first = v1.central_frame(), t.last = v2.central_frame();
    const std::string id = v1.name + c.name + v2.name + " at frame " +
                           std::to_string(c.first_frame) + " of " + lt.name;
    if (t.last - t.first < 2) {
      rep->notes.push_back(id + ": vowel centres too close, skipped");
      continue;
    }
    bool ok = true;
    for (int f = t.first; f <= t.last && ok; ++f) {
      const TrackRow* r = lt.track.at_sequence(f);
      if (!r)
        ok = false;
      else
        t.p.push_back(r->params);
    }
    if (!ok) {
      rep->notes.push_back(id + ": frames missing or lost in the track, skipped");
      continue;
    }
    const int n = t.last - t.first;
    double best = -1;
    for (int i2 = 0; i2 <= n; ++i2) {
      t.v.push_back(t.p.front() + vocalic_blend(double(i2) / n) * (t.p.back() - t.p.front()));
      const double dev = (t.p[i2] - t.v[i2]).squaredNorm();
      const int f = t.first + i2;
      // The maximum must lie near the consonant (its segment ± the window), not in a vowel.
      const bool near_c = f >= c.first_frame - 3 && f <= c.last_frame + 3 &&
                          std::fabs(f - (c.first_frame + c.last_frame) / 2.0) <= o.window_s * fps;
      if (i2 > 0 && i2 < n && near_c && dev > best) best = dev, t.peak = f;
    }
    if (best < 0) {
      rep->notes.push_back(id + ": no frame between the vowel centres, skipped");
      continue;
    }
    t.landmark_s =
        is_stop(c.name) ? 0.5 * (c.first_frame + c.last_frame + 1) / fps : c.first_frame / fps;
    rep->tokens.push_back(std::move(t));
  }
}

}  // namespace

bool learn_coartic(const std::vector<LabelledTrack>& input, const LearnOptions& o, Coartic* out,
                   LearnReport* report, std::string* why) {
  if (!o.check(why)) return false;
  LearnReport rep;
  Coartic co;
  std::map<std::string, std::pair<model::Params, int>> vacc;
  for (const LabelledTrack& lt : input) {
    find_tokens(lt, o, &rep);
    for (const model::Segment& s : lt.labels.segments) {
      if (!is_vowel(s.name) && s.name != "_") continue;
      const TrackRow* r = lt.track.at_sequence(s.central_frame());
      if (!r) continue;
      auto& a = vacc[s.name];
      if (a.second == 0) a.first.setZero();
      a.first += r->params, a.second += 1;
    }
  }
  for (const auto& [name, a] : vacc) co.vowels[name] = {a.first / a.second, a.second};
  if (rep.tokens.empty()) {
    *why = "no VCV token (vowel, consonant of p t k f s S r l, same vowel) in the labels";
    return false;
  }
  for (const std::string& cname : consonant_categories()) {
    std::vector<const Token*> toks;
    for (const Token& t : rep.tokens)
      if (t.consonant == cname) toks.push_back(&t);
    if (toks.empty()) continue;
    ConsonantModel cm;
    const double n = double(toks.size());
    for (const Token* t : toks) {
      cm.tokens.push_back(t->vowel + cname + t->vowel);
      cm.offset_s += (t->peak / t->fps - t->landmark_s) / n;
    }
    for (int x = 0; x < model::kParams; ++x) {
      double vbar = 0, pbar = 0;
      for (const Token* t : toks) {
        vbar += t->v[t->peak - t->first][x] / n, pbar += t->p[t->peak - t->first][x] / n;
      }
      double var = 0, cov = 0;
      for (const Token* t : toks) {
        const double dv = t->v[t->peak - t->first][x] - vbar;
        var += dv * dv / n, cov += dv * (t->p[t->peak - t->first][x] - pbar) / n;
      }
      double w = 1, c = pbar;
      if (toks.size() >= 2 && std::sqrt(var) >= o.min_contrast) {
        w = std::clamp(1 - cov / var, o.min_w, 1.0);
        double s = 0;
        for (const Token* t : toks)
          s += (t->p[t->peak - t->first][x] - (1 - w) * t->v[t->peak - t->first][x]) / n;
        c = s / w;
      }
      cm.w[x] = w, cm.c[x] = c;
      double e2 = 0;
      for (const Token* t : toks) {
        const double r =
            t->p[t->peak - t->first][x] - ((1 - w) * t->v[t->peak - t->first][x] + w * c);
        e2 += r * r / n;
      }
      cm.fit_rms[x] = std::sqrt(e2);
    }
    std::vector<Token> tv;
    for (const Token* t : toks) tv.push_back(*t);
    for (int x = 0; x < model::kParams; ++x) {
      std::vector<double> tau, k, wt;
      mean_emergence(tv, cm, x, &tau, &k, &wt);
      for (size_t i = 0; i < tau.size(); ++i)
        if (std::fabs(tau[i]) > o.window_s) wt[i] = 0;
      double rms = 0;
      cm.k[x] = stylise(tau, k, wt, &rms);
      cm.k_rms[x] = rms;
    }
    co.consonants[cname] = cm;
  }
  *out = std::move(co);
  if (report) *report = std::move(rep);
  return true;
}

void fill_vowels_from_model(const model::FaceModel& m, Coartic* co) {
  for (const std::string& v : vowel_categories()) {
    if (co->vowels.count(v)) continue;
    for (const model::PostureRecord& p : m.postures)
      if (p.name == v) {
        co->vowels[v] = {p.params, 0};
        break;
      }
  }
  if (!co->vowels.count("_")) co->vowels["_"] = {model::Params::Zero(), 0};
}

namespace {
YAML::Node flow(const model::Params& p) {
  YAML::Node n(YAML::NodeType::Sequence);
  for (int k = 0; k < model::kParams; ++k) n.push_back(std::round(p[k] * 1e5) / 1e5);
  n.SetStyle(YAML::EmitterStyle::Flow);
  return n;
}
// Six finite numbers at `key` (throws std::runtime_error naming the key, for load_coartic);
// `nan_ok`: nan allowed (a statistic with no data), ±inf never.
model::Params six(const YAML::Node& n, const std::string& key, bool nan_ok = false) {
  if (!n) throw std::runtime_error("'" + key + "' is missing");
  if (!n.IsSequence() || n.size() != model::kParams)
    throw std::runtime_error("'" + key + "' must be a list of 6 numbers");
  model::Params p;
  for (int k = 0; k < model::kParams; ++k) {
    double v = 0;
    if (!n[k].IsScalar() || !YAML::convert<double>::decode(n[k], v))
      throw std::runtime_error("'" + key + "[" + std::to_string(k) + "]' must be a number");
    if (std::isinf(v) || (std::isnan(v) && !nan_ok))
      throw std::runtime_error("'" + key + "[" + std::to_string(k) + "]' must be finite");
    p[k] = v;
  }
  return p;
}
}  // namespace

base::Status save_coartic(const std::string& path, const Coartic& co) {
  YAML::Node root;
  root["format"] = "mother-coartic-1";
  YAML::Node names(YAML::NodeType::Sequence);
  for (const std::string& s : model::parameter_names()) names.push_back(s);
  names.SetStyle(YAML::EmitterStyle::Flow);
  root["parameter_names"] = names;
  root["stylisation"] =
      "k(tau) = exp(-(|tau|/sigma)^alpha), sigma = sigma_a_s (tau<0) or sigma_r_s (tau>=0); "
      "p = v + k w (c - v); tau = t - (landmark + offset_s); landmark = closure centre (p t k) or "
      "onset";
  for (const auto& [name, v] : co.vowels) {
    root["vowels"][name]["params"] = flow(v.params);
    root["vowels"][name]["count"] = v.count;
  }
  for (const auto& [name, cm] : co.consonants) {
    YAML::Node n;
    n["c"] = flow(cm.c), n["w"] = flow(cm.w);
    model::Params a, r, al;
    for (int x = 0; x < model::kParams; ++x)
      a[x] = cm.k[x].sigma_a, r[x] = cm.k[x].sigma_r, al[x] = cm.k[x].alpha;
    n["sigma_a_s"] = flow(a), n["sigma_r_s"] = flow(r), n["alpha"] = flow(al);
    n["offset_s"] = std::round(cm.offset_s * 1e5) / 1e5;
    n["landmark"] = is_stop(name) ? "closure_centre" : "onset";
    YAML::Node toks(YAML::NodeType::Sequence);
    for (const std::string& t : cm.tokens) toks.push_back(t);
    toks.SetStyle(YAML::EmitterStyle::Flow);
    n["tokens"] = toks;
    n["fit_rms"] = flow(cm.fit_rms), n["k_rms"] = flow(cm.k_rms);
    root["consonants"][name] = n;
  }
  std::ofstream f(path);
  if (!f) return base::Status::Errno(errno, path);
  f << "# Öhman coarticulation model (mother learn-coartic); parameters in corpus SDs.\n"
    << YAML::Dump(root) << "\n";
  if (!f) return base::Status::Errno(EIO, path);
  return base::Status::Ok();
}

base::Status load_coartic(const std::string& path, Coartic* out) {
  auto bad = [&](const std::string& m) {
    return base::Status::Error(base::Status::kBadInput, path + ": " + m);
  };
  YAML::Node root;
  if (base::Status s = base::read_yaml_file(path, &root); !s.ok()) return s;
  if (!root.IsMap() || !root["format"] || !root["format"].IsScalar() ||
      root["format"].as<std::string>() != "mother-coartic-1")
    return bad("'format' must be mother-coartic-1 (not a coartic.yaml?)");
  Coartic co;
  try {
    const YAML::Node vowels = root["vowels"];
    if (vowels && !vowels.IsMap()) return bad("'vowels' must be a map of vowel: {params, count}");
    for (const auto& it : vowels) {
      const std::string name = it.first.as<std::string>(), at = "vowels." + name;
      if (!it.second.IsMap()) return bad("'" + at + "' must be a map {params, count}");
      VowelTarget v;
      v.params = six(it.second["params"], at + ".params");
      if (it.second["count"]) {
        if (!YAML::convert<int>::decode(it.second["count"], v.count) || v.count < 0)
          return bad("'" + at + ".count' must be a whole number >= 0");
      }
      co.vowels[name] = v;
    }
    const YAML::Node consonants = root["consonants"];
    if (!consonants || !consonants.IsMap()) return bad("'consonants' must be a non-empty map");
    for (const auto& it : consonants) {
      const std::string name = it.first.as<std::string>(), at = "consonants." + name;
      const YAML::Node& n = it.second;
      if (!n.IsMap()) return bad("'" + at + "' must be a map {c, w, sigma_a_s, ...}");
      ConsonantModel cm;
      cm.c = six(n["c"], at + ".c");
      cm.w = six(n["w"], at + ".w");
      const model::Params a = six(n["sigma_a_s"], at + ".sigma_a_s");
      const model::Params r = six(n["sigma_r_s"], at + ".sigma_r_s");
      const model::Params al = six(n["alpha"], at + ".alpha");
      for (int x = 0; x < model::kParams; ++x) {
        const std::string k = "[" + std::to_string(x) + "]";
        if (!(a[x] > 0)) return bad("'" + at + ".sigma_a_s" + k + "' must be > 0 (seconds)");
        if (!(r[x] > 0)) return bad("'" + at + ".sigma_r_s" + k + "' must be > 0 (seconds)");
        if (!(al[x] > 0)) return bad("'" + at + ".alpha" + k + "' must be > 0");
        if (!(cm.w[x] >= 0 && cm.w[x] <= 1))
          return bad("'" + at + ".w" + k + "' must be in [0, 1]");
        cm.k[x] = {a[x], r[x], al[x]};
      }
      if (n["offset_s"]) {
        if (!YAML::convert<double>::decode(n["offset_s"], cm.offset_s) ||
            !std::isfinite(cm.offset_s) || std::fabs(cm.offset_s) > 10)
          return bad("'" + at + ".offset_s' must be a finite number of seconds in [-10, 10]");
      }
      if (n["tokens"]) {
        if (!n["tokens"].IsSequence()) return bad("'" + at + ".tokens' must be a list");
        for (const auto& t : n["tokens"]) cm.tokens.push_back(t.as<std::string>());
      }
      if (n["fit_rms"]) cm.fit_rms = six(n["fit_rms"], at + ".fit_rms", true);
      if (n["k_rms"]) cm.k_rms = six(n["k_rms"], at + ".k_rms", true);
      co.consonants[name] = cm;
    }
  } catch (const std::exception& e) {
    return bad(e.what());
  }
  if (co.consonants.empty()) return bad("'consonants' must be a non-empty map");
  *out = std::move(co);
  return base::Status::Ok();
}

}  // namespace mother::speech
