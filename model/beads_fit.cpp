// model/beads_fit.cpp — sub-pixel bead centres by disc fits (model/beads_fit.hpp).
#include "model/beads_fit.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <functional>
#include <opencv2/imgproc.hpp>

#include "model/chroma_restore.hpp"

namespace mother::model {
namespace {
// Levenberg–Marquardt on a forward-difference Jacobian over the first `free` entries of *p (the
// rest held): up to 30 iterations, stops when no step lowers the cost or a step is < 1e-4.
void levenberg_marquardt(const std::function<void(const Eigen::VectorXd&, Eigen::VectorXd*)>& f,
                         int free, Eigen::VectorXd* p_io) {
  Eigen::VectorXd& p = *p_io;
  Eigen::VectorXd res, res1;
  f(p, &res);
  double cost = res.squaredNorm(), lambda = 1e-3;
  for (int it = 0; it < 30; ++it) {
    Eigen::MatrixXd J(res.size(), free);
    for (int q = 0; q < free; ++q) {
      Eigen::VectorXd pq = p;
      pq(q) += 1e-4;
      f(pq, &res1);
      J.col(q) = (res1 - res) / 1e-4;
    }
    const Eigen::MatrixXd H = J.transpose() * J;
    const Eigen::VectorXd g = J.transpose() * res;
    bool better = false, converged = false;
    for (int tries = 0; tries < 8 && !better; ++tries) {
      Eigen::MatrixXd Hl = H;
      for (int q = 0; q < free; ++q) Hl(q, q) *= 1 + lambda;
      const Eigen::VectorXd step = Hl.ldlt().solve(-g);
      Eigen::VectorXd pq = p;
      pq.head(free) += step;
      f(pq, &res1);
      if (res1.squaredNorm() < cost) {
        p = pq, res = res1, cost = res1.squaredNorm(), lambda *= 0.3, better = true;
        converged = step.norm() < 1e-4;
      } else {
        lambda *= 10;
      }
    }
    if (!better || converged) break;
  }
}

// A bead's image, fitted by least squares in a window of the chromaticity image `c` (ROI
// pixels) around `c0`: c(x) ≈ a·φ(x) + b·(1 − φ(x)) + bx·u + by·v, with φ the disc of centre p
// and radius r blurred by σ at its edge (φ = ½ erfc((|x − p| − r) / σ√2)) and u, v the window's
// coordinates (a planar background: the skin's slope, a lip or the wall next to a bead). The
// four amplitudes are linear (solved for each p, r: variable projection); p (and r when
// fit_radius) by Levenberg–Marquardt on a numeric Jacobian. Pixels nearer another blob than
// this one, or inside another blob's disc, are left out. Returns false when the window leaves
// the image, too few pixels remain, or the fit runs off (shift > max_shift, radius off by 2×).
bool fit_disc(const cv::Mat& c, cv::Point2d c0, double r0, bool fit_radius, double sigma,
              double max_shift, const std::vector<cv::Point2d>& others, cv::Point2d* centre,
              double* radius) {
  const int W = int(std::ceil(r0 + 2.5 * sigma + 1.5));
  const int x0 = int(std::lround(c0.x)) - W, y0 = int(std::lround(c0.y)) - W;
  if (x0 < 0 || y0 < 0 || x0 + 2 * W >= c.cols || y0 + 2 * W >= c.rows) return false;
  std::vector<Eigen::Vector2d> px;
  std::vector<double> val;
  for (int y = y0; y <= y0 + 2 * W; ++y)
    for (int x = x0; x <= x0 + 2 * W; ++x) {
      const double own = std::hypot(x - c0.x, y - c0.y);
      bool mine = true;
      for (const cv::Point2d& q : others) {
        const double d = std::hypot(x - q.x, y - q.y);
        if (d < own || d < r0 + 1.0) mine = false;
      }
      if (mine) px.emplace_back(x, y), val.push_back(c.at<float>(y, x));
    }
  const int n = int(px.size());
  if (n < 12) return false;
  const Eigen::Map<const Eigen::VectorXd> b(val.data(), n);
  const double k = 1 / (sigma * std::sqrt(2.0));
  auto residual = [&](const Eigen::VectorXd& p, Eigen::VectorXd* res) {
    Eigen::MatrixXd A(n, 4);
    const double r = std::max(0.5, p(2));
    for (int i = 0; i < n; ++i) {
      const double phi = 0.5 * std::erfc((std::hypot(px[i].x() - p(0), px[i].y() - p(1)) - r) * k);
      A(i, 0) = phi, A(i, 1) = 1 - phi;
      A(i, 2) = (px[i].x() - c0.x) / W, A(i, 3) = (px[i].y() - c0.y) / W;
    }
    const Eigen::Vector4d amp = (A.transpose() * A).ldlt().solve(A.transpose() * b);
    *res = A * amp - b;
  };
  Eigen::VectorXd p(3);
  p << c0.x, c0.y, r0;
  levenberg_marquardt(residual, fit_radius ? 3 : 2, &p);
  if (std::hypot(p(0) - c0.x, p(1) - c0.y) > max_shift || p(2) < 0.5 * r0 || p(2) > 2 * r0)
    return false;
  *centre = {p(0), p(1)};
  *radius = p(2);
  return true;
}

// Touching beads (a chin bead next to another in the mirror's profile view): the discs of a
// group are fitted together, one amplitude each and one planar background, at a common radius
// r, so each disc's skirt is explained by its own centre instead of pulling its neighbour's.
// Pixels nearer a blob outside the group are left out. Centres stay where they are when the
// fit fails or moves one farther than max_shift.
bool fit_disc_group(const cv::Mat& c, std::vector<cv::Point2d>* centres, double r, double sigma,
                    double max_shift, const std::vector<cv::Point2d>& others) {
  const std::vector<cv::Point2d> c0 = *centres;
  const int k = int(c0.size());
  const int W = int(std::ceil(r + 2.5 * sigma + 1.5));
  cv::Rect box;
  for (int i = 0; i < k; ++i) {
    const cv::Rect w(int(std::lround(c0[i].x)) - W, int(std::lround(c0[i].y)) - W, 2 * W + 1,
                     2 * W + 1);
    box = i ? (box | w) : w;
  }
  if (box.x < 0 || box.y < 0 || box.x + box.width > c.cols || box.y + box.height > c.rows)
    return false;
  std::vector<Eigen::Vector2d> px;
  std::vector<double> val;
  for (int y = box.y; y < box.y + box.height; ++y)
    for (int x = box.x; x < box.x + box.width; ++x) {
      double own = 1e9;
      for (const cv::Point2d& q : c0) own = std::min(own, std::hypot(x - q.x, y - q.y));
      if (own > W) continue;
      bool mine = true;
      for (const cv::Point2d& q : others) {
        const double d = std::hypot(x - q.x, y - q.y);
        if (d < own || d < r + 1.0) mine = false;
      }
      if (mine) px.emplace_back(x, y), val.push_back(c.at<float>(y, x));
    }
  const int n = int(px.size()), nb = k + 3;
  if (n < 6 * nb) return false;
  const Eigen::Map<const Eigen::VectorXd> b(val.data(), n);
  const double kk = 1 / (sigma * std::sqrt(2.0));
  const cv::Point2d mid((box.x + box.width * 0.5), (box.y + box.height * 0.5));
  auto residual = [&](const Eigen::VectorXd& p, Eigen::VectorXd* res) {
    Eigen::MatrixXd A(n, nb);
    for (int i = 0; i < n; ++i) {
      double cover = 0;
      for (int j = 0; j < k; ++j) {
        const double phi =
            0.5 * std::erfc((std::hypot(px[i].x() - p(2 * j), px[i].y() - p(2 * j + 1)) - r) * kk);
        A(i, j) = phi, cover = std::max(cover, phi);
      }
      A(i, k) = 1 - cover;
      A(i, k + 1) = (px[i].x() - mid.x) / W, A(i, k + 2) = (px[i].y() - mid.y) / W;
    }
    const Eigen::VectorXd amp = (A.transpose() * A).ldlt().solve(A.transpose() * b);
    *res = A * amp - b;
  };
  Eigen::VectorXd p(2 * k);
  for (int j = 0; j < k; ++j) p(2 * j) = c0[j].x, p(2 * j + 1) = c0[j].y;
  levenberg_marquardt(residual, 2 * k, &p);
  for (int j = 0; j < k; ++j)
    if (std::hypot(p(2 * j) - c0[j].x, p(2 * j + 1) - c0[j].y) > max_shift) return false;
  for (int j = 0; j < k; ++j) (*centres)[j] = {p(2 * j), p(2 * j + 1)};
  return true;
}

// The chromaticity `c` filtered with the luma `luma` as the guide (He, Sun & Tang's guided
// filter): in every (2ρ+1)² window c ≈ a·luma + b by least squares (ridge eps on a), the
// coefficients averaged over the windows covering a pixel. Why: MJPEG codes chroma at half
// resolution (4:2:0) and quantises it coarsely, so a mirror bead's 4–5 px chroma disc comes back
// blurred and skewed by the block's coding; the luma is full resolution and finely quantised,
// and the bead's edge is an edge there too (dark green on light skin), so the filter puts the
// chroma edge back where the luma has it. Measured on the corpus fixture (MJPEG q85): mirror
// centres 0.598 -> 0.555 px RMS (direct 0.236 -> 0.230); a radius of 2 or 3 is worse (0.64,
// 0.97: the luma's shading of the sphere leaks in), eps 0.1..4 alike, 100 and up fades out;
// the beads in 3D 0.365 -> 0.354 mm (noise across postures 0.28 -> 0.24, per-bead bias 0.24 ->
// 0.26: some of the sphere's shading does leak in).
cv::Mat guided_by_luma(const cv::Mat& c, const cv::Mat& luma, const MeasureOptions& o) {
  return guided_filter(c, luma, o.chroma_guide_radius_px, o.chroma_guide_eps);
}

}  // namespace

// The disc fit of every blob (in ROI pixels): a free radius first, then every centre again
// with the view's median radius (beads are one size and at similar distances: a single radius
// steadies the fits of half-hidden or crowded beads; ±10 % of radius moves centres < 0.02 px).
void refine_blobs(const cv::Mat& bgr_roi, const MeasureOptions& o, std::vector<Blob>* blobs) {
  if (blobs->empty()) return;
  std::vector<cv::Mat> ch;
  cv::split(bgr_roi, ch);
  cv::Mat b, g, r, m, c;
  ch[0].convertTo(b, CV_32F), ch[1].convertTo(g, CV_32F), ch[2].convertTo(r, CV_32F);
  cv::max(b, r, m);
  c = 255.0f * (g - m) / (b + g + r + 30.0f);
  if (o.chroma_guide_radius_px > 0) c = guided_by_luma(c, 0.299f * r + 0.587f * g + 0.114f * b, o);
  std::vector<cv::Point2d> at;
  for (const Blob& bl : *blobs) at.push_back(bl.px);
  auto others = [&](size_t i) {
    std::vector<cv::Point2d> v;
    for (size_t j = 0; j < at.size(); ++j)
      if (j != i && std::hypot(at[j].x - at[i].x, at[j].y - at[i].y) < 12) v.push_back(at[j]);
    return v;
  };
  std::vector<double> radii;
  for (size_t i = 0; i < at.size(); ++i) {
    const double r0 = std::clamp(std::sqrt((*blobs)[i].area / M_PI) + 1.0, 1.5, 5.0);
    cv::Point2d p;
    double rad;
    if (fit_disc(c, at[i], r0, true, o.disc_edge_blur_px, o.disc_max_shift_px, others(i), &p, &rad))
      radii.push_back(rad), (*blobs)[i].radius_px = rad;
  }
  if (radii.empty()) return;
  std::nth_element(radii.begin(), radii.begin() + radii.size() / 2, radii.end());
  const double rm = radii[radii.size() / 2];
  // Tiny beads (a 3 mm bead in the mirror, 1.6 px): the disc is all edge, its fit no better than
  // the centroid and less stable; the centroids stay.
  if (rm < o.disc_min_radius_px) {
    for (Blob& bl : *blobs) bl.radius_px = 0;
    return;
  }
  // A bead half hidden (behind the cheek or the nose, or at the face's profile in the mirror)
  // shows part of its disc: its own radius is small and its centre would be off by a pixel or
  // two (a ghost depth, or a misname). Dropped: the bead is missing in that view.
  if (o.min_radius_share > 0) {
    std::vector<Blob> keep;
    for (const Blob& bl : *blobs)
      if (bl.radius_px == 0 || bl.radius_px >= o.min_radius_share * rm) keep.push_back(bl);
    if (keep.size() != blobs->size()) {
      *blobs = keep;
      at.clear();
      for (const Blob& bl : *blobs) at.push_back(bl.px);
    }
  }
  // Groups: blobs whose discs touch (centres closer than two radii and the edge blur).
  const int nbl = int(at.size());
  std::vector<int> group(nbl);
  for (int i = 0; i < nbl; ++i) group[i] = i;
  std::function<int(int)> root = [&](int i) {
    return group[i] == i ? i : group[i] = root(group[i]);
  };
  const double touch = 2 * rm + 2 * o.disc_edge_blur_px;
  for (int i = 0; i < nbl; ++i)
    for (int j = i + 1; j < nbl; ++j)
      if (std::hypot(at[i].x - at[j].x, at[i].y - at[j].y) < touch) group[root(i)] = root(j);
  for (int g = 0; g < nbl; ++g) {
    std::vector<int> members;
    for (int i = 0; i < nbl; ++i)
      if (root(i) == g) members.push_back(i);
    if (members.empty()) continue;
    if (!o.disc_group_fit || members.size() == 1 || members.size() > 4) {
      for (int i : members) {
        cv::Point2d p;
        double rad;
        if (fit_disc(c, at[i], rm, false, o.disc_edge_blur_px, o.disc_max_shift_px, others(i), &p,
                     &rad))
          (*blobs)[i].px = p;
      }
      continue;
    }
    std::vector<cv::Point2d> cs, rest;
    for (int i : members) cs.push_back(at[i]);
    for (int i = 0; i < nbl; ++i)
      if (root(i) != g && std::hypot(at[i].x - cs[0].x, at[i].y - cs[0].y) < 20)
        rest.push_back(at[i]);
    if (fit_disc_group(c, &cs, rm, o.disc_edge_blur_px, o.disc_max_shift_px, rest))
      for (size_t m = 0; m < members.size(); ++m) (*blobs)[members[m]].px = cs[m];
  }
}
}  // namespace mother::model
