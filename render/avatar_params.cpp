// render/avatar_params.cpp — parameter CSV reading/writing and sampling.
#include "render/avatar_params.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

namespace mother::render {

using base::Status;

namespace {

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : line) {
    if (c == ',') {
      out.push_back(cur);
      cur.clear();
    } else if (c != '\r') {
      cur += c;
    }
  }
  out.push_back(cur);
  for (auto& s : out) {  // trim spaces
    size_t a = s.find_first_not_of(" \t"), b = s.find_last_not_of(" \t");
    s = a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
  }
  return out;
}

// |value| above this is refused: timestamps and indices must fit int64 (2^63 ≈ 9.2e18).
constexpr double kMaxMagnitude = 1e18;

// Parses a number; an empty field or nan gives NaN (with *ok true), garbage gives *ok false.
double parse_number(const std::string& s, bool* ok) {
  *ok = true;
  if (s.empty()) return NAN;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end == s.c_str() || *end != '\0') *ok = false;
  return v;
}

}  // namespace

Status parse_param_csv(const std::string& text, const std::string& name,
                       std::vector<ParamSample>* out) {
  out->clear();
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  std::map<std::string, int> col;
  size_t header_fields = 0;
  auto where = [&] { return name + ":" + std::to_string(line_no) + ": "; };
  const auto& names = model::parameter_names();
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line == "\r" || line[0] == '#') continue;
    std::vector<std::string> f = split_csv(line);
    if (col.empty()) {
      for (size_t i = 0; i < f.size(); ++i) {
        if (!f[i].empty() && col.count(f[i]))
          return Status::Error(Status::kBadInput, where() + "column '" + f[i] + "' appears twice");
        col[f[i]] = int(i);
      }
      header_fields = f.size();
      std::string missing;
      for (const std::string& n : names)
        if (!col.count(n)) missing += (missing.empty() ? "" : ", ") + n;
      if (!col.count("timestamp_us"))
        missing = "timestamp_us" + std::string(missing.empty() ? "" : ", ") + missing;
      if (!missing.empty())
        return Status::Error(Status::kBadInput,
                             where() + "the header lacks the column(s) " + missing);
      continue;
    }
    if (f.size() > header_fields)
      return Status::Error(Status::kBadInput, where() + "has " + std::to_string(f.size()) +
                                                  " fields, the header has " +
                                                  std::to_string(header_fields) + " columns");
    // `required`: must hold a finite number; `present`: the line must have the field (the
    // header's mandatory columns); optional trailing columns may be missing from a line.
    auto field = [&](const std::string& c, double* v, bool required,
                     bool present = true) -> Status {
      auto it = col.find(c);
      *v = NAN;
      if (it == col.end()) return Status::Ok();
      if (size_t(it->second) >= f.size() && !present) return Status::Ok();
      if (size_t(it->second) >= f.size())
        return Status::Error(Status::kBadInput, where() + "has " + std::to_string(f.size()) +
                                                    " fields, no column '" + c + "'");
      bool ok = true;
      *v = parse_number(f[size_t(it->second)], &ok);
      if (!ok)
        return Status::Error(Status::kBadInput, where() + "column '" + c + "': '" +
                                                    f[size_t(it->second)] + "' is not a number");
      if (std::isinf(*v))
        return Status::Error(
            Status::kBadInput,
            where() + "column '" + c + "': '" + f[size_t(it->second)] + "' is not a finite number");
      if (required && !std::isfinite(*v))
        return Status::Error(Status::kBadInput, where() + "column '" + c + "' is empty or nan");
      if (std::fabs(*v) > kMaxMagnitude)
        return Status::Error(Status::kBadInput, where() + "column '" + c + "': '" +
                                                    f[size_t(it->second)] + "' is out of range");
      return Status::Ok();
    };
    ParamSample s;
    double v = 0;
    Status st = field("timestamp_us", &v, true);
    if (!st.ok()) return st;
    s.timestamp_us = int64_t(std::llround(v));
    if (!out->empty() && s.timestamp_us < out->back().timestamp_us)
      return Status::Error(Status::kBadInput, where() + "timestamp_us " +
                                                  std::to_string(s.timestamp_us) +
                                                  " is before the previous line's " +
                                                  std::to_string(out->back().timestamp_us));
    if (!(st = field("frame", &v, false, false)).ok()) return st;
    if (std::isfinite(v) && v < 0)
      return Status::Error(Status::kBadInput, where() + "column 'frame' is negative");
    s.frame = std::isfinite(v) ? int64_t(std::llround(v)) : int64_t(out->size());
    if (!(st = field("sequence", &v, false, false)).ok()) return st;
    s.sequence = std::isfinite(v) && v >= 0 ? uint64_t(std::llround(v)) : uint64_t(s.frame);
    for (int k = 0; k < model::kParams; ++k) {
      if (!(st = field(names[size_t(k)], &v, false)).ok()) return st;
      s.params[k] = std::isfinite(v) ? v : (out->empty() ? 0.0 : out->back().params[k]);
    }
    static const char* kPose[6] = {"rx", "ry", "rz", "tx", "ty", "tz"};
    double pose[6];
    s.has_pose = true;
    for (int k = 0; k < 6; ++k) {
      if (!(st = field(kPose[k], &pose[k], false, false)).ok()) return st;
      s.has_pose &= std::isfinite(pose[k]);
    }
    if (s.has_pose) {
      s.rotation = Eigen::Vector3d(pose[0], pose[1], pose[2]);
      s.translation = Eigen::Vector3d(pose[3], pose[4], pose[5]);
    }
    out->push_back(s);
  }
  if (col.empty()) return Status::Error(Status::kBadInput, name + ": empty (no header line)");
  if (out->empty())
    return Status::Error(Status::kBadInput, name + ": a header but no parameter lines");
  return Status::Ok();
}

Status load_param_csv(const std::string& path, std::vector<ParamSample>* out) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return Status::Errno(errno ? errno : ENOENT, path);
  std::ostringstream ss;
  ss << f.rdbuf();
  return parse_param_csv(ss.str(), path, out);
}

Status save_param_csv(const std::string& path, const std::vector<ParamSample>& seq) {
  std::ofstream f(path);
  if (!f) return Status::Errno(errno ? errno : EIO, path);
  const bool pose = std::any_of(seq.begin(), seq.end(), [](auto& s) { return s.has_pose; });
  f << "frame,sequence,timestamp_us";
  for (const std::string& n : model::parameter_names()) f << "," << n;
  if (pose) f << ",rx,ry,rz,tx,ty,tz";
  f << "\n";
  f.precision(9);
  for (const ParamSample& s : seq) {
    f << s.frame << "," << s.sequence << "," << s.timestamp_us;
    for (int k = 0; k < model::kParams; ++k) f << "," << s.params[k];
    if (pose) {
      if (s.has_pose)
        f << "," << s.rotation.x() << "," << s.rotation.y() << "," << s.rotation.z() << ","
          << s.translation.x() << "," << s.translation.y() << "," << s.translation.z();
      else
        f << ",nan,nan,nan,nan,nan,nan";
    }
    f << "\n";
  }
  f.close();
  if (!f) return Status::Error(EIO, path + ": write failed");
  return Status::Ok();
}

size_t sample_index(const std::vector<ParamSample>& seq, int64_t t_us) {
  const int64_t t = seq.front().timestamp_us + t_us;
  auto it = std::upper_bound(seq.begin(), seq.end(), t,
                             [](int64_t v, const ParamSample& s) { return v < s.timestamp_us; });
  return it == seq.begin() ? 0 : size_t(it - seq.begin()) - 1;
}

int64_t sequence_duration_us(const std::vector<ParamSample>& seq) {
  return seq.empty() ? 0 : seq.back().timestamp_us - seq.front().timestamp_us;
}

}  // namespace mother::render
