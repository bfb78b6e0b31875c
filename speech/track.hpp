// speech/track.hpp — articulatory trajectories as the tracker writes them (its CSV), read back
// for learning.
//
//   speech::Track t;
//   base::Status s = speech::load_track_csv("vcv.track.csv", &t);   // `mother track` output
//   s = speech::save_track_csv("copy.csv", t);                         // the same CSV
//
// CSV (tracker/writers.hpp): frame, sequence, timestamp_us, the six parameters by name
// (model::parameter_names()), rx, ry, rz (deg, XYZ Euler of camera_from_head), tx, ty, tz (mm),
// rms_direct, rms_mirror, rms, iterations, status, latency_us, and — when save_track_csv is given
// the model — lip_aperture_mm, lip_width_mm (model/lip_measures.hpp). The reader finds columns
// by name (order free; only frame or sequence and the six parameters are required).
// Refused (kBadInput, "FILE:LINE: column 'c' ..."): an empty file, a header without rows, a
// row whose field count differs from the header's, a read column (parameters, pose, rms,
// frame, sequence, timestamp_us) that is not a number or is ±inf, nan except on a "lost" row,
// frame/sequence not whole numbers in [0, 1e15], a repeated sequence, a timestamp before the
// previous row's.
// Oracle tracks: params = model.fit(truth points_in_head) per truth frame, the pose from the
// truth's camera_from_head, rms_* = 0, iterations = 0, status "tracking", latency_us = 0 —
// what a perfect tracker would write; `mother learn-coartic` makes them when given truth JSONs.
//
// Pitfalls: a track row's label frame (the index into the labels YAML) is its `sequence`
// (the simulator's recordings number frames from 0, sequence = index), not `frame`, which
// counts fitted frames only. Rows whose status is "lost" are kept but flagged.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "base/status.hpp"
#include "model/face_model.hpp"

namespace mother::speech {

struct TrackRow {
  int64_t frame = 0;         // index among the fitted frames
  int64_t sequence = 0;      // recording frame index (= labels' frame index)
  int64_t timestamp_us = 0;  // µs
  model::Params params = model::Params::Zero();
  double rot_deg[3] = {0, 0, 0};  // XYZ Euler of camera_from_head, degrees
  double t_mm[3] = {0, 0, 0};     // camera_from_head translation, mm
  double rms = 0;                 // tracker's grey-level RMS (0 for oracle/synthetic rows)
  std::string status = "tracking";
  bool lost() const { return status == "lost"; }
};

struct Track {
  double fps = 25;  // nominal frame rate (labels' fps), for frame ↔ seconds
  std::vector<TrackRow> rows;
  // The row whose sequence is `seq`, nullptr when absent (lost rows count as absent).
  const TrackRow* at_sequence(int64_t seq) const;
};

base::Status load_track_csv(const std::string& path, Track* track);
// `model` (optional): adds the lip measures of each row's parameters, as `mother track` writes
// them (`mother say --params`: the same columns as a track).
base::Status save_track_csv(const std::string& path, const Track& track,
                            const model::FaceModel* model = nullptr);

// The labels YAML of a speech recording (sim/truth.hpp's layout: {scene, fps, frames,
// segments: [{name, first_frame, last_frame, center?}]}): model::load_labels() with repeated
// names allowed (phonemes recur).
base::Status load_speech_labels(const std::string& path, model::Labels* labels);

// XYZ Euler angles (deg) of a rotation, R = Rx·Ry·Rz (the tracker's convention).
void euler_xyz_deg(const Eigen::Matrix3d& R, double out[3]);

}  // namespace mother::speech
