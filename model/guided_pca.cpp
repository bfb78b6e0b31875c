#include "model/guided_pca.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

namespace mother::model {
namespace {

// Lip point index lists (see points.hpp for the layout of L01..L30).
std::vector<int> lip_range(int first, int last) {  // L-numbers, inclusive
  std::vector<int> v;
  for (int i = first; i <= last; ++i) v.push_back(kFirstLip + i - 1);
  return v;
}
const std::vector<int>& upper_lip() {
  static const std::vector<int> v = [] {
    std::vector<int> a = lip_range(3, 9), b = lip_range(15, 19), c = lip_range(25, 27);
    a.insert(a.end(), b.begin(), b.end());
    a.insert(a.end(), c.begin(), c.end());
    return a;
  }();
  return v;
}
const std::vector<int>& lower_lip() {
  static const std::vector<int> v = [] {
    std::vector<int> a = lip_range(10, 14), b = lip_range(20, 24), c = lip_range(28, 30);
    a.insert(a.end(), b.begin(), b.end());
    a.insert(a.end(), c.begin(), c.end());
    return a;
  }();
  return v;
}
constexpr int kL17 = kFirstLip + 16, kL22 = kFirstLip + 21;

Eigen::Vector3d disp(const Eigen::VectorXd& b, int i) { return b.segment<3>(3 * i); }

// First principal direction of the columns [c0, c0+n) of R (rows = observations, centred).
Eigen::VectorXd first_pcs(const Eigen::MatrixXd& R, int c0, int n, int k, Eigen::MatrixXd* vecs) {
  Eigen::MatrixXd S = R.middleCols(c0, n);
  Eigen::MatrixXd C = S.transpose() * S;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(C);
  // Eigen sorts ascending: take the last k, largest first.
  *vecs = Eigen::MatrixXd(n, k);
  Eigen::VectorXd vals(k);
  for (int j = 0; j < k; ++j) {
    vecs->col(j) = es.eigenvectors().col(n - 1 - j);
    vals(j) = es.eigenvalues()(n - 1 - j);
  }
  return vals;
}

// Regresses every column of R on score s (least squares), removes the prediction, returns the
// loading (kDims). s must be non-zero.
Eigen::VectorXd regress_out(Eigen::MatrixXd* R, const Eigen::VectorXd& s) {
  const double ss = s.squaredNorm();
  Eigen::VectorXd b = R->transpose() * s / ss;
  *R -= s * b.transpose();
  return b;
}

double lip_rms(const Eigen::VectorXd& b) {
  double s = 0;
  for (int i = kFirstLip; i < kUT; ++i) s += disp(b, i).squaredNorm();
  return std::sqrt(s / kLipPoints);
}
Eigen::Vector3d mean_disp(const Eigen::VectorXd& b, const std::vector<int>& idx) {
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (int i : idx) m += disp(b, i);
  return m / double(idx.size());
}

// How well lip component b fits each lip label (protrusion, closing, raising): unit-free.
std::array<double, 3> lip_features(const Eigen::VectorXd& b) {
  const double rms = std::max(lip_rms(b), 1e-12);
  const Eigen::Vector3d up = mean_disp(b, upper_lip()), lo = mean_disp(b, lower_lip());
  const Eigen::Vector3d all = (up + lo) / 2;
  const double protr = std::abs(all.x()) / rms;
  // Closing: the lips move toward each other (upper down, lower up, by similar amounts).
  const double close = std::max(0.0, -up.z() * lo.z()) / (rms * rms) * 4;
  // Raising: both lips go the same way vertically (up, once signs are fixed).
  const double raise =
      std::max(0.0, up.z() * lo.z()) / (rms * rms) * 4 + std::abs(up.z() + lo.z()) / (2 * rms);
  return {protr, close, raise};
}

void fix_signs(Basis* B, Eigen::MatrixXd* scores, const Eigen::VectorXd& mean) {
  auto flip = [&](int k) {
    B->col(k) *= -1;
    scores->col(k) *= -1;
  };
  if (disp(B->col(kJawOpening), kLT).z() > 0) flip(kJawOpening);
  if (mean_disp(B->col(kLipProtrusion), upper_lip()).x() +
          mean_disp(B->col(kLipProtrusion), lower_lip()).x() <
      0)
    flip(kLipProtrusion);
  {
    const Eigen::VectorXd b = B->col(kLipClosing);
    if (disp(b, kL17).z() - disp(b, kL22).z() > 0) flip(kLipClosing);
  }
  if (mean_disp(B->col(kLipRaising), lower_lip()).z() +
          mean_disp(B->col(kLipRaising), upper_lip()).z() <
      0)
    flip(kLipRaising);
  if (disp(B->col(kJawAdvance), kLT).x() < 0) flip(kJawAdvance);
  {
    const auto l = point_loadings(*B, kPharyngeal);
    const int top = int(std::max_element(l.begin(), l.end()) - l.begin());
    if (disp(B->col(kPharyngeal), top).z() < 0) flip(kPharyngeal);
  }
  (void)mean;
}

// One pass of the guided PCA on complete data. Fills mean, basis, scale, variance, params.
void guided_once(const Eigen::MatrixXd& X, GuidedPca* g) {
  const int N = int(X.rows());
  g->mean = X.colwise().mean().transpose();
  Eigen::MatrixXd R = X.rowwise() - g->mean.transpose();
  const double total = R.squaredNorm();
  Eigen::MatrixXd scores(N, kParams);
  Basis raw;
  std::array<double, kParams> var{};
  auto step = [&](int slot, const Eigen::VectorXd& s) {
    const double before = R.squaredNorm();
    if (s.squaredNorm() < 1e-18) {  // degenerate corpus: nothing left to explain
      scores.col(slot).setZero();
      raw.col(slot).setZero();
      var[slot] = 0;
      return;
    }
    raw.col(slot) = regress_out(&R, s);
    scores.col(slot) = s;
    var[slot] = total > 0 ? (before - R.squaredNorm()) / total : 0;
  };
  Eigen::MatrixXd v;
  // 1. jaw opening: first PC of LT.
  first_pcs(R, 3 * kLT, 3, 1, &v);
  step(kJawOpening, R.middleCols(3 * kLT, 3) * v.col(0));
  // 2. three lip components of the residual lips.
  first_pcs(R, 3 * kFirstLip, 3 * kLipPoints, 3, &v);
  Eigen::MatrixXd lip_scores = R.middleCols(3 * kFirstLip, 3 * kLipPoints) * v;
  // Lip scores are orthogonal to each other (PCA) and to s1 (R ⟂ s1), so the order in which
  // they are regressed out does not change what each explains: label first, then regress.
  Basis tmp_basis = Basis::Zero();
  for (int j = 0; j < 3; ++j) {
    const double ss = lip_scores.col(j).squaredNorm();
    if (ss > 1e-18) tmp_basis.col(j) = R.transpose() * lip_scores.col(j) / ss;
  }
  std::array<int, 3> perm{0, 1, 2}, best = perm;
  double best_score = -1;
  std::array<std::array<double, 3>, 3> f;
  for (int j = 0; j < 3; ++j) f[j] = lip_features(tmp_basis.col(j));
  do {  // perm[label] = rank; prefer the variance order on ties (first permutation tried)
    double sc = 0;
    for (int l = 0; l < 3; ++l) sc += f[perm[l]][l];
    if (sc > best_score + 1e-9) best_score = sc, best = perm;
  } while (std::next_permutation(perm.begin(), perm.end()));
  g->lip_rank = best;
  for (int l = 0; l < 3; ++l) step(kLipProtrusion + l, lip_scores.col(best[l]));
  // 3. jaw advance: first PC of the residual LT.
  first_pcs(R, 3 * kLT, 3, 1, &v);
  step(kJawAdvance, R.middleCols(3 * kLT, 3) * v.col(0));
  // 4. pharyngeal: first PC of the whole residual.
  first_pcs(R, 0, kDims, 1, &v);
  step(kPharyngeal, R * v.col(0));

  // Unit variance parameters: p = s / std(s), basis = raw · std(s).
  for (int k = 0; k < kParams; ++k) {
    const double sd = std::sqrt(scores.col(k).squaredNorm() / std::max(1, N - 1));
    g->scale[k] = sd;
    g->basis.col(k) = raw.col(k) * sd;
    scores.col(k) /= sd > 0 ? sd : 1;
  }
  g->variance = var;
  g->total = std::accumulate(var.begin(), var.end(), 0.0);
  fix_signs(&g->basis, &scores, g->mean);
  g->params = scores;
}

}  // namespace

const std::array<std::string, kParams>& parameter_names() {
  static const std::array<std::string, kParams> n = {"jaw_opening", "lip_protrusion", "lip_closing",
                                                     "lip_raising", "jaw_advance",    "pharyngeal"};
  return n;
}

bool GuidedPcaOptions::check(std::string* why) const {
  if (max_iterations < 1 || max_iterations > 10000) {
    if (why) *why = "max_iterations must be in [1, 10000]";
    return false;
  }
  if (!(tolerance_mm > 0)) {
    if (why) *why = "tolerance_mm must be > 0";
    return false;
  }
  return true;
}

std::array<double, kPoints> point_loadings(const Basis& basis, int k) {
  std::array<double, kPoints> l{};
  for (int i = 0; i < kPoints; ++i) l[i] = basis.col(k).segment<3>(3 * i).norm();
  return l;
}

bool guided_pca(const Eigen::MatrixXd& X, const GuidedPcaOptions& options, GuidedPca* out,
                std::string* why) {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!options.check(why)) return false;
  if (X.cols() != kDims) return fail("guided PCA: need 192 values per posture");
  const int N = int(X.rows());
  if (N < kParams + 1)
    return fail("guided PCA: " + std::to_string(N) + " postures, need at least " +
                std::to_string(kParams + 1) + " for 6 components");
  // Initial fill: column means of the observed values.
  Eigen::MatrixXd Y = X;
  std::vector<std::pair<int, int>> missing;
  for (int c = 0; c < kDims; ++c) {
    double s = 0;
    int n = 0;
    for (int r = 0; r < N; ++r)
      if (std::isfinite(X(r, c))) s += X(r, c), ++n;
    if (n == 0)
      return fail("guided PCA: point " + point_names()[c / 3] + " is missing in every posture");
    for (int r = 0; r < N; ++r)
      if (!std::isfinite(X(r, c))) Y(r, c) = s / n, missing.push_back({r, c});
  }
  GuidedPca g;
  int it = 0;
  for (;;) {
    guided_once(Y, &g);
    ++it;
    if (missing.empty() || it >= options.max_iterations) break;
    const Eigen::MatrixXd rec = (g.params * g.basis.transpose()).rowwise() + g.mean.transpose();
    double change = 0;
    for (auto [r, c] : missing) {
      change = std::max(change, std::abs(rec(r, c) - Y(r, c)));
      Y(r, c) = rec(r, c);
    }
    if (change < options.tolerance_mm) break;
  }
  g.completed = Y;
  g.imputed_values = int(missing.size());
  g.iterations = it;
  *out = std::move(g);
  return true;
}

Eigen::VectorXd fit_params(const Eigen::VectorXd& mean, const Basis& basis,
                           const Eigen::VectorXd& x, double ridge) {
  Eigen::Matrix<double, kParams, kParams> A =
      ridge * Eigen::Matrix<double, kParams, kParams>::Identity();
  Eigen::Matrix<double, kParams, 1> b = Eigen::Matrix<double, kParams, 1>::Zero();
  for (int c = 0; c < kDims; ++c) {
    if (!std::isfinite(x(c))) continue;
    const auto row = basis.row(c);
    A += row.transpose() * row;
    b += row.transpose() * (x(c) - mean(c));
  }
  return A.ldlt().solve(b);
}

std::vector<LoadingCheck> check_loadings(const Basis& B) {
  std::vector<LoadingCheck> out;
  auto add = [&](int k, bool ok, const std::string& d) {
    out.push_back({parameter_names()[k], ok, d});
  };
  auto fmt = [](double v) {
    std::ostringstream o;
    o.precision(3);
    o << v;
    return o.str();
  };
  auto rank_of = [&](int k, int point) {  // 0 = largest displacement
    const auto l = point_loadings(B, k);
    int r = 0;
    for (double v : l) r += v > l[point];
    return r;
  };
  {  // jaw opening: LT moves at least half as much as the largest mover, downward; lower lip moves
     // more than upper
    const Eigen::VectorXd b = B.col(kJawOpening);
    const int r = rank_of(kJawOpening, kLT);
    const auto l = point_loadings(B, kJawOpening);
    const double top = *std::max_element(l.begin(), l.end());
    const double lo = mean_disp(b, lower_lip()).norm(), up = mean_disp(b, upper_lip()).norm();
    add(kJawOpening, l[kLT] >= 0.5 * top && disp(b, kLT).z() < 0 && lo > up,
        "LT rank " + std::to_string(r) + ", LT dz " + fmt(disp(b, kLT).z()) +
            " mm, lower/upper lip " + fmt(lo) + "/" + fmt(up) + " mm");
  }
  {  // protrusion: lips move mostly forward
    const Eigen::VectorXd b = B.col(kLipProtrusion);
    double sx = 0, s = 0;
    for (int i = kFirstLip; i < kUT; ++i)
      sx += std::pow(disp(b, i).x(), 2), s += disp(b, i).squaredNorm();
    const double fx = s > 0 ? sx / s : 0;
    const double mx = (mean_disp(b, upper_lip()).x() + mean_disp(b, lower_lip()).x()) / 2;
    add(kLipProtrusion, fx > 0.5 && mx > 0,
        "lip motion along x " + fmt(100 * fx) + " %, mean dx " + fmt(mx) + " mm");
  }
  {  // closing: the inner contours approach each other by a large share of the lips' motion
    const Eigen::VectorXd b = B.col(kLipClosing);
    const double da = disp(b, kL17).z() - disp(b, kL22).z();
    const double rms = lip_rms(b);
    add(kLipClosing, da < 0 && std::abs(da) > 0.5 * rms,
        "aperture change " + fmt(da) + " mm vs lip RMS " + fmt(rms) + " mm");
  }
  {  // raising: the lips move up (the upper lip rises, the mean lip motion is mostly upward);
     // unlike closing, where the upper lip comes down to meet the lower one
    const Eigen::VectorXd b = B.col(kLipRaising);
    const Eigen::Vector3d lo = mean_disp(b, lower_lip()), up = mean_disp(b, upper_lip());
    const Eigen::Vector3d all = (lo + up) / 2;
    add(kLipRaising, all.z() > 0 && up.z() > 0 && all.z() > std::abs(all.x()),
        "mean lip d = (" + fmt(all.x()) + ", " + fmt(all.y()) + ", " + fmt(all.z()) +
            ") mm, upper dz " + fmt(up.z()) + ", lower dz " + fmt(lo.z()));
  }
  {  // advance: LT moves forward more than vertically
    const Eigen::Vector3d d = disp(B.col(kJawAdvance), kLT);
    add(kJawAdvance, d.x() > 0 && std::abs(d.x()) > std::abs(d.z()),
        "LT d = (" + fmt(d.x()) + ", " + fmt(d.y()) + ", " + fmt(d.z()) + ") mm");
  }
  {  // pharyngeal ("labelled a posteriori", as the paper has it): not a lip gesture — the skin
     // beads carry a larger share of its motion than of any lip parameter's. Why not "its
     // largest mover is a bead": on the corpus truth its three largest movers are B13, L02, L01
     // within 7 % (0.57, 0.55, 0.53 mm) and the lips carry 73 % of its squared motion, so a
     // lip corner measured 3 % high took the top place; the beads' share (truth 27 %, the lip
     // parameters 4–11 %) is what sets it apart.
    auto bead_share = [&](int k) {
      double beads = 0, all = 0;
      for (int i = 0; i < kPoints; ++i) {
        const double d2 = disp(B.col(k), i).squaredNorm();
        all += d2;
        if (point_group(i) == PointGroup::kBead) beads += d2;
      }
      return all > 0 ? beads / all : 0.0;
    };
    const double own = bead_share(kPharyngeal);
    const double lips =
        std::max({bead_share(kLipProtrusion), bead_share(kLipClosing), bead_share(kLipRaising)});
    const auto l = point_loadings(B, kPharyngeal);
    const int top = int(std::max_element(l.begin(), l.end()) - l.begin());
    add(kPharyngeal, own > lips,
        "skin beads' share of its motion " + fmt(100 * own) + " % vs at most " + fmt(100 * lips) +
            " % in the lip parameters; largest mover " + point_names()[top] + " (" + fmt(l[top]) +
            " mm)");
  }
  return out;
}

}  // namespace mother::model
