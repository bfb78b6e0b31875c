#include "tracker/writers.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <nlohmann/json.hpp>

namespace mother::tracker {

const char* status_name(TrackStatus s) {
  switch (s) {
    case TrackStatus::kLost:
      return "lost";
    case TrackStatus::kRecovered:
      return "recovered";
    default:
      return "tracking";
  }
}

Eigen::Vector3d TrackResult::rotation_deg() const {
  // R = Rx(a)·Ry(b)·Rz(c): eulerAngles(0, 1, 2) gives a in [0, π]; recompute with b in
  // [−90°, 90°] so small rotations give small angles.
  const Eigen::Matrix3d R = camera_from_head.rotation();
  const double b = std::asin(std::clamp(R(0, 2), -1.0, 1.0));
  const double a = std::atan2(-R(1, 2), R(2, 2));
  const double c = std::atan2(-R(0, 1), R(0, 0));
  return Eigen::Vector3d(a, b, c) * (180.0 / M_PI);
}

const std::vector<std::string>& csv_columns() {
  static const std::vector<std::string> cols = [] {
    std::vector<std::string> c = {"frame", "sequence", "timestamp_us"};
    for (const std::string& n : model::parameter_names()) c.push_back(n);
    for (const char* n : {"rx", "ry", "rz", "tx", "ty", "tz", "rms_direct", "rms_mirror", "rms",
                          "iterations", "status", "latency_us", "lip_aperture_mm", "lip_width_mm"})
      c.push_back(n);
    return c;
  }();
  return cols;
}

namespace {

base::Status open_file(const std::string& path, std::FILE** f) {
  *f = std::fopen(path.c_str(), "w");
  if (!*f) return base::Status::Errno(errno, path);
  return base::Status::Ok();
}

base::Status close_file(std::FILE** f, const std::string& path, bool failed) {
  if (!*f) return base::Status::Ok();
  const bool bad = std::fclose(*f) != 0 || failed;
  *f = nullptr;
  if (bad) return base::Status::Error(EIO, path + ": write failed");
  return base::Status::Ok();
}

}  // namespace

CsvWriter::~CsvWriter() { close(); }

base::Status CsvWriter::open(const std::string& path) {
  close();
  path_ = path;
  failed_ = false;
  if (base::Status s = open_file(path, &f_); !s.ok()) return s;
  const auto& cols = csv_columns();
  for (size_t i = 0; i < cols.size(); ++i)
    if (std::fprintf(f_, "%s%s", i ? "," : "", cols[i].c_str()) < 0) failed_ = true;
  if (std::fputc('\n', f_) == EOF) failed_ = true;
  return base::Status::Ok();
}

void CsvWriter::write(const TrackResult& r) {
  if (!f_) return;
  const Eigen::Vector3d rot = r.rotation_deg();
  const Eigen::Vector3d t = r.camera_from_head.translation();
  int n = std::fprintf(f_, "%llu,%llu,%lld", (unsigned long long)r.frame,
                       (unsigned long long)r.sequence, (long long)r.timestamp_us);
  for (int k = 0; k < model::kParams; ++k) n |= std::fprintf(f_, ",%.4f", r.params[k]);
  n |= std::fprintf(f_, ",%.4f,%.4f,%.4f,%.3f,%.3f,%.3f,%.4f,%.4f,%.4f,%d,%s,%lld", rot[0], rot[1],
                    rot[2], t[0], t[1], t[2], r.rms_view[0], r.rms_view[1], r.rms, r.iterations,
                    status_name(r.status), (long long)r.latency_us);
  // Unmeasured (NaN) prints "nan", never the platform's "-nan".
  for (const double mm : {r.lip_aperture_mm, r.lip_width_mm})
    n |= std::isnan(mm) ? std::fprintf(f_, ",nan") : std::fprintf(f_, ",%.3f", mm);
  n |= std::fputc('\n', f_) == EOF ? -1 : 0;
  if (n < 0) failed_ = true;
}

base::Status CsvWriter::close() { return close_file(&f_, path_, failed_); }

JsonlWriter::~JsonlWriter() { close(); }

base::Status JsonlWriter::open(const std::string& path) {
  close();
  path_ = path;
  failed_ = false;
  return open_file(path, &f_);
}

void JsonlWriter::write(const TrackResult& r) {
  if (!f_) return;
  nlohmann::json j;
  j["frame"] = r.frame;
  j["sequence"] = r.sequence;
  j["timestamp_us"] = r.timestamp_us;
  nlohmann::json params = nlohmann::json::object();
  for (int k = 0; k < model::kParams; ++k) {
    j[model::parameter_names()[k]] = r.params[k];
    params[model::parameter_names()[k]] = r.params[k];
  }
  j["params"] = params;
  const Eigen::Vector3d rot = r.rotation_deg();
  const Eigen::Vector3d t = r.camera_from_head.translation();
  const char* rn[3] = {"rx", "ry", "rz"};
  const char* tn[3] = {"tx", "ty", "tz"};
  for (int i = 0; i < 3; ++i) j[rn[i]] = rot[i], j[tn[i]] = t[i];
  j["rms_direct"] = r.rms_view[0];
  j["rms_mirror"] = r.rms_view[1];
  j["rms"] = r.rms;
  j["iterations"] = r.iterations;
  j["status"] = status_name(r.status);
  j["latency_us"] = r.latency_us;
  j["lip_aperture_mm"] = r.lip_aperture_mm;  // NaN (unmeasured) is written as null
  j["lip_width_mm"] = r.lip_width_mm;
  j["fit_us"] = r.fit_us;
  j["fit_cpu_us"] = r.fit_cpu_us;
  j["decode_us"] = r.decode_us;
  const std::string line = j.dump() + "\n";
  if (std::fwrite(line.data(), 1, line.size(), f_) != line.size()) failed_ = true;
}

base::Status JsonlWriter::close() { return close_file(&f_, path_, failed_); }

}  // namespace mother::tracker
