// tracker/illumination.hpp — internal to tracker/fitter.cpp: the closed-form illumination of a
// view from the sums an accumulation gathers (the seed method's and the reference errors' gain,
// offset and shading per view; gn's reported RMS).
//
//   double g, o, sse;
//   detail::closed_form_gain(sums, n, &g, &o, &sse);           // gain + offset
//   detail::Vec5 x;                                             // g, o, c₀, c₁, c₂
//   detail::closed_form_illumination(gram, sII, 2, 0, kInf, &x, &sse);
//
// Pitfall: the sums are in double — the SSE is a difference of nearly equal sums.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <Eigen/Core>
#include <array>

namespace mother::tracker::detail {

using Vec5 = Eigen::Matrix<double, 5, 1>;

// Gain/offset minimising Σ(I − g s − o)² from the view's sums (Σs, Σs², ΣI, ΣsI, ΣI², ·) over n
// samples; the SSE they leave.
void closed_form_gain(const std::array<double, 6>& s, int n, double* g, double* o, double* sse);

// The illumination (g, o, c₀..c₂; the first 2 + terms of them, the others 0) minimising
// Σ(I − a·x)² with a = (s, 1, s·b₀, s·b₁, s·b₂), from the Gram matrix of a (upper triangle, row
// by row: 15), Σ a·I (5) and ΣI²; the SSE it leaves. A gain outside [gain_lo, gain_hi] is held at
// the bound and the other unknowns solved again with it. False when the system is degenerate
// (too few or collinear samples).
bool closed_form_illumination(const std::array<double, 20>& il, double sII, int terms,
                              double gain_lo, double gain_hi, Vec5* x, double* sse);

}  // namespace mother::tracker::detail
