// tracker/result.hpp — what the tracker publishes for every fitted frame.
//
//   tracker::TrackResult r;                    // filled by FrameTracker::track / TrackerThread
//   double jaw = r.params[model::kJawOpening]; // corpus SDs
//   Eigen::Vector3d rot_deg = r.rotation_deg(); // camera_from_head as rx, ry, rz (XYZ Euler)
//
// Pitfalls: `latency_us` is only meaningful for live sources (driver timestamp on the host's
// clock); replays of recordings carry recorded timestamps and report −1. `frame` counts fitted
// frames (0, 1, …), `sequence` is the camera's counter: gaps between consecutive results are
// frames the tracker dropped (or the driver did). A lost frame carries numbers in every field
// like any other: its own (bad) fit, or neutral parameters at the last good pose when that fit
// was implausible — and the lip measures of those parameters; check `status`.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <limits>

#include "model/face_model.hpp"

namespace mother::tracker {

enum class TrackStatus { kTracking, kLost, kRecovered };
const char* status_name(TrackStatus s);  // "tracking", "lost", "recovered"

struct TrackResult {
  uint64_t frame = 0;                            // index of this result among the fitted frames
  uint64_t sequence = 0;                         // camera frame sequence
  int64_t timestamp_us = 0;                      // driver timestamp, µs
  model::Params params = model::Params::Zero();  // corpus SDs
  Eigen::Isometry3d camera_from_head = Eigen::Isometry3d::Identity();  // mm
  std::array<double, 2> rms_view{0, 0};  // RMS grey error per view [direct, mirror], 0–255
  double rms = 0;                        // over both views jointly
  std::array<int, 2> samples{0, 0};      // visible samples used per view
  std::array<double, 2> gain{1, 1}, offset{0, 0};  // illumination per view
  int iterations = 0;                              // LM iterations (gn) or cost evaluations (seed)
  TrackStatus status = TrackStatus::kTracking;
  // The model's lips at `params` (model/lip_measures.hpp), head frame: the inner-lip gap on
  // the mid-sagittal plane and the corner-to-corner width, mm. NaN until filled.
  double lip_aperture_mm = std::numeric_limits<double>::quiet_NaN();
  double lip_width_mm = std::numeric_limits<double>::quiet_NaN();
  int64_t latency_us = -1;  // host now − driver timestamp at publication, −1 when unknown
  double decode_us = 0;     // decoding the frame
  double fit_us = 0;        // fitting it (including any recovery), wall clock
  // The same two on the tracker thread's CPU clock (one core's work: what another process or
  // a preemption adds to the wall clock is not in it).
  double decode_cpu_us = 0, fit_cpu_us = 0;

  // XYZ Euler angles of camera_from_head's rotation, degrees (R = Rx·Ry·Rz).
  Eigen::Vector3d rotation_deg() const;
};

}  // namespace mother::tracker
