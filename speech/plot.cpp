#include "speech/plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

namespace mother::speech {

namespace {

struct Series {
  std::vector<double> x, y;
  cv::Scalar color;
  int thickness = 1;
  bool dashed = false;
  bool dots = false;  // mark every sample (sparse reference frames)
};

struct Panel {
  std::string title;
  std::vector<Series> series;
  std::vector<std::pair<double, std::string>> ticks;  // x, label
  double ymin = NAN, ymax = NAN;                      // NaN: from the data
};

void put(cv::Mat& img, const std::string& s, cv::Point p, double scale = 0.42,
         cv::Scalar c = {0, 0, 0}) {
  cv::putText(img, s, p, cv::FONT_HERSHEY_SIMPLEX, scale, c, 1, cv::LINE_AA);
}

cv::Mat draw(const std::string& title, const std::vector<Panel>& panels, const std::string& xlab,
             int width = 900, int ph = 150) {
  const int top = 30, left = 60, right = 15, gap = 28;
  cv::Mat img(top + int(panels.size()) * (ph + gap) + 20, width, CV_8UC3,
              cv::Scalar(255, 255, 255));
  put(img, title, {left, 20}, 0.55);
  double x0 = INFINITY, x1 = -INFINITY;
  for (const Panel& p : panels)
    for (const Series& s : p.series)
      for (double v : s.x) x0 = std::min(x0, v), x1 = std::max(x1, v);
  if (!(x1 > x0)) x0 = 0, x1 = 1;
  const int pw = width - left - right;
  for (size_t k = 0; k < panels.size(); ++k) {
    const Panel& p = panels[k];
    const int y_top = top + int(k) * (ph + gap) + 16;
    double y0 = p.ymin, y1 = p.ymax;
    if (std::isnan(y0)) {
      y0 = INFINITY, y1 = -INFINITY;
      for (const Series& s : p.series)
        for (double v : s.y)
          if (std::isfinite(v)) y0 = std::min(y0, v), y1 = std::max(y1, v);
      if (!(y1 > y0)) y0 -= 1, y1 += 1;
      const double pad = 0.08 * (y1 - y0);
      y0 -= pad, y1 += pad;
    }
    auto X = [&](double v) { return left + int(std::lround((v - x0) / (x1 - x0) * pw)); };
    auto Y = [&](double v) {
      return y_top + ph - int(std::lround((std::clamp(v, y0, y1) - y0) / (y1 - y0) * ph));
    };
    cv::rectangle(img, {left, y_top}, {left + pw, y_top + ph}, {160, 160, 160});
    put(img, p.title, {left, y_top - 4});
    char buf[32];
    for (double v : {y0, y1}) {
      std::snprintf(buf, sizeof buf, "%.2f", v);
      put(img, buf, {4, Y(v) + (v == y0 ? 0 : 10)}, 0.35);
    }
    if (y0 < 0 && y1 > 0) cv::line(img, {left, Y(0)}, {left + pw, Y(0)}, {220, 220, 220});
    for (const auto& [x, lab] : p.ticks) {
      cv::line(img, {X(x), y_top + ph - 6}, {X(x), y_top + ph}, {0, 0, 0});
      put(img, lab, {X(x) - 3, y_top + ph - 8}, 0.35);
    }
    for (const Series& s : p.series) {
      if (s.dots)
        for (size_t i = 0; i < s.x.size(); ++i)
          if (std::isfinite(s.y[i]))
            cv::circle(img, {X(s.x[i]), Y(s.y[i])}, 2, s.color, cv::FILLED);
      for (size_t i = 1; i < s.x.size(); ++i) {
        if (!std::isfinite(s.y[i - 1]) || !std::isfinite(s.y[i])) continue;
        if (s.dashed && (i / 2) % 2) continue;
        cv::line(img, {X(s.x[i - 1]), Y(s.y[i - 1])}, {X(s.x[i]), Y(s.y[i])}, s.color, s.thickness,
                 cv::LINE_AA);
      }
    }
  }
  char b0[32], b1[32];
  std::snprintf(b0, sizeof b0, "%.2f", x0), std::snprintf(b1, sizeof b1, "%.2f", x1);
  const int yb = img.rows - 6;
  put(img, b0, {left, yb}, 0.38), put(img, b1, {width - right - 40, yb}, 0.38);
  put(img, xlab, {width / 2 - 30, yb}, 0.4);
  return img;
}

cv::Scalar vowel_colour(const std::string& v) {
  if (v == "a") return {40, 40, 220};
  if (v == "i") return {40, 160, 40};
  if (v == "u") return {220, 80, 40};
  return {150, 150, 150};
}

}  // namespace

cv::Mat figure8(const Coartic& co, const std::vector<Token>& tokens, const std::string& c) {
  auto it = co.consonants.find(c);
  std::vector<Panel> panels;
  if (it == co.consonants.end()) return draw("no model for [" + c + "]", panels, "");
  const ConsonantModel& cm = it->second;
  std::vector<Token> mine;
  for (const Token& t : tokens)
    if (t.consonant == c) mine.push_back(t);
  std::string legend;
  for (const Token& t : mine) legend += " " + t.vowel + c + t.vowel;
  for (int x = 0; x < model::kParams; ++x) {
    Panel p;
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "%s   w=%.2f  c=%.2f  sigma_a=%.0f ms sigma_r=%.0f ms alpha=%.1f",
                  model::parameter_names()[x].c_str(), cm.w[x], cm.c[x], cm.k[x].sigma_a * 1e3,
                  cm.k[x].sigma_r * 1e3, cm.k[x].alpha);
    p.title = buf, p.ymin = -0.5, p.ymax = 1.5;
    for (const Token& t : mine) {
      Series s;
      s.color = vowel_colour(t.vowel);
      const std::vector<double> k = token_emergence(t, cm, x);
      for (size_t i = 0; i < k.size(); ++i)
        s.x.push_back((t.first + int(i) - t.peak) / t.fps * 1e3), s.y.push_back(k[i]);
      p.series.push_back(s);
    }
    std::vector<double> tau, k, w;
    mean_emergence(mine, cm, x, &tau, &k, &w);
    Series mean{{}, {}, {0, 0, 0}, 1, false}, sty{{}, {}, {0, 0, 0}, 2, false};
    for (size_t i = 0; i < tau.size(); ++i) {
      mean.x.push_back(tau[i] * 1e3), mean.y.push_back(w[i] > 0 ? k[i] : NAN);
    }
    if (!tau.empty())
      for (double t = tau.front(); t <= tau.back(); t += 0.002)
        sty.x.push_back(t * 1e3), sty.y.push_back(cm.k[x].at(t));
    p.series.push_back(mean), p.series.push_back(sty);
    panels.push_back(p);
  }
  return draw("Figure 8: emergence k_c(t) for [" + c + "] in" + legend +
                  "  (red a, green i, blue u; black: mean, thick: stylised)",
              panels, "t - t* (ms)");
}

cv::Mat figure9(const Synthesis& s, const std::vector<double>* rt,
                const std::vector<model::Params>* ref, const std::string& title) {
  std::vector<Panel> panels;
  for (int x = 0; x < model::kParams; ++x) {
    Panel p;
    p.title = model::parameter_names()[x];
    Series v{s.t, {}, {190, 190, 190}, 2, false}, f{s.t, {}, {120, 30, 0}, 2, false};
    for (size_t i = 0; i < s.t.size(); ++i)
      v.y.push_back(s.vocalic[i][x]), f.y.push_back(s.final[i][x]);
    p.series.push_back(v), p.series.push_back(f);
    if (rt && ref) {
      Series r{*rt, {}, {30, 30, 220}, 1, false, true};
      for (const model::Params& q : *ref) r.y.push_back(q[x]);
      p.series.push_back(r);
    }
    for (const PlacedConsonant& c : s.consonants) p.ticks.push_back({c.t_peak, c.category});
    panels.push_back(p);
  }
  return draw(title.empty()
                  ? "Figure 9: synthesis (grey: vocalic, blue: final, red dots: reference)"
                  : title,
              panels, "t (s)");
}

}  // namespace mother::speech
