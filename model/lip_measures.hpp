// model/lip_measures.hpp — two lip figures of a posture, in millimetres, for the track's
// outputs (the CSV's lip_aperture_mm and lip_width_mm): the numbers speech scientists read, and
// what makes a track comparable with a landmark tool's mouth opening.
//
//   model::LipMeasures lm = model::lip_measures(model, result.params);
//   std::printf("%.2f mm open, %.2f mm wide\n", lm.aperture_mm, lm.width_mm);
//
// Both are read off the model's own points at the parameters (model.points(p)), in the head
// frame — so the head's pose plays no part:
//  - aperture: the inner-lip gap on the mid-sagittal plane, z(L17) − z(L22): the midpoints of
//    the upper and lower inner contours (L15..L19, L20..L24, the contact edges; L17 and L22 sit
//    at y = 0), the same gap speech/ uses (speech/generate.hpp's LinearAperture, the simulator's
//    "lip aperture"). Vertical on purpose: a frontal landmark tool sees the height of the slit,
//    not the lower lip's depth behind the upper one. Clamped at 0: the linear model may push
//    the contours past each other when the lips are pressed (−0.15 mm on the corpus's [p]s),
//    and a gap is a distance.
//  - width: the distance between the lip corners L01 (speaker's right, −y) and L02 (left, +y).
//    The model's beads cover one half of the face only, but its 30 lip points are the whole
//    mouth, both corners included: the width is measured corner to corner, not doubled from
//    one corner's |y| (the corners may also sit off-centre by a habitual asymmetry).
//
// Pitfalls: a model whose lip points are not finite gives NaN (FaceModel::check refuses such a
// file, so a loaded model never does). Cost: four points of the linear model (no allocation),
// cheap enough for every published frame.
// Threads: pure function.
#pragma once

#include "model/face_model.hpp"

namespace mother::model {

struct LipMeasures {
  double aperture_mm = 0;  // inner-lip gap at the midline, ≥ 0, mm
  double width_mm = 0;     // corner to corner, mm
};

LipMeasures lip_measures(const FaceModel& model, const Params& params);

}  // namespace mother::model
