// model/beads.cpp — bead blobs in one view (greenness difference of Gaussians, sub-pixel
// centroids), their direct/mirror matching through the rig, the head pose from the rigid beads
// and the bead reference file (declared in model/measure.hpp).
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "model/measure.hpp"

namespace mother::model {
namespace {

using capture::Status;
Status bad(const std::string& m) { return Status::Error(Status::kBadInput, m); }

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

}  // namespace

std::vector<Blob> detect_beads(const cv::Mat& bgr, const capture::PixelRect& roi,
                               const MeasureOptions& o) {
  const cv::Rect r = cv::Rect(roi.x, roi.y, roi.w, roi.h) & cv::Rect(0, 0, bgr.cols, bgr.rows);
  if (r.empty()) return {};
  // Greenness g − max(r, b): positive on a bead, negative on skin (red > green) and on the blue
  // lips. In the mirror a bead is 2–3 px wide and MJPEG's 4:2:0 chroma smears its green over
  // 2×2 blocks, so a single-pixel test fails: the greenness is smoothed at the bead's scale and
  // compared with its smoothing at the neighbourhood's scale (a difference of Gaussians, which
  // also cancels the mirror's tint and the slow colour changes of the skin). Peaks of that
  // response above min_excess, whose own smoothed greenness clears an absolute floor, are beads.
  std::vector<cv::Mat> ch;
  cv::split(bgr(r), ch);
  cv::Mat g, rb, e, fine, broad;
  ch[1].convertTo(g, CV_32F);
  cv::max(ch[0], ch[2], rb);
  rb.convertTo(rb, CV_32F);
  e = g - rb;
  cv::GaussianBlur(e, fine, cv::Size(0, 0), o.fine_sigma_px);
  cv::GaussianBlur(e, broad, cv::Size(0, 0), o.broad_sigma_px);
  const cv::Mat s = fine - broad;
  const cv::Mat& cw = s;
  cv::Mat dil;
  cv::dilate(s, dil, cv::Mat::ones(5, 5, CV_8U));
  const int R = o.centroid_radius_px;
  std::vector<Blob> out;
  for (int y = 0; y < s.rows; ++y)
    for (int x = 0; x < s.cols; ++x) {
      const float v = s.at<float>(y, x);
      if (v < o.min_excess || v < dil.at<float>(y, x) || fine.at<float>(y, x) < o.min_greenness)
        continue;
      // Sub-pixel centre: centroid of the response above a fraction of the peak (so a bead's
      // anti-aliased rim counts and a neighbour's skirt does not), over a (2R+1)² window.
      float peak = 0;
      for (int yy = std::max(0, y - R); yy <= std::min(s.rows - 1, y + R); ++yy)
        for (int xx = std::max(0, x - R); xx <= std::min(s.cols - 1, x + R); ++xx)
          peak = std::max(peak, cw.at<float>(yy, xx));
      const float floor_v = o.centroid_floor * peak;
      double sw = 0, sx = 0, sy = 0;
      int area = 0;
      for (int yy = std::max(0, y - R); yy <= std::min(s.rows - 1, y + R); ++yy)
        for (int xx = std::max(0, x - R); xx <= std::min(s.cols - 1, x + R); ++xx) {
          const double w = cw.at<float>(yy, xx) - floor_v;
          if (w <= 0) continue;
          sw += w, sx += w * xx, sy += w * yy, ++area;
        }
      if (sw <= 0 || area < o.min_area_px || area > o.max_area_px) continue;
      const cv::Point2d c(sx / sw, sy / sw);  // ROI pixels until the end
      // A flat-topped peak gives equal maxima side by side: keep the first.
      bool dup = false;
      for (const Blob& b : out) dup = dup || std::hypot(b.px.x - c.x, b.px.y - c.y) < 2.0;
      if (!dup) out.push_back({c, double(area)});
    }
  if (o.disc_fit) {
    refine_blobs(bgr(r), o, &out);
    // Two peaks of one bead (a side peak of its DoG ring, a flat top) both fit onto it: one
    // blob, the larger, is kept, else the matcher sees two beads in one place.
    std::vector<Blob> kept;
    std::vector<size_t> order(out.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t a, size_t b) { return out[a].area > out[b].area; });
    for (size_t i : order) {
      bool dup = false;
      for (const Blob& k : kept) dup = dup || cv::norm(k.px - out[i].px) < o.disc_merge_px;
      if (!dup) kept.push_back(out[i]);
    }
    out = kept;
  }
  for (Blob& b : out) b.px += cv::Point2d(r.x, r.y);
  return out;
}

std::vector<Bead3> match_beads(const std::vector<Blob>& d, const std::vector<Blob>& m,
                               const calib::Rig& rig, const MeasureOptions& o) {
  struct Cand {
    double res;
    int i, j;
    Eigen::Vector3d x;
  };
  std::vector<Cand> c;
  for (int i = 0; i < int(d.size()); ++i)
    for (int j = 0; j < int(m.size()); ++j) {
      // Cheap gate first: the mirror pair lies roughly on the same image row band.
      if (std::abs(d[i].px.y - m[j].px.y) > 0.5 * rig.image_size.height) continue;
      const calib::Rig::Triangulation t = rig.triangulate(d[i].px, m[j].px);
      if (t.ok && t.residual_px < o.max_residual_px)
        c.push_back({t.residual_px, i, j, t.x_in_camera});
    }
  std::sort(c.begin(), c.end(), [](const Cand& a, const Cand& b) { return a.res < b.res; });
  // Greedy by residual, refusing ambiguous pairs: when another still-free pair sharing a blob
  // fits almost as well (beads at the same height lie on nearly the same epipolar curve), the
  // bead is left missing rather than guessed.
  std::vector<bool> ud(d.size()), um(m.size());
  std::vector<Bead3> out;
  for (size_t a = 0; a < c.size(); ++a) {
    const Cand& k = c[a];
    if (ud[k.i] || um[k.j]) continue;
    bool ambiguous = false;
    for (size_t b = 0; b < c.size() && !ambiguous; ++b) {
      if (b == a || ud[c[b].i] || um[c[b].j]) continue;
      if ((c[b].i == k.i || c[b].j == k.j) && c[b].res < o.ambiguity_ratio * k.res + 0.05)
        ambiguous = true;
    }
    if (ambiguous) continue;
    ud[k.i] = um[k.j] = true;
    out.push_back({k.x, d[k.i].px, m[k.j].px, k.res});
  }
  return out;
}

Eigen::Matrix4d fit_rigid(const std::vector<Eigen::Vector3d>& a,
                          const std::vector<Eigen::Vector3d>& b) {
  const int n = int(a.size());
  Eigen::Vector3d ca = Eigen::Vector3d::Zero(), cb = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) ca += a[i], cb += b[i];
  ca /= n, cb /= n;
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (int i = 0; i < n; ++i) H += (a[i] - ca) * (b[i] - cb).transpose();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0) D(2, 2) = -1;
  const Eigen::Matrix3d R = svd.matrixV() * D * svd.matrixU().transpose();
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = R;
  T.topRightCorner<3, 1>() = cb - R * ca;
  return T;
}

bool find_head_pose(const HeadBeads& ref, const std::vector<Eigen::Vector3d>& P,
                    const Eigen::Matrix4d* guess, const MeasureOptions& o, Eigen::Matrix4d* out,
                    int* inliers_out) {
  std::vector<int> rig;
  for (int b = 0; b < kBeads; ++b)
    if (ref.valid[b] && ref.rigid[b]) rig.push_back(b);
  // Inliers of a pose, refined to convergence.
  auto refine = [&](Eigen::Matrix4d T, int* count) {
    for (int it = 0; it < 4; ++it) {
      std::vector<Eigen::Vector3d> a, b;
      std::vector<bool> used(P.size());
      for (int r : rig) {
        const Eigen::Vector3d x = apply_transform(T, ref.x[r]);
        int best = -1;
        double bd = o.rigid_gate_mm;
        for (int j = 0; j < int(P.size()); ++j)
          if (!used[j] && (P[j] - x).norm() < bd) bd = (P[j] - x).norm(), best = j;
        if (best >= 0) used[best] = true, a.push_back(ref.x[r]), b.push_back(P[best]);
      }
      *count = int(a.size());
      if (*count < 3) return T;
      T = fit_rigid(a, b);
    }
    return T;
  };
  int best_n = 0;
  Eigen::Matrix4d best = Eigen::Matrix4d::Identity();
  if (guess) {
    int n = 0;
    Eigen::Matrix4d T = refine(*guess, &n);
    if (n >= std::max(o.min_rigid, int(rig.size()) - 2)) {
      *out = T;
      if (inliers_out) *inliers_out = n;
      return true;
    }
    if (n > best_n) best_n = n, best = T;
  }
  // Triplet search on distance invariants.
  const double tol = 1.5;
  const int np = int(P.size());
  std::vector<double> dist(np * np);
  for (int i = 0; i < np; ++i)
    for (int j = 0; j < np; ++j) dist[i * np + j] = (P[i] - P[j]).norm();
  const int nr = int(rig.size());
  for (int a = 0; a < nr; ++a)
    for (int b = a + 1; b < nr; ++b)
      for (int c = b + 1; c < nr; ++c) {
        const double dab = (ref.x[rig[a]] - ref.x[rig[b]]).norm(),
                     dac = (ref.x[rig[a]] - ref.x[rig[c]]).norm(),
                     dbc = (ref.x[rig[b]] - ref.x[rig[c]]).norm();
        for (int i = 0; i < np; ++i)
          for (int j = 0; j < np; ++j) {
            if (j == i || std::abs(dist[i * np + j] - dab) > tol) continue;
            for (int k = 0; k < np; ++k) {
              if (k == i || k == j || std::abs(dist[i * np + k] - dac) > tol ||
                  std::abs(dist[j * np + k] - dbc) > tol)
                continue;
              int n = 0;
              const std::vector<Eigen::Vector3d> ra = {ref.x[rig[a]], ref.x[rig[b]], ref.x[rig[c]]},
                                                 pa = {P[i], P[j], P[k]};
              const Eigen::Matrix4d T = refine(fit_rigid(ra, pa), &n);
              if (n > best_n) best_n = n, best = T;
              if (best_n == nr) goto done;
            }
          }
      }
done:
  if (inliers_out) *inliers_out = best_n;
  if (best_n < o.min_rigid) return false;
  *out = best;
  return true;
}

Status HeadBeads::save(const std::string& path) const {
  nlohmann::json j;
  j["format"] = "mother-head-beads-1";
  j["frames_used"] = frames_used;
  j["rigid"] = rigid;
  nlohmann::json pts = nlohmann::json::array();
  for (int b = 0; b < kBeads; ++b)
    pts.push_back(valid[b] ? nlohmann::json::array({x[b].x(), x[b].y(), x[b].z()})
                           : nlohmann::json(nullptr));
  j["beads_in_head"] = pts;
  if (has_chart) {
    nlohmann::json c = nlohmann::json::array();
    for (int p = 0; p < kPoints; ++p)
      c.push_back(chart.valid[p]
                      ? nlohmann::json::array({chart.x[p].x(), chart.x[p].y(), chart.x[p].z()})
                      : nlohmann::json(nullptr));
    j["chart_in_head"] = c;
  }
  std::ofstream f(path);
  f << j.dump(1) << "\n";
  f.close();
  return f ? Status::Ok() : Status::Errno(EIO, path + ": cannot write");
}

Status HeadBeads::load(const std::string& path, HeadBeads* out) {
  std::ifstream f(path);
  if (!f) return Status::Errno(ENOENT, path + ": cannot open");
  HeadBeads h;
  try {
    const nlohmann::json j = nlohmann::json::parse(f);
    h.frames_used = j.value("frames_used", 0);
    h.rigid = j.at("rigid").get<std::vector<bool>>();
    const auto& p = j.at("beads_in_head");
    if (h.rigid.size() != kPoints || p.size() != kBeads)
      return bad(path + ": need 64 rigid flags, 32 beads");
    for (int b = 0; b < kBeads; ++b)
      if (p[b].is_array())
        h.x[b] =
            Eigen::Vector3d(p[b][0].get<double>(), p[b][1].get<double>(), p[b][2].get<double>()),
        h.valid[b] = true;
    if (j.contains("chart_in_head")) {
      const auto& c = j.at("chart_in_head");
      if (c.size() != kPoints) return bad(path + ": chart_in_head needs 64 points");
      for (int q = 0; q < kPoints; ++q)
        if (c[q].is_array())
          h.chart.set(q, Eigen::Vector3d(c[q][0].get<double>(), c[q][1].get<double>(),
                                         c[q][2].get<double>()));
      h.has_chart = true;
    }
  } catch (const std::exception& e) {
    return bad(path + ": not a head-beads file: " + e.what());
  }
  *out = h;
  return Status::Ok();
}

}  // namespace mother::model
