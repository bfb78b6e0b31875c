// tracker/sample_weights.hpp — internal to tracker/fitter.cpp: the facing weight of a surface
// sample, set at each synthesis and held with the sample's colour (TrackOptions::facing_power).
//
//   float w = detail::facing_weight(normal, centre_in_head - x_in_head, 1.0f);  // = cos θ
//
// Why (measured, see TrackOptions::facing_power): the head rotation error grows with the head's
// turn away from the pose the textures were captured at, and the samples seen at a grazing angle
// carry most of it — their texels are foreshortened and taken next to the silhouette at capture
// time, and the planar mesh's depth error there shifts them most (parallax) once the head turns.
// cos θ is also the sample's share of projected area: a sample near the silhouette covers a
// sliver of pixels whose grey mixes face and background.
//
// Pitfall: the normal is the mean mesh's (bary-interpolated vertex normals), so articulated
// samples' weights do not follow the lips' shape; the weight is 0 for a back-facing sample.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace mother::tracker::detail {

// max(0, n·d̂)^power: n a unit surface normal (head frame), to_camera the vector from the sample
// to the view's (virtual) camera centre (head frame), power ≥ 0.
inline float facing_weight(const Eigen::Vector3f& n, const Eigen::Vector3f& to_camera,
                           float power) {
  const float c = std::max(0.f, n.dot(to_camera.normalized()));
  return power == 1.f ? c : std::pow(c, power);
}

}  // namespace mother::tracker::detail
