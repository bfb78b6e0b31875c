// model/label.cpp — consistent bead names over a corpus (model/label.hpp): candidate pairs,
// growing-gate naming with a smooth deformation, the jaw's rigid motion, propagation between
// postures.
#include "model/label.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

namespace mother::model {
namespace {

using Positions = std::array<Eigen::Vector3d, kBeads>;

// Large motions (a wide-open jaw, far from any named posture) leave the chin beads beyond the
// gates. The mandible is rigid: among the unnamed moving beads and the free candidates, the
// rigid motion that brings the most beads within half the gate of a candidate (hypotheses from
// bead triplets whose candidates — within 4 gates — keep their mutual distances within 1.5 mm)
// moves those beads' predictions. Needs 4 beads agreeing; otherwise nothing moves.
void jaw_hypothesis(const std::vector<BeadCandidate>& c, const std::vector<bool>& used,
                    const std::array<bool, kBeads>& valid, const std::vector<bool>& rigid,
                    const std::array<int, kBeads>& name, const MeasureOptions& o, Positions* p) {
  std::vector<int> beads, free;
  for (int b = 0; b < kBeads; ++b)
    if (valid[b] && !rigid[b] && name[b] < 0) beads.push_back(b);
  for (int j = 0; j < int(c.size()); ++j)
    if (!used[j]) free.push_back(j);
  const int nb = int(beads.size());
  if (nb < 4 || free.size() < 4) return;
  const double reach = 4 * o.label_gate_mm, tol = 1.5, inl = 0.5 * o.label_gate_mm;
  std::vector<std::vector<int>> near(nb);
  for (int i = 0; i < nb; ++i)
    for (int j : free)
      if ((c[j].x_in_head - (*p)[beads[i]]).norm() < reach) near[i].push_back(j);
  int best_n = 3;
  Eigen::Matrix4d best = Eigen::Matrix4d::Identity();
  bool found = false;
  auto score = [&](const Eigen::Matrix4d& T) {
    int n = 0;
    for (int i = 0; i < nb; ++i) {
      const Eigen::Vector3d x = T.topLeftCorner<3, 3>() * (*p)[beads[i]] + T.topRightCorner<3, 1>();
      for (int j : near[i])
        if ((c[j].x_in_head - x).norm() < inl) {
          ++n;
          break;
        }
    }
    return n;
  };
  for (int a = 0; a < nb; ++a)
    for (int b = a + 1; b < nb; ++b)
      for (int d = b + 1; d < nb; ++d) {
        const Eigen::Vector3d &A = (*p)[beads[a]], &B = (*p)[beads[b]], &D = (*p)[beads[d]];
        for (int ja : near[a])
          for (int jb : near[b]) {
            if (jb == ja ||
                std::abs((c[ja].x_in_head - c[jb].x_in_head).norm() - (A - B).norm()) > tol)
              continue;
            for (int jd : near[d]) {
              if (jd == ja || jd == jb ||
                  std::abs((c[ja].x_in_head - c[jd].x_in_head).norm() - (A - D).norm()) > tol ||
                  std::abs((c[jb].x_in_head - c[jd].x_in_head).norm() - (B - D).norm()) > tol)
                continue;
              const Eigen::Matrix4d T =
                  fit_rigid({A, B, D}, {c[ja].x_in_head, c[jb].x_in_head, c[jd].x_in_head});
              const int n = score(T);
              if (n > best_n) best_n = n, best = T, found = true;
            }
          }
      }
  if (!found) return;
  // Only the beads the motion brings onto a candidate move: the others (lip beads, which the
  // lips carry, not the jaw) keep their predictions.
  for (int i = 0; i < nb; ++i) {
    const Eigen::Vector3d x =
        best.topLeftCorner<3, 3>() * (*p)[beads[i]] + best.topRightCorner<3, 1>();
    for (int j : near[i])
      if ((c[j].x_in_head - x).norm() < inl) {
        (*p)[beads[i]] = x;
        break;
      }
  }
}

// Robust distance from a frame's candidates to a named frame's positions: the mean of the
// smallest 60 % of the nearest-bead distances (ghost pairs and stray blobs fall in the rest),
// each clipped at 10 mm.
double frame_distance(const std::vector<BeadCandidate>& c, const Positions& p,
                      const std::array<bool, kBeads>& valid) {
  if (c.empty()) return std::numeric_limits<double>::infinity();
  std::vector<double> d;
  for (const BeadCandidate& k : c) {
    double m = 10;
    for (int b = 0; b < kBeads; ++b)
      if (valid[b]) m = std::min(m, (k.x_in_head - p[b]).norm());
    d.push_back(m);
  }
  std::sort(d.begin(), d.end());
  const size_t n = std::max<size_t>(1, d.size() * 6 / 10);
  double s = 0;
  for (size_t i = 0; i < n; ++i) s += d[i];
  return s / n;
}

// See label_frame (label.hpp). For a named bead b on candidate k and a mirror-only bead q at
// the calibration's offset δ from it: q's predicted mirror image with b at k ("keep") should
// land on some mirror blob; and if, with b elsewhere on its direct ray (depth t), q's image
// lands on k's own mirror blob ("the blob is q's"), b is the ghost of that pair: moved to the
// sibling candidate at that depth when there is one, else refused.
void resolve_mirror_ghosts(const std::vector<BeadCandidate>& c, const HeadBeads& ref,
                           const calib::Rig& rig, const Eigen::Matrix4d& cfh,
                           const MeasureOptions& o, std::array<int, kBeads>* name) {
  const Eigen::Matrix3d R = cfh.topLeftCorner<3, 3>();
  const Eigen::Vector3d T = cfh.topRightCorner<3, 1>();
  auto mirror_of = [&](const Eigen::Vector3d& x_in_head, cv::Point2d* px) {
    const calib::Rig::Projection pr = rig.project(R * x_in_head + T);
    *px = pr.mirror;
    return pr.mirror_valid;
  };
  std::vector<cv::Point2d> blobs;  // every mirror blob some candidate uses
  {
    std::vector<int> seen;
    for (const BeadCandidate& k : c)
      if (std::find(seen.begin(), seen.end(), k.mirror) == seen.end())
        seen.push_back(k.mirror), blobs.push_back(k.mirror_px);
  }
  const double f = rig.K(0, 0);
  for (int b = 0; b < kBeads; ++b) {
    const int k = (*name)[b];
    if (k < 0 || !ref.valid[b]) continue;
    const Eigen::Vector3d xc = R * c[k].x_in_head + T;
    const double tol = 0.5 * f * o.bead_diameter_mm / rig.reflect(xc).z();
    const Eigen::Vector3d ray = R.transpose() * xc.normalized();  // direct ray, head frame
    bool ghost = false;
    double ghost_t = 0, ghost_err = 1e9;
    double keep_err = 1e9;
    for (const Eigen::Vector3d& q : ref.mirror_only) {
      const Eigen::Vector3d delta = q - ref.x[b];
      if (delta.norm() > 30) continue;
      cv::Point2d u;
      if (!mirror_of(c[k].x_in_head + delta, &u)) continue;
      double ek = 1e9;
      for (const cv::Point2d& m : blobs)
        if (cv::norm(m - c[k].mirror_px) > 0.5) ek = std::min(ek, cv::norm(m - u));
      // The depth along b's direct ray that puts q's image on k's mirror blob.
      double bt = 0, be = 1e9;
      for (double t = -10; t <= 10; t += 0.25) {
        if (!mirror_of(c[k].x_in_head + t * ray + delta, &u)) continue;
        const double e = cv::norm(u - c[k].mirror_px);
        if (e < be) be = e, bt = t;
      }
      if (be < tol && std::abs(bt) > 0.3 * o.bead_diameter_mm && be < ghost_err)
        ghost = true, ghost_t = bt, ghost_err = be, keep_err = ek;
      else if (!ghost)
        keep_err = std::min(keep_err, ek);
    }
    if (!ghost) continue;
    // The ghost's real pair: the same direct blob, another free mirror blob, at depth ghost_t.
    const double px_per_mm = tol / (0.5 * o.bead_diameter_mm);
    int to = -1;
    double sib_err = tol;  // no such pair: b's own mirror blob is not seen (merged, hidden)
    for (int j = 0; j < int(c.size()); ++j) {
      if (j == k || c[j].direct != c[k].direct || c[j].mirror == c[k].mirror) continue;
      bool claimed = false;
      for (int q = 0; q < kBeads && !claimed; ++q)
        claimed = (*name)[q] >= 0 && c[(*name)[q]].mirror == c[j].mirror;
      const double e = px_per_mm * (c[j].x_in_head - (c[k].x_in_head + ghost_t * ray)).norm();
      if (!claimed && e < sib_err) sib_err = e, to = j;
    }
    const double alt_err = ghost_err + sib_err;
    if (to >= 0 && 2 * alt_err < keep_err)
      (*name)[b] = to;  // the swap: b on its own blob, q on the one b had
    else if (!(keep_err < tol && 2 * keep_err < alt_err))
      (*name)[b] = -1;  // which blob is whose is not clear: b is missing here
  }
}

}  // namespace

std::vector<BeadCandidate> bead_candidates(const std::vector<Blob>& d, const std::vector<Blob>& m,
                                           const calib::Rig& rig, const Eigen::Matrix4d& hfc,
                                           const MeasureOptions& o) {
  std::vector<BeadCandidate> out;
  for (int i = 0; i < int(d.size()); ++i)
    for (int j = 0; j < int(m.size()); ++j) {
      if (std::abs(d[i].px.y - m[j].px.y) > 0.5 * rig.image_size.height) continue;
      const calib::Rig::Triangulation t = rig.triangulate(d[i].px, m[j].px);
      if (!t.ok || t.residual_px >= o.max_residual_px) continue;
      const Eigen::Vector3d x =
          hfc.topLeftCorner<3, 3>() * t.x_in_camera + hfc.topRightCorner<3, 1>();
      out.push_back({i, j, x, t.residual_px, d[i].px, m[j].px});
    }
  return out;
}

std::array<int, kBeads> label_frame(const std::vector<BeadCandidate>& c, const Positions& prior,
                                    const std::array<bool, kBeads>& valid,
                                    const std::vector<bool>& rigid, const MeasureOptions& o,
                                    Positions* predicted, const calib::Rig* rig,
                                    const Eigen::Matrix4d& cfh, const HeadBeads* ref) {
  std::array<int, kBeads> name;
  name.fill(-1);
  const int N = int(c.size());
  std::vector<bool> used(N, false);
  // Blobs already claimed in each view (a blob is one bead).
  auto blob_free = [&](int j) {
    for (int b = 0; b < kBeads; ++b)
      if (name[b] >= 0 && (c[name[b]].direct == c[j].direct || c[name[b]].mirror == c[j].mirror))
        return false;
    return true;
  };
  // Each unnamed bead's prediction: its prior moved by the Gaussian-weighted mean displacement
  // of the beads named so far (a smooth, bounded deformation: never farther than the named
  // neighbours moved), shrunk toward no motion where no named bead is near.
  Positions p = prior;
  bool prior_moved = false;
  const double s2 = 2 * o.label_sigma_mm * o.label_sigma_mm;
  auto predict = [&] {
    for (int b = 0; b < kBeads; ++b) {
      if (!valid[b] || name[b] >= 0 || rigid[b]) continue;
      // The named neighbours' motion, as a weighted rigid motion when at least three carry
      // weight (it turns with the jaw, so it extrapolates along the mandible), else their mean
      // displacement.
      std::vector<double> g;
      std::vector<int> ks;
      double w = 0;
      Eigen::Vector3d ca = Eigen::Vector3d::Zero(), cb = Eigen::Vector3d::Zero();
      for (int k = 0; k < kBeads; ++k) {
        if (name[k] < 0) continue;
        const double gk = std::exp(-(prior[b] - prior[k]).squaredNorm() / s2);
        if (gk < 1e-3) continue;
        g.push_back(gk), ks.push_back(k), w += gk;
        ca += gk * prior[k], cb += gk * c[name[k]].x_in_head;
      }
      if (ks.empty() || prior_moved) continue;
      ca /= w, cb /= w;
      const double strong = std::count_if(g.begin(), g.end(), [](double v) { return v > 0.1; });
      if (strong >= 3) {
        Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
        for (size_t i = 0; i < ks.size(); ++i)
          H += g[i] * (prior[ks[i]] - ca) * (c[name[ks[i]]].x_in_head - cb).transpose();
        Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
        Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
        if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0) D(2, 2) = -1;
        const Eigen::Matrix3d R = svd.matrixV() * D * svd.matrixU().transpose();
        p[b] = cb + R * (prior[b] - ca);
      } else {
        p[b] = prior[b] + (cb - ca) * w / (w + 0.05);
      }
    }
  };
  // Growing gates: the unambiguous near matches first, then the deformation they imply brings
  // the others' predictions closer before the gate widens. Then, if beads are left, the jaw's
  // rigid motion (see jaw_hypothesis) moves their predictions, and the gates are run again.
  for (int round = 0; round < 2; ++round)
    for (const double share : {0.3, 0.5, 0.75, 1.0}) {
      if (round == 1 && share == 0.3) {
        predict();
        jaw_hypothesis(c, used, valid, rigid, name, o, &p);
        prior_moved = true;
      }
      const double gate = share * o.label_gate_mm;
      for (bool more = true; more;) {
        more = false;
        predict();
        std::array<int, kBeads> want;
        want.fill(-1);
        std::vector<int> wanted_by(N, 0);
        for (int b = 0; b < kBeads; ++b) {
          if (!valid[b] || name[b] >= 0) continue;
          int j1 = -1;
          double d1 = 1e9, d2 = 1e9;
          for (int j = 0; j < N; ++j) {
            if (used[j]) continue;
            const double d = (c[j].x_in_head - p[b]).norm();
            if (d < d1)
              d2 = d1, d1 = d, j1 = j;
            else if (d < d2)
              d2 = d;
          }
          if (j1 < 0 || d1 >= gate || d2 < o.label_ratio * d1 + 0.3 || !blob_free(j1)) continue;
          // ... and no other unnamed bead nearly as close to that candidate.
          bool rival = false;
          for (int k = 0; k < kBeads && !rival; ++k)
            rival = k != b && valid[k] && name[k] < 0 &&
                    (c[j1].x_in_head - p[k]).norm() < o.label_ratio * d1 + 0.3;
          if (!rival) want[b] = j1, ++wanted_by[j1];
        }
        for (int b = 0; b < kBeads; ++b) {
          if (want[b] < 0 || wanted_by[want[b]] != 1) continue;
          bool clash = false;  // two beads wanting candidates that share a blob: neither, yet
          for (int k = 0; k < kBeads && !clash; ++k)
            clash =
                k != b && want[k] >= 0 &&
                (c[want[k]].direct == c[want[b]].direct || c[want[k]].mirror == c[want[b]].mirror);
          if (clash) continue;
          name[b] = want[b], used[want[b]] = true, more = true;
        }
      }
    }
  predict();
  if (rig) {
    // Merged blobs: an unnamed bead predicted where a named bead's blob is (closer than
    // merge_share of a bead's image diameter) may be part of that blob, whose centroid then
    // lies between the two: the named bead is refused too. Rigid beads as well: a merged rigid
    // bead (B07 and B10 share one blob in the corpus's mirror view) is 1–1.4 mm off in depth and
    // tilts the head pose of every frame; the others give the pose.
    const double f = rig->K(0, 0);
    for (int b = 0; b < kBeads; ++b) {
      if (name[b] < 0) continue;
      const BeadCandidate& k = c[name[b]];
      for (int q = 0; q < kBeads && name[b] >= 0; ++q) {
        if (q == b || !valid[q] || name[q] >= 0) continue;
        const Eigen::Vector3d x = cfh.topLeftCorner<3, 3>() * p[q] + cfh.topRightCorner<3, 1>();
        const calib::Rig::Projection pr = rig->project(x);
        const double dd = o.merge_share * f * o.bead_diameter_mm / x.z(),
                     dm = o.merge_share * f * o.bead_diameter_mm / rig->reflect(x).z();
        if ((pr.direct_valid && cv::norm(pr.direct - k.direct_px) < dd) ||
            (pr.mirror_valid && cv::norm(pr.mirror - k.mirror_px) < dm))
          name[b] = -1;
      }
    }
  }
  if (rig && ref && !ref->mirror_only.empty()) resolve_mirror_ghosts(c, *ref, *rig, cfh, o, &name);
  if (predicted) {
    *predicted = p;
    for (int b = 0; b < kBeads; ++b)
      if (name[b] >= 0) (*predicted)[b] = c[name[b]].x_in_head;
  }
  return name;
}

CorpusLabels label_corpus(const std::vector<BeadFrame>& frames, const HeadBeads& ref,
                          const MeasureOptions& o, const calib::Rig* rig) {
  const int F = int(frames.size());
  CorpusLabels out;
  std::array<int, kBeads> none;
  none.fill(-1);
  out.names.assign(F, none);
  out.source.assign(F, -1);
  std::vector<bool> rigid(kBeads);
  for (int b = 0; b < kBeads; ++b) rigid[b] = ref.rigid[b];
  // Named nodes: the chart (the reference), then every named frame, with complete positions.
  std::vector<Positions> node_pos = {ref.x};
  std::vector<int> node_frame = {-1};
  std::vector<double> best(F, std::numeric_limits<double>::infinity());
  std::vector<int> best_node(F, 0);
  std::vector<bool> done(F, false);
  auto update = [&](int node) {
    for (int f = 0; f < F; ++f) {
      if (done[f]) continue;
      const double d = frame_distance(frames[f].candidates, node_pos[node], ref.valid);
      if (d < best[f]) best[f] = d, best_node[f] = node;
    }
  };
  update(0);
  for (int step = 0; step < F; ++step) {
    int f = -1;
    for (int k = 0; k < F; ++k)
      if (!done[k] && std::isfinite(best[k]) && (f < 0 || best[k] < best[f])) f = k;
    if (f < 0) break;
    done[f] = true;
    const int src = best_node[f];
    Positions pred;
    out.names[f] = label_frame(frames[f].candidates, node_pos[src], ref.valid, rigid, o, &pred, rig,
                               frames[f].camera_from_head, &ref);
    out.source[f] = node_frame[src];
    out.order.push_back(f);
    node_pos.push_back(pred);
    node_frame.push_back(f);
    update(int(node_pos.size()) - 1);
  }
  return out;
}

}  // namespace mother::model
