#include "tests/model/synth_util.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace mother::model::synth {
namespace {

constexpr double kDeg = 3.14159265358979 / 180;
// (y, z) bead sites; x from the face surface. 0..9 rigid.
constexpr double kSites[kBeads][2] = {
    {24, 108}, {4, 96},   {46, 98},  {60, 72},  {4, 62},   {0, 30},   {9, 42},   {48, 44},
    {58, 38},  {36, 40},  {7, 14},   {17, 12},  {33, 2},   {44, 14},  {47, -6},  {36, 22},
    {27, -13}, {0, -29},  {14, -25}, {6, -16},  {10, -40}, {40, -28}, {50, -18}, {56, -8},
    {4, -62},  {30, -66}, {15, -49}, {12, -13}, {22, 18},  {38, -9},  {50, 14},  {22, -33}};

double surface_x(double y, double z) { return 14 - 0.011 * y * y - 0.0025 * (z + 10) * (z + 10); }

}  // namespace

PointSet face(const Hidden& h) {
  PointSet p;
  const double th = h.jaw_deg * kDeg;
  const Eigen::Vector3d C(kCondyleX, 0, kCondyleZ);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(th, Eigen::Vector3d::UnitY()).toRotationMatrix();
  auto jaw = [&](const Eigen::Vector3d& x, double w) {
    const Eigen::Vector3d moved = C + R * (x - C) + Eigen::Vector3d(h.jaw_fwd, 0, 0);
    return Eigen::Vector3d(x + w * (moved - x));
  };
  // Beads.
  for (int b = 0; b < kBeads; ++b) {
    const double y = kSites[b][0], z = kSites[b][1];
    Eigen::Vector3d x(surface_x(y, z), y, z);
    if (b >= 10) {
      const double wj = std::clamp((8 - z) / 40, 0.0, 1.0);  // below the mouth: follows the jaw
      x = jaw(x, wj);
      const double near_mouth = std::exp(-((y - 20) * (y - 20) + (z + 5) * (z + 5)) / 600);
      x.x() += 0.4 * h.protrusion * near_mouth;
      x.y() += 2.5 * h.spread * near_mouth * (y / 40);
      x.z() += 0.8 * h.lip_raise * near_mouth * (z < -5);
      if (z < -45) x.z() += h.larynx * (1 + 0.002 * y * y / 10);
      x.x() += 0.05 * h.larynx * h.larynx * (z < -45);
    }
    p.set(b, x);
  }
  // Lips: contours over s with nominal positions.
  const double spread = 1 + 0.12 * h.spread - 0.06 * h.protrusion / 8;
  const double half_w = 25 * spread;
  auto lip = [&](double s,
                 int which /*0 up-outer 1 up-ant 2 up-inner 3 lo-outer 4 lo-ant 5 lo-inner*/) {
    const bool lower = which >= 3;
    const int k = which % 3;
    const double c = 1 - s * s;
    double x = 6 + 7 * c + (k == 1 ? 2.5 * c : 0) - (k == 2 ? 3 * c : 0);
    double z = lower ? -10 : -10;
    const double thick = (k == 0 ? 7.0 : k == 1 ? 4.0 : 0.5) * std::sqrt(c);
    const double open = 1.5 + 0.0 * s;
    z += lower ? -(open + thick) : (open + thick);
    Eigen::Vector3d q(x + h.protrusion * (0.9 + 0.3 * c) * (k == 1 ? 1.1 : 1.0), half_w * s, z);
    // closure: the inner edges meet, compression at contact
    if (k == 2) q.z() += (lower ? 1 : -1) * h.closure * 2.5 * c;
    if (lower) {
      q.z() += h.lip_raise * c * (k == 0 ? 0.7 : 1.0);
      q.x() -= 0.6 * h.lip_raise * c;
      q = jaw(q, 0.95);
    } else {
      q.z() += 0.15 * h.lip_raise * c;
    }
    return q;
  };
  auto corner = [&](double s) {
    Eigen::Vector3d q(6 + 0.5 * h.protrusion, half_w * s, -10);
    return jaw(q, 0.5);
  };
  p.set(kFirstLip + 0, corner(-1));
  p.set(kFirstLip + 1, corner(1));
  const double s7[] = {-.75, -.5, -.25, 0, .25, .5, .75}, s5[] = {-.6, -.3, 0, .3, .6},
               s3[] = {-.4, 0, .4};
  for (int i = 0; i < 7; ++i) p.set(kFirstLip + 2 + i, lip(s7[i], 0));
  for (int i = 0; i < 5; ++i) p.set(kFirstLip + 9 + i, lip(s5[i], 3));
  for (int i = 0; i < 5; ++i) p.set(kFirstLip + 14 + i, lip(s5[i], 2));
  for (int i = 0; i < 5; ++i) p.set(kFirstLip + 19 + i, lip(s5[i], 5));
  for (int i = 0; i < 3; ++i) p.set(kFirstLip + 24 + i, lip(s3[i], 1));
  for (int i = 0; i < 3; ++i) p.set(kFirstLip + 27 + i, lip(s3[i], 4));
  p.set(kUT, Eigen::Vector3d::Zero());
  p.set(kLT, jaw(Eigen::Vector3d(-1.5, 0, -1.0), 1.0));
  return p;
}

std::vector<Posture> corpus(int n, uint64_t seed, double noise_mm, std::vector<Hidden>* hidden) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> g(0, 1);
  std::vector<Posture> out;
  if (hidden) hidden->clear();
  for (int i = 0; i < n; ++i) {
    Hidden h;
    h.jaw_deg = 2 + 18 * u(rng);
    h.jaw_fwd = -1 + 3 * u(rng);
    h.protrusion = 8 * u(rng) * u(rng) * 1.5;
    h.spread = 2 * u(rng) - 1;
    h.closure = u(rng) < 0.4 ? u(rng) : 0;
    h.lip_raise = u(rng) < 0.2 ? 5 * u(rng) : 0;
    h.larynx = 4 * g(rng) * 0.5;
    PointSet p = face(h);
    for (int k = 0; k < kPoints; ++k)
      if (k != kUT) p.x[k] += noise_mm * Eigen::Vector3d(g(rng), g(rng), g(rng));
    out.push_back({"P" + std::to_string(i), i, p});
    if (hidden) hidden->push_back(h);
  }
  return out;
}

}  // namespace mother::model::synth
