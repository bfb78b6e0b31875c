// model/beads.cpp — bead blobs in one view (greenness difference of Gaussians, sub-pixel
// centroids) and their direct/mirror matching through the rig (declared in model/measure.hpp).
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "model/measure.hpp"

namespace mother::model {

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
      const cv::Point2d c(r.x + sx / sw, r.y + sy / sw);
      // A flat-topped peak gives equal maxima side by side: keep the first.
      bool dup = false;
      for (const Blob& b : out) dup = dup || std::hypot(b.px.x - c.x, b.px.y - c.y) < 2.0;
      if (!dup) out.push_back({c, double(area)});
    }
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

}  // namespace mother::model
