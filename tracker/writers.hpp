// tracker/writers.hpp — the tracker's file outputs: CSV and JSON lines, one row per frame.
//
//   tracker::CsvWriter csv;
//   base::Status s = csv.open("track.csv");   // writes the header
//   csv.write(result);                           // one row
//   s = csv.close();                             // flushes; reports write errors
//
// CSV columns (exactly): frame, sequence, timestamp_us, the six parameters by name
// (model::parameter_names()), rx, ry, rz (deg, XYZ Euler of camera_from_head), tx, ty, tz (mm),
// rms_direct, rms_mirror, rms, iterations, status, latency_us, lip_aperture_mm, lip_width_mm.
// The last two (mm, 0.001; model/lip_measures.hpp) are the model's lips at the row's
// parameters in the head frame, whatever the pose and in every mode (mirror or monocular):
// lip_aperture_mm the inner-lip gap on the mid-sagittal plane, z(L17) − z(L22) clamped at 0;
// lip_width_mm the distance between the corners L01 and L02. The model's beads cover half the
// face but its lip points are the whole mouth, so the width is corner to corner (not twice one
// corner's |y|). A result whose lips were never measured writes "nan" (JSON: null).
// They are the last columns so that positional readers of the 21 older ones keep working;
// every reader in the tree (speech/track.hpp, render/avatar_params.hpp) goes by name.
// JSON lines: one object per frame with the same keys plus "params" as a name → value object
// and the frame's timings: fit_us, fit_cpu_us (the tracker thread's CPU clock), decode_us.
// Lost rows (status "lost") carry numbers in every column like the others (result.hpp).
// Pitfalls: write errors are sticky and reported by close(); numbers are printed with enough
// digits to round-trip a fit (6 significant digits for grey levels, 0.0001 for parameters).
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include "base/status.hpp"
#include "tracker/result.hpp"

namespace mother::tracker {

// The CSV header's column names, in order.
const std::vector<std::string>& csv_columns();

class CsvWriter {
 public:
  ~CsvWriter();
  base::Status open(const std::string& path);
  void write(const TrackResult& r);
  base::Status close();

 private:
  std::FILE* f_ = nullptr;
  std::string path_;
  bool failed_ = false;
};

class JsonlWriter {
 public:
  ~JsonlWriter();
  base::Status open(const std::string& path);
  void write(const TrackResult& r);
  base::Status close();

 private:
  std::FILE* f_ = nullptr;
  std::string path_;
  bool failed_ = false;
};

}  // namespace mother::tracker
