// The triangulation of a bead weighted by each view's precision (model/beads.cpp:
// triangulate_weighted): exact sightings give the point back; a mirror error across the
// epipolar curve no longer moves the point's height by half of it; on the corpus fixture's
// true pixels plus its measured mirror centres the height error shrinks.
#include <gtest/gtest.h>

#include <cmath>

#include "model/eval_truth.hpp"
#include "model/measure.hpp"
#include "tests/model/fixture_util.hpp"

namespace mother::model {
namespace {

TEST(BeadsMirror, WeightedTriangulationKeepsExactSightingsAndTrustsTheDirectView) {
  const calib::Rig rig = test::synthetic_rig();
  const Eigen::Vector3d x(-120, 15, 480);  // camera frame, mm: seen in both views
  const calib::Rig::Projection p = rig.project(x);
  ASSERT_TRUE(p.direct_valid && p.mirror_valid);
  // Exact sightings: the same point for any weight.
  const calib::Rig::Triangulation t0 = rig.triangulate(p.direct, p.mirror);
  ASSERT_TRUE(t0.ok);
  for (const double w : {1.0, 0.1, 0.01})
    EXPECT_LT((triangulate_weighted(rig, p.direct, p.mirror, w, t0.x_in_camera) - x).norm(), 1e-3);
  // The mirror centre off by 0.8 px down the image (across the epipolar curve, which runs
  // along the rows): the plain triangulation splits it between the views, the weighted one
  // keeps the direct ray.
  const cv::Point2d m_off = p.mirror + cv::Point2d(0, 0.8);
  const calib::Rig::Triangulation t1 = rig.triangulate(p.direct, m_off);
  ASSERT_TRUE(t1.ok);
  const Eigen::Vector3d xw = triangulate_weighted(rig, p.direct, m_off, 0.1, t1.x_in_camera);
  const double e_plain = (t1.x_in_camera - x).norm(), e_weighted = (xw - x).norm();
  EXPECT_GT(e_plain, 0.2);
  EXPECT_LT(e_weighted, 0.3 * e_plain) << "plain " << e_plain << " weighted " << e_weighted;
  // The weighted point reprojects onto the direct sighting within a tenth of the offset.
  EXPECT_LT(cv::norm(rig.project(xw).direct - p.direct), 0.08);
}

// The corpus fixture's central frames: each bead seen in both views, its true direct pixel
// with the mirror blob measured there (the mirror carries most of the error: 0.70 px RMS,
// per-bead vertical biases up to 0.8 px). Measured (932 sightings): the plain triangulation
// 0.572 mm RMS of the bead centres, the weighted one (0.1) 0.558 mm; height (camera y) 0.141
// -> 0.057 mm. Depth (from the mirror's coordinate along the curve) is the same either way.
TEST(BeadsMirror, CorpusFixtureWeightedTriangulationOfMeasuredMirrorCentres) {
  MeasureOptions o;
  double s_plain = 0, s_weighted = 0, sy_plain = 0, sy_weighted = 0;
  int n = 0;
  test::for_each_central_corpus_frame([&](const cv::Mat& bgr, const TruthFrame& tf,
                                          const Truth& t) {
    const std::vector<Blob> mirror = detect_beads(bgr, t.rig.split.mirror, o);
    for (int b = 0; b < kBeads; ++b) {
      if (!tf.direct_px[b] || !tf.mirror_px[b]) continue;
      const cv::Point2d d(tf.direct_px[b]->x(), tf.direct_px[b]->y()),
          q(tf.mirror_px[b]->x(), tf.mirror_px[b]->y());
      double best = 1.5;
      cv::Point2d m;
      for (const Blob& x : mirror)
        if (cv::norm(x.px - q) < best) best = cv::norm(x.px - q), m = x.px;
      if (best >= 1.5) continue;
      const Eigen::Vector3d truth = apply_transform(tf.camera_from_head, tf.points.x[b]);
      const calib::Rig::Triangulation tr = t.rig.triangulate(d, m);
      if (!tr.ok) continue;
      const Eigen::Vector3d xw = triangulate_weighted(t.rig, d, m, o.mirror_weight, tr.x_in_camera);
      s_plain += (tr.x_in_camera - truth).squaredNorm();
      s_weighted += (xw - truth).squaredNorm();
      sy_plain += std::pow(tr.x_in_camera.y() - truth.y(), 2);
      sy_weighted += std::pow(xw.y() - truth.y(), 2);
      ++n;
    }
  });
  ASSERT_GT(n, 800);
  const double plain = std::sqrt(s_plain / n), weighted = std::sqrt(s_weighted / n);
  const double y_plain = std::sqrt(sy_plain / n), y_weighted = std::sqrt(sy_weighted / n);
  std::printf(
      "beads from true direct + measured mirror px: plain %.3f mm (y %.3f), weighted "
      "%.3f mm (y %.3f), n %d\n",
      plain, y_plain, weighted, y_weighted, n);
  EXPECT_LT(weighted, plain - 0.008);
  EXPECT_LT(y_weighted, 0.5 * y_plain);
  EXPECT_LT(y_weighted, 0.07);
}

}  // namespace
}  // namespace mother::model
