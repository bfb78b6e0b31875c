// The outer lip contours' depth seen in the mirror view (model/lips.hpp, mirror_contour_depth):
// the mirror's edge plus the generic model's offset lands on the points' true depth, at their
// true height and from a chart whose arch is 2 mm off.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "capture/decode.hpp"
#include "capture/recording.hpp"
#include "model/chroma_restore.hpp"
#include "model/corpus_chart.hpp"
#include "model/eval_truth.hpp"
#include "model/lip_shape.hpp"
#include "model/lips.hpp"
#include "model/measure.hpp"

namespace mother::model {
namespace {

struct PointErrors {
  std::vector<double> mirror, chart;  // |x − true x| per sighting, mm
  int frames = 0;
};

// Every frame of fixtures/apa-ipi-upu at its true pose: the mirror's depth of each outer point
// it sees (LipModel::mirror_edge) and the depth of a lip chart from the frame's images
// (lip_chart_from_image with `shape`), against the true lips. `at_truth`: the mirror searched at
// the true (y, z), from 2 mm in front of the true depth; else at the chart's own (y, z) from its
// depth, as central_lip_chart does.
std::vector<PointErrors> errors(const LipShape& shape, bool at_truth) {
  std::vector<PointErrors> out(kLipPoints);
  const std::string base = std::string(MOTHER_SOURCE_DIR) + "/fixtures/apa-ipi-upu";
  Truth truth;
  EXPECT_TRUE(load_truth(base + ".truth.json", &truth).ok()) << base;
  capture::RecordingReader r;
  EXPECT_TRUE(r.open(base + ".mkv").ok()) << base;
  capture::Decoder dec;
  capture::Frame f;
  cv::Mat bgr;
  const LipModel& m = LipModel::generic();
  for (int index = 0; r.read(&f).ok(); ++index) {
    const TruthFrame* t = truth.frame(index);
    LipChart lips, chart;
    LipBias bias;
    if (!t || !lip_chart_from(t->points, &lips) ||
        !decode_restored(dec, f, MeasureOptions{}.jpeg_restore, &bgr).ok() ||
        !lip_chart_from_image(bgr, truth.rig, t->camera_from_head, shape, {}, &chart, &bias,
                              nullptr))
      continue;
    for (int i = 0; i < kLipPoints; ++i) {
      if (!LipModel::uses_mirror_depth(i)) continue;
      const Eigen::Vector3d& p = lips[size_t(i)];
      const Eigen::Vector3d& c = chart[size_t(i)];
      const double dx = m.mirror_dx[size_t(i)];
      PointErrors& e = out[size_t(i)];
      ++e.frames;
      e.chart.push_back(std::abs(c.x() - p.x()));
      double seen;
      const MirrorEdge edge = LipModel::mirror_edge(i);
      const bool ok = at_truth ? mirror_contour_depth(bgr, truth.rig, t->camera_from_head, p.y(),
                                                      p.z(), p.x() + 2 - dx, edge, {}, &seen)
                               : mirror_contour_depth(bgr, truth.rig, t->camera_from_head, c.y(),
                                                      c.z(), c.x() - dx, edge, {}, &seen);
      if (ok) e.mirror.push_back(std::abs(seen + dx - p.x()));
    }
  }
  return out;
}

double median(std::vector<double> v) {
  if (v.empty()) return 1e9;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

void print(const std::vector<PointErrors>& e) {
  for (int i = 0; i < kLipPoints; ++i)
    if (LipModel::uses_mirror_depth(i))
      std::printf("%s: seen %zu of %d, median error mirror %.3f, image chart %.3f mm\n",
                  point_names()[kFirstLip + i].c_str(), e[size_t(i)].mirror.size(),
                  e[size_t(i)].frames, median(e[size_t(i)].mirror), median(e[size_t(i)].chart));
}

// At the true height and lateral position the mirror's edge plus the model's offset is the
// point's depth: measured 0.13–0.24 mm (median); L04, L06 and L08 sit where the border runs
// level in profile (or, L06, where the profile's silhouette turns) and are refused in most
// frames (seen in 7–18 of 149; the others in 120–144).
TEST(LipMirrorDepth, EdgeAtTheTrueHeightIsTheTrueDepth) {
  const std::vector<PointErrors> e = errors(LipShape::generic(), true);
  print(e);
  for (int i = 0; i < kLipPoints; ++i) {
    if (!LipModel::uses_mirror_depth(i)) continue;
    const PointErrors& p = e[size_t(i)];
    const std::string name = point_names()[kFirstLip + i];
    ASSERT_GT(p.frames, 140) << name;
    EXPECT_GE(p.mirror.size(), 5u) << name;
    EXPECT_LT(median(p.mirror), 0.3) << name << ": median error (mm)";
  }
}

// A speaker whose outer lips sit 2 mm deeper than the generic shape says (the shape's points
// that the mirror sees moved back 2 mm): the image chart carries the 2 mm, the mirror's edges
// do not.
TEST(LipMirrorDepth, ADeeperArchThanTheShapeIsSeen) {
  LipShape deep = LipShape::generic();
  for (int i = 0; i < kLipPoints; ++i)
    if (LipModel::uses_mirror_depth(i)) deep.k[size_t(i)][0] -= 2;
  const std::vector<PointErrors> e = errors(deep, false);
  print(e);
  int points = 0;
  for (int i = 0; i < kLipPoints; ++i) {
    if (!LipModel::uses_mirror_depth(i)) continue;
    const PointErrors& p = e[size_t(i)];
    const std::string name = point_names()[kFirstLip + i];
    ASSERT_GT(p.frames, 140) << name;
    EXPECT_GT(median(p.chart), 1.5) << name << ": the deep shape's chart (mm)";
    if (p.mirror.size() < 0.25 * p.frames) continue;  // refused: level in profile
    ++points;
    EXPECT_LT(median(p.mirror), 0.5) << name << ": mirror depth error, median (mm)";
  }
  EXPECT_GE(points, 4);
}

TEST(LipMirrorDepth, RefusedWithoutAMirror) {
  calib::Rig mono;
  mono.monocular = true;
  cv::Mat bgr(480, 640, CV_8UC3, cv::Scalar(200, 60, 60));
  double x = 0;
  EXPECT_FALSE(mirror_contour_depth(bgr, mono, Eigen::Matrix4d::Identity(), 10, -5, 8,
                                    MirrorEdge::kBack, {}, &x));
}

// The chart's fixes from the mirror's sightings: points seen in half the frames take theirs;
// sightings that disagree (two edges) are refused; the rest of each outer contour takes its
// contour's mean, the corners the two contours'; the inner and anterior lines, which the mirror
// does not see, nothing.
TEST(LipMirrorDepth, FixesSpreadAlongTheOuterContours) {
  std::array<std::vector<double>, kLipPoints> s;
  const int frames = 10;
  auto seen = [&](int point, int n, double v) {  // point: 1-based L number
    for (int k = 0; k < n; ++k) s[size_t(point - 1)].push_back(v + 0.01 * (k % 3 - 1));
  };
  seen(3, 8, -1.6), seen(9, 6, -2.0);   // upper laterals
  seen(10, 9, -2.4);                    // a lower lateral
  seen(14, 3, -2.6), seen(14, 3, 1.0);  // the other: two edges 3.6 mm apart, refused
  seen(6, 2, +5.0);                     // the upper midline, in too few frames to count
  std::array<double, kLipPoints> fix;
  std::array<bool, kLipPoints> fixed;
  mirror_depth_fixes(s, frames, &fix, &fixed);
  auto at = [&](int point) { return fix[size_t(point - 1)]; };
  EXPECT_NEAR(at(3), -1.6, 0.02);
  EXPECT_NEAR(at(9), -2.0, 0.02);
  const double up = (8 * -1.6 + 6 * -2.0) / 14, lo = -2.4;
  for (int q : {4, 5, 6, 7, 8}) {
    EXPECT_TRUE(fixed[size_t(q - 1)]) << "L" << q;
    EXPECT_NEAR(at(q), up, 0.02) << "L" << q;  // the upper contour's mean, not L06's own
  }
  for (int q : {11, 12, 13, 14}) EXPECT_NEAR(at(q), lo, 0.02) << "L" << q;
  EXPECT_NEAR(at(1), 0.5 * (up + lo), 0.02);
  EXPECT_NEAR(at(2), 0.5 * (up + lo), 0.02);
  for (int q = 15; q <= 30; ++q) EXPECT_FALSE(fixed[size_t(q - 1)]) << "L" << q;
  // No sighting at all: nothing moves.
  mirror_depth_fixes({}, frames, &fix, &fixed);
  for (int q = 0; q < kLipPoints; ++q) EXPECT_FALSE(fixed[size_t(q)]);
}

}  // namespace
}  // namespace mother::model
