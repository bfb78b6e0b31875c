// tracker/fitter_batch.hpp — internal to tracker/fitter.cpp: the structure-of-arrays batches of
// held surface samples and the vectorised kernels that re-project them and fill Jacobian rows.
//
//   detail::Batch b; b.reserve(n); ... fill kX0, kB, kGrey ...; b.n = n;
//   detail::project_batch(&b, args, /*jacobian=*/true);   // kPx, kOk, kJp, kXh
//   detail::jacobian_batch(&b, jargs, terms);               // 14 + terms columns (kGx, kSw)
//
// The kernels are plain loops over float arrays, compiled twice (portable and AVX2+FMA) and
// picked at run time. Pitfall: a sample behind the view gets a meaningless pixel; its depth in
// kOk (used only when > 1e-3 mm) is what rejects it — no branch in the loop, or it would not
// vectorise.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace mother::tracker::detail {

// The geometry of a surface sample as a linear function of the parameters: x_head = x0 + B p
// (the bary-weighted mesh basis). Filled the first time the synthesis reports the sample (its
// index is stable), so a synthesis costs no per-sample basis products afterwards.
struct SampleGeometry {
  float x0[3];
  float B[18];      // row-major 3 × 6
  float rigid;      // 1 where B is zero (the sample moves with the skull only), else 0
  float normal[3];  // unit surface normal, head frame, of the mean mesh (bary-interpolated)
  bool ready = false;
};

// Structure-of-arrays fields of a batch of held samples (one level, one view): the geometry
// (x0, B row-major), the synthetic grey, then per-accumulation scratch.
enum Field : int {
  kX0 = 0,      // 3
  kB = 3,       // 18
  kGrey = 21,   // 1
  kWt = 22,     // 1: sqrt of the sample's weight in the cost (see FrameFitter::synthesise)
  kArt = 23,    // 1: 1 where the sample moves with the parameters (articulated), else 0
  kShade = 24,  // 3: the illumination basis b (FrameFitter: prediction = s · (g + c·b) + o)
  kPx = 27,     // 2: pixel (level scale applied)
  kOk = 29,     // 1: view-frame depth (the sample is used only when > 1e-3 mm)
  kJp = 30,     // 6: d(px)/d(xv), row-major 2 × 3
  kXh = 36,     // 3: x_head
  kGx = 39,     // 2: sw · ∇I (level pixels → full-frame pixels)
  kSw = 41,     // 1: sqrt of (Huber weight × sample weight) (0: sample unused)
  kFields = 42  // then the 17 Jacobian columns, then the weighted residuals
};
constexpr int kHeld = kShade + 3;  // fields 0..kHeld-1 are held from the synthesis
// Jacobian columns: p (6), ω (3), v (3), then the view's illumination: gain, offset and the
// shading coefficients c in use (0, 2 or 3 of them: kGeomCols + 2 + terms columns filled; the
// batch has room for all 17).
constexpr int kGeomCols = 12;
constexpr int kCols = 17;

struct Batch {
  int n = 0, cap = 0;
  std::vector<float> f;  // (kFields + kCols + 1) × cap
  float* at(int field) { return f.data() + std::size_t(field) * std::size_t(cap); }
  float* col(int k) { return at(kFields + k); }
  float* res() { return at(kFields + kCols); }
  void reserve(int want) {
    if (want <= cap) return;
    // Fields cap floats apart: an odd number of 64-byte lines, so that the fields one sample
    // touches (up to 60) fall in distinct L1 sets. A stride of a multiple of 4 KiB (6144
    // samples) put them all in one set and made a synthesis' write-out 3× slower.
    cap = (want + 15) & ~15;
    if ((cap / 16) % 2 == 0) cap += 16;
    f.assign(std::size_t(kFields + kCols + 1) * std::size_t(cap), 0.f);
  }
};

struct ProjectArgs {
  float p[6];
  float Rv[9], tv[3];  // view_from_head, row-major
  float fx, fy, cx, cy, k1, k2, p1, p2, k3;
  float scale;  // level pixels per full-frame pixel
};

struct JacobianArgs {
  float Rv[9];  // view_from_head rotation, row-major
  float R[9];   // camera_from_head rotation, row-major
  float tp[3];  // camera_from_head translation − pivot (camera frame)
};

// x_head = x0 + B p, its view-frame point, pixel (level scale) and, with jacobian, d(px)/d(xv)
// and x_head.
void project_batch(Batch* b, const ProjectArgs& a, bool jacobian);
// The 14 + shade_terms (0, 2 or 3) sqrt-weighted Jacobian columns from the stored gradients
// (kGx, kSw, kJp, kXh, kGrey, kShade); the other columns are left as they are.
void jacobian_batch(Batch* b, const JacobianArgs& a, int shade_terms);

// Adds a view's JᵀJ and Jᵀr over the batch's first NC Jacobian columns (12 geometric, gain,
// offset, then NC − 14 shading terms; JᵀJ in float by one rank update, summed in double) to the
// normal equations *H, *b: the geometric block is shared, the view's illumination block starts
// at row/column gi. Templated on NC so that the default gain + offset multiplies 14 columns.
template <int NC, typename MatH, typename VecB>
void add_normal(Batch* bt, int gi, MatH* H, VecB* b) {
  constexpr int kI = NC - kGeomCols;
  const Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, NC>, 0, Eigen::OuterStride<>> Jm(
      bt->col(0), bt->n, NC, Eigen::OuterStride<>(bt->cap));
  const Eigen::Map<const Eigen::VectorXf> rm(bt->res(), bt->n);
  Eigen::Matrix<float, NC, NC> Hvf = Eigen::Matrix<float, NC, NC>::Zero();
  Hvf.template selfadjointView<Eigen::Lower>().rankUpdate(Jm.transpose());
  const Eigen::Matrix<float, NC, 1> bvf = Jm.transpose() * rm;
  Eigen::Matrix<double, NC, NC> Hv = Hvf.template cast<double>();
  Hv.template triangularView<Eigen::StrictlyUpper>() = Hv.transpose();
  const Eigen::Matrix<double, NC, 1> bv = bvf.template cast<double>();
  H->template topLeftCorner<kGeomCols, kGeomCols>() +=
      Hv.template topLeftCorner<kGeomCols, kGeomCols>();
  H->template block<kGeomCols, kI>(0, gi) += Hv.template block<kGeomCols, kI>(0, kGeomCols);
  H->template block<kI, kGeomCols>(gi, 0) += Hv.template block<kI, kGeomCols>(kGeomCols, 0);
  H->template block<kI, kI>(gi, gi) += Hv.template block<kI, kI>(kGeomCols, kGeomCols);
  b->template head<kGeomCols>() += bv.template head<kGeomCols>();
  b->template segment<kI>(gi) += bv.template tail<kI>();
}

}  // namespace mother::tracker::detail
