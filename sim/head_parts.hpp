// sim/head_parts.hpp — internal to the virtual speaker: the rigid or jaw-borne parts of the
// head (inner mouth, incisors, tongue tip, eyeballs, bead spheres), built once at rest in the
// head frame (mm; origin at the upper incisors' edge midpoint, +x forward, +y left, +z up).
//
//   Mesh upper = head::make_teeth(true);   // fixed to the skull
//   Mesh lower = head::make_teeth(false);  // moved rigidly by the jaw
//
// Pitfall: the inner mouth is seen from inside; its triangles face the viewer looking into the
// mouth (normals point into the cavity), so a renderer culling back faces still shows it.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <Eigen/Core>

#include "sim/mesh.hpp"

namespace mother::sim::head {

// Lower incisors' cutting-edge midpoint at rest (jaw_rotation 0): slightly behind and below
// the upper one (overjet ~2.5 mm, a small rest gap).
inline Eigen::Vector3f lower_incisor_edge() { return Eigen::Vector3f(-2.5f, 0.f, -0.5f); }

// Dark bowl behind the lips, open toward +x.
Mesh make_mouth_cavity();
// Incisors, canines and first premolars of one arch (white-ish, glossy).
Mesh make_teeth(bool upper);
// Pinkish-red tongue body whose tip rests behind the lower incisors.
Mesh make_tongue();
// One eyeball (sclera, iris, pupil) looking along +x; `iris` is linear RGB (brown by default).
Mesh make_eye(const Eigen::Vector3f& centre,
              const Eigen::Vector3f& iris = Eigen::Vector3f(0.22f, 0.14f, 0.07f));
// A sphere of `radius` centred at the origin (a bead; posed by translation).
Mesh make_sphere(float radius, const Eigen::Vector3f& color, int rings, int segments);

}  // namespace mother::sim::head
