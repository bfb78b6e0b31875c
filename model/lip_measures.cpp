#include "model/lip_measures.hpp"

namespace mother::model {

namespace {

constexpr int kL01 = kFirstLip, kL02 = kFirstLip + 1;
constexpr int kL17 = kFirstLip + 16, kL22 = kFirstLip + 21;

// One point of the linear model without forming all 64 (mean + basis · p, rows 3i..3i+2).
Eigen::Vector3d point(const FaceModel& m, const Params& p, int i) {
  return m.mean.segment<3>(3 * i) + m.basis.middleRows<3>(3 * i) * p;
}

}  // namespace

LipMeasures lip_measures(const FaceModel& m, const Params& p) {
  LipMeasures out;
  const double gap = point(m, p, kL17).z() - point(m, p, kL22).z();
  // std::max would turn a NaN gap into 0: keep NaN (a broken model) visible.
  out.aperture_mm = gap < 0 ? 0.0 : gap;
  out.width_mm = (point(m, p, kL02) - point(m, p, kL01)).norm();
  return out;
}

}  // namespace mother::model
