// model/label.cpp — naming a frame's 3D beads after a prior posture (declared in
// model/measure.hpp): non-rigid coherent point drift, then a gated one-to-one assignment.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "model/measure.hpp"

namespace mother::model {

std::vector<int> label_beads(const std::vector<Eigen::Vector3d>& q,
                             const std::array<Eigen::Vector3d, kBeads>& prior,
                             const std::array<bool, kBeads>& valid, const MeasureOptions& o,
                             std::array<Eigen::Vector3d, kBeads>* drifted) {
  if (drifted) *drifted = prior;
  std::vector<int> label(q.size(), -1);
  std::vector<int> ids;
  for (int b = 0; b < kBeads; ++b)
    if (valid[b]) ids.push_back(b);
  const int M = int(ids.size()), N = int(q.size());
  if (M == 0 || N == 0) return label;
  // Coherent point drift (Myronenko & Song 2010): the prior beads Y move by a smooth field
  // G·W (Gaussian kernel of width beta) toward the frame's beads X under a Gaussian mixture
  // with an outlier share. Between two postures the jaw moves the chin beads by up to ~15 mm,
  // more than the spacing of neighbouring beads, so nearest-neighbour labelling swaps them;
  // the smooth field moves whole regions together (the chin with the jaw, the lips' neighbours
  // with the lips) and keeps the neighbours' order.
  Eigen::MatrixXd Y(M, 3), X(N, 3);
  for (int i = 0; i < M; ++i) Y.row(i) = prior[ids[i]].transpose();
  for (int j = 0; j < N; ++j) X.row(j) = q[j].transpose();
  // The mixture's uniform outlier term is unit-dependent: work in coordinates of unit spread.
  const Eigen::RowVector3d mean = X.colwise().mean();
  const double scale = std::sqrt((X.rowwise() - mean).squaredNorm() / N) + 1e-9;
  X = (X.rowwise() - mean) / scale;
  Y = (Y.rowwise() - mean) / scale;
  const double beta = o.cpd_beta_mm / scale;
  Eigen::MatrixXd G(M, M);
  for (int i = 0; i < M; ++i)
    for (int k = 0; k < M; ++k)
      G(i, k) = std::exp(-(Y.row(i) - Y.row(k)).squaredNorm() / (2 * beta * beta));
  Eigen::MatrixXd W = Eigen::MatrixXd::Zero(M, 3), T = Y;
  double s2 = 0;
  for (int i = 0; i < M; ++i)
    for (int j = 0; j < N; ++j) s2 += (X.row(j) - Y.row(i)).squaredNorm();
  s2 /= 3.0 * M * N;
  const double w = o.cpd_outliers;
  Eigen::MatrixXd P(M, N);
  for (int it = 0; it < 80 && s2 > 1e-8; ++it) {
    const double c = std::pow(2 * M_PI * s2, 1.5) * w / (1 - w) * M / N;
    for (int j = 0; j < N; ++j) {
      double den = c;
      for (int i = 0; i < M; ++i)
        den += P(i, j) = std::exp(-(X.row(j) - T.row(i)).squaredNorm() / (2 * s2));
      P.col(j) /= den;
    }
    const Eigen::VectorXd P1 = P.rowwise().sum(), Pt1 = P.colwise().sum().transpose();
    const double Np = P1.sum();
    if (Np < 1e-9) break;
    Eigen::MatrixXd A = P1.asDiagonal() * G;
    A.diagonal().array() += o.cpd_lambda * s2;
    W = A.partialPivLu().solve(P * X - P1.asDiagonal() * Y);
    T = Y + G * W;
    double num = 0;
    for (int j = 0; j < N; ++j) num += Pt1(j) * X.row(j).squaredNorm();
    num += -2 * (P * X).cwiseProduct(T).sum() + (P1.asDiagonal() * T.rowwise().squaredNorm()).sum();
    const double ns2 = std::max(num / (3 * Np), 1e-8);
    const bool done = std::abs(ns2 - s2) < 1e-7;
    s2 = ns2;
    if (done) break;
  }
  if (drifted)
    for (int i = 0; i < M; ++i) (*drifted)[ids[i]] = (T.row(i) * scale + mean).transpose();
  // One-to-one by increasing distance to the drifted prior, within the gate; a bead nearly as
  // close to two prior beads (ratio test) stays unnamed rather than risk a swap.
  struct Cand {
    double d;
    int j, i;
  };
  std::vector<Cand> c;
  for (int j = 0; j < N; ++j)
    for (int i = 0; i < M; ++i) {
      const double d = scale * (X.row(j) - T.row(i)).norm();
      if (d < o.label_gate_mm) c.push_back({d, j, i});
    }
  std::sort(c.begin(), c.end(), [](const Cand& a, const Cand& b) { return a.d < b.d; });
  std::vector<bool> used(M);
  for (const Cand& k : c) {
    if (label[k.j] >= 0 || used[k.i]) continue;
    bool ambiguous = false;
    for (const Cand& r : c)
      if (r.j == k.j && r.i != k.i && !used[r.i] && r.d < k.d * o.label_ratio + 0.2)
        ambiguous = true;
    if (ambiguous) continue;
    label[k.j] = ids[k.i], used[k.i] = true;
  }
  return label;
}

std::vector<Bead3> beads_at_predictions(const std::vector<Blob>& direct,
                                        const std::vector<Blob>& mirror, const calib::Rig& rig,
                                        const std::array<Eigen::Vector3d, kBeads>& predicted,
                                        const std::array<bool, kBeads>& valid,
                                        const Eigen::Matrix4d& camera_from_head,
                                        const MeasureOptions& o, std::vector<int>* names) {
  // The nearest blob to a prediction, or −1 when none is within the gate or a second one is
  // nearly as close (then the bead is missing, not guessed).
  auto nearest = [&](const std::vector<Blob>& blobs, cv::Point2d p) {
    int best = -1;
    double d1 = o.predict_gate_px, d2 = 1e9;
    for (int k = 0; k < int(blobs.size()); ++k) {
      const double d = std::hypot(blobs[k].px.x - p.x, blobs[k].px.y - p.y);
      if (d < d1)
        d2 = d1, d1 = d, best = k;
      else if (d < d2)
        d2 = d;
    }
    return best >= 0 && d2 > o.label_ratio * d1 + 0.5 ? best : -1;
  };
  std::vector<Bead3> out;
  names->clear();
  std::vector<int> owner_d(direct.size(), -1), owner_m(mirror.size(), -1);
  std::vector<std::pair<int, int>> pick(kBeads, {-1, -1});
  for (int b = 0; b < kBeads; ++b) {
    if (!valid[b]) continue;
    const Eigen::Vector3d x = camera_from_head.topLeftCorner<3, 3>() * predicted[b] +
                              camera_from_head.topRightCorner<3, 1>();
    const calib::Rig::Projection pr = rig.project(x);
    if (!pr.direct_valid || !pr.mirror_valid) continue;
    const int i = nearest(direct, pr.direct), j = nearest(mirror, pr.mirror);
    // A blob near two predictions is nobody's (−2): it may be either, or both merged.
    if (i >= 0) owner_d[i] = owner_d[i] == -1 ? b : -2;
    if (j >= 0) owner_m[j] = owner_m[j] == -1 ? b : -2;
    pick[b] = {i, j};
  }
  for (int b = 0; b < kBeads; ++b) {
    const auto [i, j] = pick[b];
    if (i < 0 || j < 0 || owner_d[i] != b || owner_m[j] != b) continue;
    const calib::Rig::Triangulation t = rig.triangulate(direct[i].px, mirror[j].px);
    if (!t.ok || t.residual_px > o.max_residual_px) continue;
    out.push_back({t.x_in_camera, direct[i].px, mirror[j].px, t.residual_px});
    names->push_back(b);
  }
  return out;
}

}  // namespace mother::model
