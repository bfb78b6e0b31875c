// tracker/fitter_batch.cpp — the vectorised kernels of tracker/fitter_batch.hpp.
#include "tracker/fitter_batch.hpp"

namespace mother::tracker::detail {

namespace {

// The vectorisable stages of an accumulation (plain loops over the batch's arrays; built for
// AVX2+FMA too where the compiler can clone, picked at run time).
#if defined(__x86_64__) && defined(__GNUC__)
#define MOTHER_X86 1
#define MOTHER_INLINE inline __attribute__((always_inline))
#else
#define MOTHER_INLINE inline
#endif

// x_head = x0 + B p, its view-frame point, pixel (level scale) and d(px)/d(xv).
template <bool kJacobian>
MOTHER_INLINE void project_impl(Batch* b, const ProjectArgs& a) {
  const int n = b->n;
  const float* __restrict x0x = b->at(kX0);
  const float* __restrict x0y = b->at(kX0 + 1);
  const float* __restrict x0z = b->at(kX0 + 2);
  const float* B[18];
  for (int e = 0; e < 18; ++e) B[e] = b->at(kB + e);
  float* __restrict pu = b->at(kPx);
  float* __restrict pv = b->at(kPx + 1);
  float* __restrict ok = b->at(kOk);
  float* __restrict J[6];
  for (int e = 0; e < 6; ++e) J[e] = b->at(kJp + e);
  float* __restrict xh[3] = {b->at(kXh), b->at(kXh + 1), b->at(kXh + 2)};
  const float* p = a.p;
  const float* R = a.Rv;
#pragma GCC ivdep
  for (int i = 0; i < n; ++i) {
    const float hx = x0x[i] + B[0][i] * p[0] + B[1][i] * p[1] + B[2][i] * p[2] + B[3][i] * p[3] +
                     B[4][i] * p[4] + B[5][i] * p[5];
    const float hy = x0y[i] + B[6][i] * p[0] + B[7][i] * p[1] + B[8][i] * p[2] + B[9][i] * p[3] +
                     B[10][i] * p[4] + B[11][i] * p[5];
    const float hz = x0z[i] + B[12][i] * p[0] + B[13][i] * p[1] + B[14][i] * p[2] +
                     B[15][i] * p[3] + B[16][i] * p[4] + B[17][i] * p[5];
    const float vx = R[0] * hx + R[1] * hy + R[2] * hz + a.tv[0];
    const float vy = R[3] * hx + R[4] * hy + R[5] * hz + a.tv[1];
    const float vz0 = R[6] * hx + R[7] * hy + R[8] * hz + a.tv[2];
    // No select here (it would stop the vectoriser): a point behind the view gets a meaningless
    // pixel, and the depth kept in kOk rejects it afterwards.
    const float iz = 1.f / vz0, xn = vx * iz, yn = vy * iz;
    const float r2 = xn * xn + yn * yn;
    const float rad = 1 + r2 * (a.k1 + r2 * (a.k2 + r2 * a.k3));
    const float xd = xn * rad + 2 * a.p1 * xn * yn + a.p2 * (r2 + 2 * xn * xn);
    const float yd = yn * rad + a.p1 * (r2 + 2 * yn * yn) + 2 * a.p2 * xn * yn;
    pu[i] = (a.fx * xd + a.cx) * a.scale;
    pv[i] = (a.fy * yd + a.cy) * a.scale;
    ok[i] = vz0;
    if constexpr (kJacobian) {
      const float drad = a.k1 + r2 * (2 * a.k2 + 3 * a.k3 * r2);
      const float da = rad + 2 * xn * xn * drad + 2 * a.p1 * yn + 6 * a.p2 * xn;
      const float db = 2 * xn * yn * drad + 2 * a.p1 * xn + 2 * a.p2 * yn;
      const float dd = rad + 2 * yn * yn * drad + 6 * a.p1 * yn + 2 * a.p2 * xn;
      J[0][i] = a.fx * da * iz;
      J[1][i] = a.fx * db * iz;
      J[2][i] = -a.fx * (da * xn + db * yn) * iz;
      J[3][i] = a.fy * db * iz;
      J[4][i] = a.fy * dd * iz;
      J[5][i] = -a.fy * (db * xn + dd * yn) * iz;
      xh[0][i] = hx, xh[1][i] = hy, xh[2][i] = hz;
    }
  }
}

// The 14 + kTerms sqrt-weighted Jacobian columns from the stored gradients (kTerms: the shading
// terms in use; the gain+offset default fills 14, no zero columns to multiply out later).
template <int kTerms>
MOTHER_INLINE void jacobian_impl(Batch* b, const JacobianArgs& a) {
  const int n = b->n;
  const float* B[18];
  for (int e = 0; e < 18; ++e) B[e] = b->at(kB + e);
  const float* __restrict Jp[6];
  for (int e = 0; e < 6; ++e) Jp[e] = b->at(kJp + e);
  const float* __restrict xh[3] = {b->at(kXh), b->at(kXh + 1), b->at(kXh + 2)};
  const float* __restrict gx = b->at(kGx);
  const float* __restrict gy = b->at(kGx + 1);
  const float* __restrict sw = b->at(kSw);
  const float* __restrict grey = b->at(kGrey);
  const float* __restrict b0 = b->at(kShade);
  const float* __restrict b1 = b->at(kShade + 1);
  const float* __restrict b2 = b->at(kShade + 2);
  float* __restrict c[kCols];
  for (int k = 0; k < kCols; ++k) c[k] = b->col(k);
  const float* Rv = a.Rv;
  const float* R = a.R;
#pragma GCC ivdep
  for (int i = 0; i < n; ++i) {
    // sw · d r/d xv, then d r/d x_head (through the mirror's reflection in the mirror view).
    const float g0 = gx[i] * Jp[0][i] + gy[i] * Jp[3][i];
    const float g1 = gx[i] * Jp[1][i] + gy[i] * Jp[4][i];
    const float g2 = gx[i] * Jp[2][i] + gy[i] * Jp[5][i];
    const float h0 = g0 * Rv[0] + g1 * Rv[3] + g2 * Rv[6];
    const float h1 = g0 * Rv[1] + g1 * Rv[4] + g2 * Rv[7];
    const float h2 = g0 * Rv[2] + g1 * Rv[5] + g2 * Rv[8];
    // Parameters: x_head = x0 + B p.
    for (int k = 0; k < 6; ++k) c[k][i] = h0 * B[k][i] + h1 * B[6 + k][i] + h2 * B[12 + k][i];
    // Pose: a = R · ghᵀ (camera frame), ω: (x_cam − pivot) × a, v: a.
    const float a0 = R[0] * h0 + R[1] * h1 + R[2] * h2;
    const float a1 = R[3] * h0 + R[4] * h1 + R[5] * h2;
    const float a2 = R[6] * h0 + R[7] * h1 + R[8] * h2;
    const float q0 = R[0] * xh[0][i] + R[1] * xh[1][i] + R[2] * xh[2][i] + a.tp[0];
    const float q1 = R[3] * xh[0][i] + R[4] * xh[1][i] + R[5] * xh[2][i] + a.tp[1];
    const float q2 = R[6] * xh[0][i] + R[7] * xh[1][i] + R[8] * xh[2][i] + a.tp[2];
    c[6][i] = q1 * a2 - q2 * a1;
    c[7][i] = q2 * a0 - q0 * a2;
    c[8][i] = q0 * a1 - q1 * a0;
    c[9][i] = a0, c[10][i] = a1, c[11][i] = a2;
    const float ws = -sw[i] * grey[i];
    c[12][i] = ws;
    c[13][i] = -sw[i];
    if constexpr (kTerms >= 1) c[14][i] = ws * b0[i];
    if constexpr (kTerms >= 2) c[15][i] = ws * b1[i];
    if constexpr (kTerms >= 3) c[16][i] = ws * b2[i];
  }
}

void project_portable(Batch* b, const ProjectArgs& a, bool j) {
  j ? project_impl<true>(b, a) : project_impl<false>(b, a);
}
MOTHER_INLINE void jacobian_terms(Batch* b, const JacobianArgs& a, int terms) {
  if (terms >= 3) return jacobian_impl<3>(b, a);
  if (terms == 2) return jacobian_impl<2>(b, a);
  jacobian_impl<0>(b, a);
}
void jacobian_portable(Batch* b, const JacobianArgs& a, int t) { jacobian_terms(b, a, t); }
#ifdef MOTHER_X86
__attribute__((target("avx2,fma"))) void project_avx2(Batch* b, const ProjectArgs& a, bool j) {
  j ? project_impl<true>(b, a) : project_impl<false>(b, a);
}
__attribute__((target("avx2,fma"))) void jacobian_avx2(Batch* b, const JacobianArgs& a, int t) {
  jacobian_terms(b, a, t);
}
const bool kHaveAvx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#endif

}  // namespace

void project_batch(Batch* b, const ProjectArgs& a, bool j) {
#ifdef MOTHER_X86
  if (kHaveAvx2) return project_avx2(b, a, j);
#endif
  project_portable(b, a, j);
}
void jacobian_batch(Batch* b, const JacobianArgs& a, int shade_terms) {
#ifdef MOTHER_X86
  if (kHaveAvx2) return jacobian_avx2(b, a, shade_terms);
#endif
  jacobian_portable(b, a, shade_terms);
}

}  // namespace mother::tracker::detail
