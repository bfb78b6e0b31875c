// sim/head_deform.hpp — internal to the virtual speaker: how articulators move a point of the
// face. The same functions move the skin and the lip tubes, so the lips stay sewn to the skin.
//
//   head::FaceWeights w = head::skin_face_weights(rest);   // once, at construction
//   p = head::apply_mouth(rest, w, a);                     // per frame: lips' field
//   p = head::apply_jaw(p, w.jaw, jaw);                    // then the mandible
//
// Nonlinear on purpose: the jaw is a rotation about the condyle axis scaled per point (a skin
// point with weight 0.5 turns by half the angle: not half the displacement), the mouth corners
// slide along the dental arch (quadratic in the spread), and the lips are compressed where they
// would interpenetrate (sim/lips.cpp). All weights have compact support.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "sim/head_shape.hpp"
#include "sim/speaker.hpp"

namespace mother::sim::head {

struct FaceWeights {
  float jaw = 0;     // mandible: 1 rigid with the jaw, 0 with the skull
  float prot = 0;    // lip protrusion
  float spread = 0;  // lateral stretch of spreading / rounding
  float corner = 0;  // mouth-corner neighbourhood (corner raise, asymmetry)
  float upper = 0;   // upper-lip raise
  float lower = 0;   // lower-lip raise (labiodentals)
};

// Weights of a skin point at rest.
FaceWeights skin_face_weights(const Eigen::Vector3f& rest);

// The jaw pose of a frame: rotation about the condyle axis, then forward translation.
struct JawPose {
  float angle_rad = 0;
  float forward_mm = 0;
  float condyle_x = kCondyleX;  // the speaker's condyle axis (base head: kCondyleX, kCondyleZ)
  float condyle_z = kCondyleZ;
};

// Mouth field (protrusion, spreading/rounding along the arch, corner raise, asymmetry, lip
// raising), before the jaw.
Eigen::Vector3f apply_mouth(const Eigen::Vector3f& p, const FaceWeights& w, const Articulators& a);

// Rotates p about the jaw's condyle axis by w·angle and translates it by w·forward along x.
Eigen::Vector3f apply_jaw(const Eigen::Vector3f& p, float w, const JawPose& jaw);

}  // namespace mother::sim::head
