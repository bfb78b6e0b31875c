// tracker/plot.hpp — the paper's Figure 7 for a tracked sequence, drawn with OpenCV.
//
//   tracker::PlotSeries s;
//   s.time_s = ...; s.rms = ...;            // per fitted frame
//   s.rms_oracle = ...;                     // optional (same length or empty)
//   s.jaw_opening = ...; s.lip_protrusion = ...; s.lip_closing = ...;
//   s.segments = {{"a", 0.8, 1.02}, ...};   // optional phoneme labels (seconds)
//   cv::Mat img = tracker::draw_track_plot(s, 1000);
//   cv::imwrite("track.png", img);
//
// Panels, top to bottom: (a) RMS grey error per frame with the oracle (best achievable) and the
// neutral-posture curves when given, (b) jaw opening, (c) lip protrusion, (d) lip closure, in
// corpus SDs; phoneme segments shaded and named on every panel.
// Pitfalls: empty series draw empty panels (never fail); NaN values leave gaps.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace mother::tracker {

struct PlotSegment {
  std::string name;
  double begin_s = 0, end_s = 0;
};

struct PlotSeries {
  std::vector<double> time_s;
  std::vector<double> rms, rms_oracle, rms_neutral;
  std::vector<double> jaw_opening, lip_protrusion, lip_closing;
  std::vector<bool> lost;  // frames marked lost (drawn red on the error panel)
  std::vector<PlotSegment> segments;
  std::string title;
};

cv::Mat draw_track_plot(const PlotSeries& s, int width = 1000);

}  // namespace mother::tracker
