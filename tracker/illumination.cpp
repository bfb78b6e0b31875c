// tracker/illumination.cpp — the closed forms of tracker/illumination.hpp.
#include "tracker/illumination.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

namespace mother::tracker::detail {

void closed_form_gain(const std::array<double, 6>& s, int n, double* g, double* o, double* sse) {
  if (n < 2) {
    *g = 1, *o = 0, *sse = 0;
    return;
  }
  const double det = s[1] * n - s[0] * s[0];
  if (std::abs(det) > 1e-9 * s[1] * n) {
    *g = (s[3] * n - s[0] * s[2]) / det;
    *o = (s[1] * s[2] - s[0] * s[3]) / det;
  } else {
    *g = 1, *o = (s[2] - s[0]) / n;
  }
  const double G = *g, O = *o;
  *sse = std::max(0.0,
                  s[4] - 2 * G * s[3] - 2 * O * s[2] + G * G * s[1] + 2 * G * O * s[0] + n * O * O);
}

bool closed_form_illumination(const std::array<double, 20>& il, double sII, int terms,
                              double gain_lo, double gain_hi, Vec5* x, double* sse) {
  Eigen::Matrix<double, 5, 5> G;
  int k = 0;
  for (int r = 0; r < 5; ++r)
    for (int c = r; c < 5; ++c) G(r, c) = G(c, r) = il[size_t(k++)];
  Vec5 b;
  for (int r = 0; r < 5; ++r) b[r] = il[size_t(15 + r)];
  if (!(G(1, 1) >= 8)) return false;
  for (int r = 2 + terms; r < 5; ++r) {  // terms not in the basis: x_r = 0
    G.row(r).setZero(), G.col(r).setZero(), b[r] = 0;
    G(r, r) = 1;
  }
  // A relative ridge on the shading terms: a face filling little of the view leaves them
  // poorly determined, and they should then stay near 0.
  for (int r = 2; r < 2 + terms; ++r) G(r, r) *= 1 + 1e-6;
  const Eigen::LDLT<Eigen::Matrix<double, 5, 5>> ldlt(G);
  if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > 1e-12)) return false;
  *x = ldlt.solve(b);
  if (!x->allFinite()) return false;
  if ((*x)[0] < gain_lo || (*x)[0] > gain_hi) {
    const double g = std::clamp((*x)[0], gain_lo, gain_hi);
    const Eigen::Matrix4d Gr = G.bottomRightCorner<4, 4>();
    const Eigen::Vector4d br = b.tail<4>() - g * G.col(0).tail<4>();
    const Eigen::LDLT<Eigen::Matrix4d> lr(Gr);
    if (lr.info() != Eigen::Success) return false;
    (*x)[0] = g;
    x->tail<4>() = lr.solve(br);
    if (!x->allFinite()) return false;
  }
  *sse = std::max(0.0, sII - 2 * x->dot(b) + x->dot(G * *x));
  return true;
}

}  // namespace mother::tracker::detail
