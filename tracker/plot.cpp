#include "tracker/plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

namespace mother::tracker {

namespace {

struct Panel {
  cv::Rect box;
  double t0, t1, y0, y1;
  cv::Point2d at(double t, double y) const {
    const double u = box.x + (t - t0) / std::max(1e-9, t1 - t0) * box.width;
    const double v = box.y + box.height - (y - y0) / std::max(1e-9, y1 - y0) * box.height;
    return {u, v};
  }
};

void range_of(const std::vector<const std::vector<double>*>& ys, double* lo, double* hi) {
  *lo = std::numeric_limits<double>::infinity(), *hi = -*lo;
  for (const auto* y : ys)
    for (double v : *y)
      if (std::isfinite(v)) *lo = std::min(*lo, v), *hi = std::max(*hi, v);
  if (!std::isfinite(*lo)) *lo = 0, *hi = 1;
  if (*hi - *lo < 1e-6) *lo -= 0.5, *hi += 0.5;
  const double pad = 0.08 * (*hi - *lo);
  *lo -= pad, *hi += pad;
}

void curve(cv::Mat& img, const Panel& p, const std::vector<double>& t, const std::vector<double>& y,
           const cv::Scalar& colour, int thick) {
  const size_t n = std::min(t.size(), y.size());
  for (size_t i = 1; i < n; ++i) {
    if (!std::isfinite(y[i - 1]) || !std::isfinite(y[i])) continue;
    cv::line(img, p.at(t[i - 1], y[i - 1]), p.at(t[i], y[i]), colour, thick, cv::LINE_AA);
  }
}

void text(cv::Mat& img, const std::string& s, cv::Point org, double scale = 0.45,
          const cv::Scalar& c = cv::Scalar(30, 30, 30)) {
  cv::putText(img, s, org, cv::FONT_HERSHEY_SIMPLEX, scale, c, 1, cv::LINE_AA);
}

void frame_panel(cv::Mat& img, const Panel& p, const std::string& label,
                 const std::vector<PlotSegment>& segs) {
  for (const PlotSegment& s : segs) {
    if (s.name == "_" || s.name.empty()) continue;
    const cv::Point2d a = p.at(s.begin_s, p.y1), b = p.at(s.end_s, p.y0);
    cv::rectangle(img, cv::Rect(cv::Point(int(a.x), int(a.y)), cv::Point(int(b.x), int(b.y))),
                  cv::Scalar(235, 228, 220), cv::FILLED);
    text(img, s.name, cv::Point(int(a.x) + 2, p.box.y + 14), 0.45, cv::Scalar(120, 90, 60));
  }
  cv::rectangle(img, p.box, cv::Scalar(80, 80, 80), 1);
  // y ticks: the range ends and zero when inside.
  char buf[32];
  for (double y : {p.y0, p.y1, 0.0}) {
    if (y < p.y0 || y > p.y1) continue;
    const cv::Point2d q = p.at(p.t0, y);
    std::snprintf(buf, sizeof buf, "%.1f", y);
    text(img, buf, cv::Point(p.box.x - 48, int(q.y) + 4), 0.4);
    if (y == 0.0) cv::line(img, q, p.at(p.t1, 0.0), cv::Scalar(190, 190, 190), 1, cv::LINE_AA);
  }
  text(img, label, cv::Point(p.box.x + 6, p.box.y + p.box.height - 8), 0.5);
}

}  // namespace

cv::Mat draw_track_plot(const PlotSeries& s, int width) {
  width = std::max(width, 400);
  const int left = 70, right = 20, top = 36, ph = 150, gap = 26;
  const int height = top + 4 * (ph + gap) + 20;
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  double t0 = 0, t1 = 1;
  if (!s.time_s.empty()) t0 = s.time_s.front(), t1 = std::max(s.time_s.back(), t0 + 1e-3);
  text(img, s.title.empty() ? "tracking results" : s.title, cv::Point(left, 22), 0.6);

  struct Def {
    std::string label;
    std::vector<const std::vector<double>*> ys;
  };
  const Def defs[4] = {{"(a) RMS error, grey levels (blue: fit, green: oracle, orange: neutral)",
                        {&s.rms, &s.rms_oracle, &s.rms_neutral}},
                       {"(b) jaw opening (SD)", {&s.jaw_opening}},
                       {"(c) lip protrusion (SD)", {&s.lip_protrusion}},
                       {"(d) lip closure (SD)", {&s.lip_closing}}};
  for (int k = 0; k < 4; ++k) {
    Panel p;
    p.box = cv::Rect(left, top + k * (ph + gap), width - left - right, ph);
    p.t0 = t0, p.t1 = t1;
    range_of(defs[k].ys, &p.y0, &p.y1);
    if (k == 0) p.y0 = std::min(p.y0, 0.0);
    frame_panel(img, p, defs[k].label, s.segments);
    if (k == 0) {
      curve(img, p, s.time_s, s.rms_neutral, cv::Scalar(40, 140, 240), 1);
      curve(img, p, s.time_s, s.rms_oracle, cv::Scalar(60, 170, 60), 1);
      curve(img, p, s.time_s, s.rms, cv::Scalar(180, 80, 20), 2);
      for (size_t i = 0; i < s.lost.size() && i < s.time_s.size() && i < s.rms.size(); ++i)
        if (s.lost[i] && std::isfinite(s.rms[i]))
          cv::circle(img, p.at(s.time_s[i], s.rms[i]), 3, cv::Scalar(0, 0, 220), cv::FILLED);
    } else {
      curve(img, p, s.time_s, *defs[k].ys[0], cv::Scalar(180, 80, 20), 2);
    }
  }
  char buf[32];
  const int yb = top + 4 * (ph + gap) - gap + 16;
  for (int i = 0; i <= 10; ++i) {
    const double t = t0 + (t1 - t0) * i / 10.0;
    std::snprintf(buf, sizeof buf, "%.1f s", t);
    text(img, buf, cv::Point(left + int((width - left - right) * i / 10.0) - 14, yb), 0.4);
  }
  return img;
}

}  // namespace mother::tracker
