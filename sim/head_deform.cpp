#include "sim/head_deform.hpp"

#include <algorithm>

#include "sim/head_shape.hpp"

namespace mother::sim::head {

FaceWeights skin_face_weights(const Eigen::Vector3f& p) {
  auto sq = [](float t) { return t * t; };
  const float y = p.y(), z = p.z(), ay = std::fabs(y);
  FaceWeights w;
  w.jaw = skin_jaw_weight(p);
  // Only the front of the face takes part in the mouth field.
  const float front = smoothstep(-40.f, -10.f, p.x());
  w.prot = front * bump(sq(y / 38.f) + sq(z / 26.f));
  w.spread =
      front * (1.f - smoothstep(18.f, 55.f, ay)) * (1.f - smoothstep(8.f, 26.f, std::fabs(z)));
  w.corner = front * bump(sq((ay - kMouthHalfWidth) / 14.f) + sq(z / 12.f));
  w.upper = front * bump(sq(y / 30.f) + sq((z - 4.f) / 18.f)) * smoothstep(-1.f, 4.f, z);
  w.lower = front * bump(sq(y / 30.f) + sq((z + 6.f) / 16.f)) * (1.f - smoothstep(-4.f, 1.f, z));
  return w;
}

Eigen::Vector3f apply_mouth(const Eigen::Vector3f& p, const FaceWeights& w, const Articulators& a) {
  Eigen::Vector3f q = p;
  const float sp = std::clamp(a.lip_spread, -1.f, 1.f);
  const float round = std::max(0.f, -sp);
  if (w.spread > 0.f) {
    // Spreading widens by up to 16 %, rounding narrows by up to 28 %; the points slide along
    // the dental arch, so the corners go back when spreading and forward when rounding.
    const float k = sp > 0 ? 0.16f : 0.28f;
    const float y1 = p.y() * (1.f + k * sp * w.spread);
    q.y() = y1;
    q.x() -= (y1 * y1 - p.y() * p.y()) / (2.f * kLipArchRadius);
    q.z() += 1.5f * a.asymmetry * (p.y() / kMouthHalfWidth) * w.spread;
  }
  if (w.prot > 0.f) q.x() += (a.lip_protrusion_mm + 3.f * round) * w.prot;
  if (w.corner > 0.f) {
    q.z() += 1.2f * sp * w.corner;
    q.y() += 1.0f * a.asymmetry * w.corner;
  }
  if (w.upper > 0.f) {
    q.z() += a.upper_lip_raise_mm * w.upper;
    q.x() += 0.2f * a.upper_lip_raise_mm * w.upper;  // the raised lip everts a little
  }
  if (w.lower > 0.f) {
    q.z() += 0.75f * a.lower_lip_raise_mm * w.lower;
    q.x() -= 0.5f * a.lower_lip_raise_mm * w.lower;
  }
  return q;
}

Eigen::Vector3f apply_jaw(const Eigen::Vector3f& p, float w, const JawPose& jaw) {
  if (w <= 0.f) return p;
  const float th = w * jaw.angle_rad, c = std::cos(th), s = std::sin(th);
  // Opening rotates about +y: a point in front of the condyle goes down.
  const float dx = p.x() - jaw.condyle_x, dz = p.z() - jaw.condyle_z;
  return Eigen::Vector3f(jaw.condyle_x + c * dx + s * dz + w * jaw.forward_mm, p.y(),
                         jaw.condyle_z - s * dx + c * dz);
}

}  // namespace mother::sim::head
