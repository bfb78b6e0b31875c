// model/average.hpp — internal to measure_recording (model/measure.cpp): a held posture's frames
// averaged into its central frame.
//
//   model::average_segments(labels, options.average_gate_mm, &points_file);
//
// Each point of a segment's central frame becomes the mean of its measurements over the
// segment's frames that agree (within gate_mm) with the central frame's own — or, where the
// central frame lacks the point, with the measurement most others agree with (two at least) —
// which divides the pixel noise; a stray measurement in one frame does not drag it.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include "model/points.hpp"

namespace mother::model {

void average_segments(const Labels& labels, double gate_mm, PointsFile* pf);

}  // namespace mother::model
