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

}  // namespace
}  // namespace mother::model
