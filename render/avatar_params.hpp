// render/avatar_params.hpp — parameter sequences the avatar plays: the tracker's CSV (and the
// speech synthesiser's), loaded with errors naming the line, and sampled at a time.
//
//   std::vector<render::ParamSample> seq;
//   base::Status s = render::load_param_csv("track.csv", &seq);
//   size_t i = render::sample_index(seq, t_us);   // last sample at or before t (relative time)
//   model::Params p = seq[i].params;
//
// CSV: a header line naming the columns, then one line per frame; columns are found by name, in
// any order: `timestamp_us` and the six model::parameter_names() are required; `frame`,
// `sequence`, `rx ry rz` (head rotation, rotation vector, radians) and `tx ty tz` (head
// translation, mm, camera frame) are optional; other columns are ignored. Lines starting with
// '#' and empty lines are skipped. A parameter written as nan/empty (tracker lost the face)
// holds the previous line's value (0 on the first line).
//
// Refused (kBadInput, "name:LINE: column 'c' ..."): an empty file or one without parameter
// lines, a header lacking a required column or naming one twice, a line with more fields than
// the header (fewer: only optional trailing columns may be left out), a field that is not a number,
// ±inf anywhere, |value| > 1e18, a negative frame, an empty/nan timestamp, a timestamp before the
// previous line's. Pitfalls: timestamps must not decrease (error naming the line); sample_index()
// works on time relative to the first sample, so a sequence can start at any clock value. Threads:
// no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "base/status.hpp"
#include "model/face_model.hpp"

namespace mother::render {

struct ParamSample {
  int64_t frame = 0;         // frame index (line order when the column is absent)
  uint64_t sequence = 0;     // camera sequence (= frame when absent)
  int64_t timestamp_us = 0;  // µs, the producer's clock
  model::Params params = model::Params::Zero();
  bool has_pose = false;                                  // rx..tz were present and finite
  Eigen::Vector3d rotation = Eigen::Vector3d::Zero();     // rotation vector, radians
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();  // mm
};

base::Status load_param_csv(const std::string& path, std::vector<ParamSample>* out);
// Parses CSV text; `name` is used in error messages ("name:LINE: ...").
base::Status parse_param_csv(const std::string& text, const std::string& name,
                             std::vector<ParamSample>* out);
// Writes the columns load_param_csv reads (frame, sequence, timestamp_us, six parameters and,
// when has_pose, rx..tz).
base::Status save_param_csv(const std::string& path, const std::vector<ParamSample>& seq);

// Index of the last sample whose time since the first sample is ≤ t_us (0 before the start;
// the last one after the end). `seq` must not be empty.
size_t sample_index(const std::vector<ParamSample>& seq, int64_t t_us);
// Duration of the sequence: last − first timestamp, µs.
int64_t sequence_duration_us(const std::vector<ParamSample>& seq);

}  // namespace mother::render
