// model/guided_pca.hpp — the paper's guided PCA: six articulatory parameters from the training
// postures (Revéret, Bailly & Badin 2000, §2.2), with missing points imputed, not dropped.
//
//   Eigen::MatrixXd X(34, model::kDims);          // one posture per row, NaN = missing value
//   model::GuidedPca pca;
//   std::string why;
//   if (!model::guided_pca(X, {}, &pca, &why)) die(why);
//   // pca.variance[k]: share of the total variance explained by parameter k (sum = pca.total)
//   Eigen::VectorXd p = model::fit_params(pca.mean, pca.basis, X.row(0).transpose());
//   Eigen::VectorXd x = pca.mean + pca.basis * p;  // 0 = the mean posture
//
// The steps, each a linear predictor of the whole 192-value data set (least-squares regression
// of every centred column on one score, then the residual goes to the next step):
//   1. PCA on LT's 3 coordinates → its first component's score = jaw opening;
//   2. PCA on the residual of the 30 lip points → first three scores = the lip parameters;
//   3. PCA on the residual LT coordinates → first score = jaw advance (the "second jaw
//      component": orthogonal to everything before by construction);
//   4. PCA on the whole residual → first score = "pharyngeal".
// Parameters are scaled to unit variance over the corpus; basis columns are mm per unit.
// The three lip components are labelled a posteriori from their loadings (protrusion = lips
// move forward, closing = the inner lip contours close, raising = the lips move up, the
// upper lip rising (the labiodental pattern)) and reordered so the parameter order is always
// parameter_names(). Signs: opening positive = LT down, protrusion = lips forward, closing =
// aperture shrinks, raising = lips up, advance = LT forward, pharyngeal = its largest-moving point
// goes up.
//
// Missing values: EM-style — start from column means, run the guided PCA, replace missing
// values by the 6-parameter reconstruction, repeat until the imputed values settle. A column
// missing in every posture cannot be imputed (refused with the point's name).
// Pitfalls: imputed values lie in the model's subspace, so heavy missingness flatters the
// explained variance (the report gives the count of imputed values beside it).
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "model/points.hpp"

namespace mother::model {

inline constexpr int kParams = 6;
enum Param { kJawOpening = 0, kLipProtrusion, kLipClosing, kLipRaising, kJawAdvance, kPharyngeal };
// "jaw_opening", "lip_protrusion", "lip_closing", "lip_raising", "jaw_advance", "pharyngeal".
const std::array<std::string, kParams>& parameter_names();

struct GuidedPcaOptions {
  int max_iterations = 300;    // EM imputation rounds, 1..10000 (no missing data: 1 round)
  double tolerance_mm = 1e-6;  // stop when no imputed value moves more than this, > 0
  bool check(std::string* why) const;
};

using Basis = Eigen::Matrix<double, kDims, kParams>;

struct GuidedPca {
  Eigen::VectorXd mean;                    // kDims, the mean posture (mm)
  Basis basis;                             // column k: mm per unit of parameter k
  std::array<double, kParams> scale{};     // std of each raw score over the corpus (mm)
  std::array<double, kParams> variance{};  // fraction of total variance, per parameter
  double total = 0;                        // sum of variance[]
  Eigen::MatrixXd params;                  // N × 6, per posture (unit variance, zero mean)
  Eigen::MatrixXd completed;               // N × kDims: data with missing values imputed
  int imputed_values = 0;                  // coordinates filled in by EM
  int iterations = 0;                      // EM rounds run
  std::array<int, 3> lip_rank{0, 1, 2};    // variance rank of the lip PC given each lip label
};

// X: N × kDims, NaN = missing. Needs N ≥ kParams + 1 postures (refuses fewer).
bool guided_pca(const Eigen::MatrixXd& X, const GuidedPcaOptions& options, GuidedPca* out,
                std::string* why);

// Least-squares parameters from the finite entries of x (kDims, NaN = missing), with a tiny
// ridge (`ridge` × |p|²) so a posture with few points stays well-posed.
Eigen::VectorXd fit_params(const Eigen::VectorXd& mean, const Basis& basis,
                           const Eigen::VectorXd& x, double ridge = 1e-6);

// A posteriori check that each parameter moves what its label says (used by tests/report).
struct LoadingCheck {
  std::string name;
  bool ok = false;
  std::string detail;  // the measured figures behind the verdict
};
std::vector<LoadingCheck> check_loadings(const Basis& basis);

// Per-point displacement (mm) of parameter k at +1: 64 norms.
std::array<double, kPoints> point_loadings(const Basis& basis, int k);

}  // namespace mother::model
