#include "speech/track.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "model/lip_measures.hpp"

namespace mother::speech {

const TrackRow* Track::at_sequence(int64_t seq) const {
  // Rows are nearly always sorted by sequence: try the direct position first.
  if (seq >= 0 && seq < int64_t(rows.size()) && rows[seq].sequence == seq)
    return rows[seq].lost() ? nullptr : &rows[seq];
  auto it = std::lower_bound(rows.begin(), rows.end(), seq,
                             [](const TrackRow& r, int64_t s) { return r.sequence < s; });
  if (it == rows.end() || it->sequence != seq || it->lost()) return nullptr;
  return &*it;
}

void euler_xyz_deg(const Eigen::Matrix3d& R, double out[3]) {
  const double b = std::asin(std::clamp(R(0, 2), -1.0, 1.0));
  const double a = std::atan2(-R(1, 2), R(2, 2));
  const double c = std::atan2(-R(0, 1), R(0, 0));
  out[0] = a * 180 / M_PI, out[1] = b * 180 / M_PI, out[2] = c * 180 / M_PI;
}

namespace {

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (char ch : line) {
    if (ch == ',') {
      out.push_back(cur), cur.clear();
    } else if (ch != '\r') {
      cur += ch;
    }
  }
  out.push_back(cur);
  return out;
}

bool to_double(const std::string& s, double* v) {
  if (s.empty()) return false;
  char* end = nullptr;
  *v = std::strtod(s.c_str(), &end);
  return end && *end == 0;
}

}  // namespace

base::Status load_track_csv(const std::string& path, Track* track) {
  std::ifstream f(path);
  if (!f) return base::Status::Errno(errno ? errno : ENOENT, path);
  std::string line;
  if (!std::getline(f, line))
    return base::Status::Error(base::Status::kBadInput, path + ": empty track CSV");
  const std::vector<std::string> head = split_csv(line);
  std::map<std::string, int> col;
  for (size_t i = 0; i < head.size(); ++i) col[head[i]] = int(i);
  auto need = [&](const std::string& name) { return col.count(name) ? col[name] : -1; };
  int pcol[model::kParams];
  for (int k = 0; k < model::kParams; ++k) {
    pcol[k] = need(model::parameter_names()[k]);
    if (pcol[k] < 0)
      return base::Status::Error(
          base::Status::kBadInput,
          path + ": no column '" + model::parameter_names()[k] + "' (not a `mother track` CSV?)");
  }
  const int cframe = need("frame"), cseq = need("sequence"), cts = need("timestamp_us");
  if (cframe < 0 && cseq < 0)
    return base::Status::Error(base::Status::kBadInput,
                               path + ": needs a 'frame' or 'sequence' column");
  const char* rot[3] = {"rx", "ry", "rz"};
  const char* tr[3] = {"tx", "ty", "tz"};
  const int cstatus = need("status");
  Track t;
  int lineno = 1;
  auto bad_at = [&](const std::string& m) {
    return base::Status::Error(base::Status::kBadInput,
                               path + ":" + std::to_string(lineno) + ": " + m);
  };
  std::set<int64_t> sequences;
  while (std::getline(f, line)) {
    ++lineno;
    if (line.empty() || line == "\r") continue;
    const std::vector<std::string> v = split_csv(line);
    if (v.size() != head.size())
      return bad_at(std::to_string(v.size()) + " fields, header has " +
                    std::to_string(head.size()));
    TrackRow r;
    if (cstatus >= 0) r.status = v[size_t(cstatus)];
    const bool lost = r.lost();
    // A numeric column: a number, finite (nan only on a lost row, where the fit has none).
    std::string why;
    auto number = [&](int c, double* x) {
      const std::string& text = v[size_t(c)];
      if (!to_double(text, x)) {
        why = "column '" + head[size_t(c)] + "': '" + text + "' is not a number";
        return false;
      }
      if (std::isinf(*x) || (std::isnan(*x) && !lost)) {
        why = "column '" + head[size_t(c)] + "': '" + text + "' is not a finite number";
        return false;
      }
      return true;
    };
    // An index column: a whole number in [0, 1e15].
    auto index = [&](int c, int64_t* out) {
      double x = 0;
      if (!number(c, &x)) return false;
      if (!(x >= 0 && x <= 1e15 && x == std::floor(x))) {
        why = "column '" + head[size_t(c)] + "': '" + v[size_t(c)] +
              "' must be a whole number in [0, 1e15]";
        return false;
      }
      *out = int64_t(x);
      return true;
    };
    double x;
    for (int k = 0; k < model::kParams; ++k) {
      if (!number(pcol[k], &x)) return bad_at(why);
      r.params[k] = x;
    }
    if (cframe >= 0 && !index(cframe, &r.frame)) return bad_at(why);
    r.sequence = r.frame;
    if (cseq >= 0 && !index(cseq, &r.sequence)) return bad_at(why);
    if (cframe < 0) r.frame = r.sequence;
    if (!sequences.insert(r.sequence).second)
      return bad_at("column '" + std::string(cseq >= 0 ? "sequence" : "frame") +
                    "': " + std::to_string(r.sequence) + " is repeated");
    if (cts >= 0) {
      if (!number(cts, &x) || !std::isfinite(x) || std::fabs(x) > 1e18)
        return bad_at(why.empty() ? "column 'timestamp_us': '" + v[size_t(cts)] +
                                        "' is not a finite time in µs"
                                  : why);
      r.timestamp_us = int64_t(x);
      if (!t.rows.empty() && r.timestamp_us < t.rows.back().timestamp_us)
        return bad_at("column 'timestamp_us': " + std::to_string(r.timestamp_us) +
                      " is before the previous row's " +
                      std::to_string(t.rows.back().timestamp_us));
    }
    for (int i = 0; i < 3; ++i) {
      if (need(rot[i]) >= 0) {
        if (!number(need(rot[i]), &x)) return bad_at(why);
        r.rot_deg[i] = x;
      }
      if (need(tr[i]) >= 0) {
        if (!number(need(tr[i]), &x)) return bad_at(why);
        r.t_mm[i] = x;
      }
    }
    if (need("rms") >= 0) {
      if (!number(need("rms"), &x)) return bad_at(why);
      r.rms = x;
    }
    t.rows.push_back(r);
  }
  if (t.rows.empty())
    return base::Status::Error(base::Status::kBadInput, path + ": a header but no rows");
  std::stable_sort(t.rows.begin(), t.rows.end(),
                   [](const TrackRow& a, const TrackRow& b) { return a.sequence < b.sequence; });
  // Nominal rate from the timestamps when present (median step), else 25 fps.
  std::vector<double> dt;
  for (size_t i = 1; i < t.rows.size(); ++i) {
    const int64_t ds = t.rows[i].sequence - t.rows[i - 1].sequence;
    const int64_t du = t.rows[i].timestamp_us - t.rows[i - 1].timestamp_us;
    if (ds > 0 && du > 0) dt.push_back(double(du) / double(ds));
  }
  if (!dt.empty()) {
    std::nth_element(dt.begin(), dt.begin() + dt.size() / 2, dt.end());
    t.fps = 1e6 / dt[dt.size() / 2];
  }
  *track = std::move(t);
  return base::Status::Ok();
}

base::Status save_track_csv(const std::string& path, const Track& track,
                            const model::FaceModel* model) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) return base::Status::Errno(errno, path);
  bool bad = std::fprintf(f, "frame,sequence,timestamp_us") < 0;
  for (const std::string& n : model::parameter_names())
    bad |= std::fprintf(f, ",%s", n.c_str()) < 0;
  bad |= std::fprintf(f,
                      ",rx,ry,rz,tx,ty,tz,rms_direct,rms_mirror,rms,iterations,status,"
                      "latency_us%s\n",
                      model ? ",lip_aperture_mm,lip_width_mm" : "") < 0;
  for (const TrackRow& r : track.rows) {
    bad |= std::fprintf(f, "%lld,%lld,%lld", (long long)r.frame, (long long)r.sequence,
                        (long long)r.timestamp_us) < 0;
    for (int k = 0; k < model::kParams; ++k) bad |= std::fprintf(f, ",%.4f", r.params[k]) < 0;
    bad |= std::fprintf(f, ",%.4f,%.4f,%.4f,%.3f,%.3f,%.3f,0,0,%.4f,0,%s,0", r.rot_deg[0],
                        r.rot_deg[1], r.rot_deg[2], r.t_mm[0], r.t_mm[1], r.t_mm[2], r.rms,
                        r.status.c_str()) < 0;
    if (model) {
      const model::LipMeasures lm = model::lip_measures(*model, r.params);
      bad |= std::fprintf(f, ",%.3f,%.3f", lm.aperture_mm, lm.width_mm) < 0;
    }
    bad |= std::fputc('\n', f) == EOF;
  }
  bad |= std::fclose(f) != 0;
  if (bad) return base::Status::Errno(errno ? errno : EIO, path + ": writing the track CSV");
  return base::Status::Ok();
}

base::Status load_speech_labels(const std::string& path, model::Labels* out) {
  return model::load_labels(path, out, /*unique_names=*/false);
}

}  // namespace mother::speech
