// Bead centres by the disc fit (model/beads.cpp): a shaded bead (one side lit) on skin, two
// touching beads, the corpus fixture's blobs against the true projections of the bead centres,
// and the calibration reference from the direct-view rays.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "model/eval_truth.hpp"
#include "model/measure.hpp"
#include "tests/model/fixture_util.hpp"

namespace mother::model {
namespace {

const std::string& kDir = test::kFixtureDir;

// A green bead of radius r px at c, lit from the upper left (brightness falls linearly across
// it from 1 to 0.35: the key light's lit side), on skin with a slight slope, 4× supersampled.
cv::Mat shaded_bead(const std::vector<cv::Point2d>& centres, double r) {
  const int s = 4, W = 80, H = 60;
  cv::Mat big(H * s, W * s, CV_32FC3);
  for (int y = 0; y < H * s; ++y)
    for (int x = 0; x < W * s; ++x) {
      const double u = (x + 0.5) / s - 0.5, v = (y + 0.5) / s - 0.5;
      cv::Vec3f px(150 + 0.2f * float(u), 160, 190);  // BGR skin
      for (const cv::Point2d& c : centres) {
        const double dx = u - c.x, dy = v - c.y;
        if (dx * dx + dy * dy > r * r) continue;
        const double lit = std::clamp(0.675 - 0.325 * (dx + dy) / (r * std::sqrt(2.0)), 0.3, 1.0);
        px = cv::Vec3f(float(60 * lit), float(210 * lit), float(60 * lit));
      }
      big.at<cv::Vec3f>(y, x) = px;
    }
  cv::Mat small, out;
  cv::resize(big, small, cv::Size(W, H), 0, 0, cv::INTER_AREA);
  small.convertTo(out, CV_8UC3);
  return out;
}

TEST(BeadsDisc, ShadedBeadCentreIsUnbiasedWhereTheWeightedCentroidIsNot) {
  const cv::Point2d truth(40.3, 29.6);
  const cv::Mat img = shaded_bead({truth}, 3.3);
  const capture::PixelRect roi{0, 0, img.cols, img.rows};
  MeasureOptions o;
  o.disc_fit = false;
  const std::vector<Blob> centroid = detect_beads(img, roi, o);
  o.disc_fit = true;
  const std::vector<Blob> disc = detect_beads(img, roi, o);
  ASSERT_EQ(centroid.size(), 1u);
  ASSERT_EQ(disc.size(), 1u);
  // The centroid is pulled toward the lit side (up-left); the disc fit is not.
  const double e_centroid = cv::norm(centroid[0].px - truth), e_disc = cv::norm(disc[0].px - truth);
  EXPECT_GT(e_centroid, 0.5);
  EXPECT_LT(centroid[0].px.x + centroid[0].px.y, truth.x + truth.y);
  EXPECT_LT(e_disc, 0.15) << "centroid " << centroid[0].px << " disc " << disc[0].px;
  EXPECT_NEAR(disc[0].radius_px, 3.3, 0.4);
}

TEST(BeadsDisc, TouchingBeadsAreFittedTogether) {
  const std::vector<cv::Point2d> truth = {{36.2, 30.4}, {42.1, 31.1}};  // 5.9 px apart, r = 2.6
  const cv::Mat img = shaded_bead(truth, 2.6);
  MeasureOptions o;
  const std::vector<Blob> b = detect_beads(img, {0, 0, img.cols, img.rows}, o);
  ASSERT_EQ(b.size(), 2u);
  for (const cv::Point2d& t : truth) {
    double best = 1e9;
    for (const Blob& x : b) best = std::min(best, cv::norm(x.px - t));
    EXPECT_LT(best, 0.2) << t;
  }
}

// The corpus fixture: every detected blob within 2 px of a bead centre's true projection, in
// the labelled central frames. Measured: direct 0.24 px RMS, bias (0.05, −0.03) — the
// weighted centroid gave 0.46 px, (0.02, −0.24); mirror 0.70 px (0.74).
TEST(BeadsDisc, CorpusFixtureCentresAgainstTheTrueProjections) {
  MeasureOptions o;
  double s2[2] = {0, 0};
  cv::Point2d bias[2];
  int n[2] = {0, 0};
  test::for_each_central_corpus_frame(
      [&](const cv::Mat& bgr, const TruthFrame& tf, const Truth& t) {
        for (int v = 0; v < 2; ++v) {
          const std::vector<Blob> blobs =
              detect_beads(bgr, v ? t.rig.split.mirror : t.rig.split.direct, o);
          for (int b = 0; b < kBeads; ++b) {
            const auto& p = v ? tf.mirror_px[b] : tf.direct_px[b];
            if (!p) continue;
            const cv::Point2d q(p->x(), p->y());
            double best = 2;
            cv::Point2d e;
            for (const Blob& x : blobs)
              if (cv::norm(x.px - q) < best) best = cv::norm(x.px - q), e = x.px - q;
            if (best >= 2) continue;
            s2[v] += e.dot(e), bias[v] += e, ++n[v];
          }
        }
      });
  ASSERT_GT(n[0], 1000);
  ASSERT_GT(n[1], 900);
  EXPECT_LT(std::sqrt(s2[0] / n[0]), 0.28);
  EXPECT_LT(std::hypot(bias[0].x / n[0], bias[0].y / n[0]), 0.1);
  EXPECT_LT(std::sqrt(s2[1] / n[1]), 0.73);
}

// Mean of (measured − true) mirror centres over the corpus fixture's central frames, beads with
// no other bead within 6 px (a merged blob's centre is not a shading offset).
Eigen::Vector2d corpus_mirror_offset(const Eigen::Vector2d& subtract, int* n_out) {
  MeasureOptions o;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  int n = 0;
  test::for_each_central_corpus_frame([&](const cv::Mat& bgr, const TruthFrame& tf,
                                          const Truth& t) {
    const std::vector<Blob> mirror = detect_beads(bgr, t.rig.split.mirror, o);
    for (int b = 0; b < kBeads; ++b) {
      if (!tf.mirror_px[b]) continue;
      bool crowded = false;
      for (int c = 0; c < kBeads; ++c)
        crowded = crowded ||
                  (c != b && tf.mirror_px[c] && (*tf.mirror_px[c] - *tf.mirror_px[b]).norm() < 6);
      if (crowded) continue;
      double best = 1.5;
      Eigen::Vector2d m;
      for (const Blob& x : mirror) {
        const Eigen::Vector2d p = Eigen::Vector2d(x.px.x, x.px.y) - subtract;
        if ((p - *tf.mirror_px[b]).norm() < best) best = (p - *tf.mirror_px[b]).norm(), m = p;
      }
      if (best < 1.5) sum += m - *tf.mirror_px[b], ++n;
    }
  });
  *n_out = n;
  return n ? Eigen::Vector2d(sum / n) : Eigen::Vector2d::Zero();
}

// The calibration's rigid beads in the head frame, from their direct-view rays (the head
// turns over the session): 0.15 mm RMS of truth, mean offset < 0.1 mm (the mean of their
// direct/mirror triangulations was 0.33 mm RMS, 0.27 mm forward). And the mirror's shading
// offset, measured there.
TEST(BeadsDisc, CalibrationReferenceFromDirectRays) {
  Truth names;
  ASSERT_TRUE(load_truth(kDir + "calib.truth.json", &names).ok());
  calib::TargetLayout layout;
  ASSERT_TRUE(calib::TargetLayout::load(kDir + "target.yaml", &layout).ok());
  HeadBeads ref;
  std::string log;
  ASSERT_TRUE(
      head_beads_from_calibration(kDir + "calib.mkv", names.rig, layout, {}, &ref, &log).ok());
  // Our names follow the naming convention: each reference bead against its nearest truth bead
  // (evaluation only), the truth's rigid ones.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  double s2 = 0;
  int n = 0;
  const PointSet& tp = names.frames[0].points;
  for (int b = 0; b < kBeads; ++b) {
    if (!ref.valid[b]) continue;
    int t = -1;
    for (int q = 0; q < kBeads; ++q)
      if (t < 0 || (tp.x[q] - ref.x[b]).norm() < (tp.x[t] - ref.x[b]).norm()) t = q;
    if (!names.rigid[size_t(t)] || (tp.x[t] - ref.x[b]).norm() > 2.5) continue;
    const Eigen::Vector3d e = ref.x[b] - tp.x[t];
    mean += e, s2 += e.squaredNorm(), ++n;
  }
  ASSERT_GE(n, 8);
  EXPECT_LT(std::sqrt(s2 / n), 0.22);
  EXPECT_LT((mean / n).norm(), 0.12);
  EXPECT_NE(log.find("located by their direct-view rays"), std::string::npos);
  // The same session measures the mirror view's shading offset without the truth
  // (MeasureOptions::mirror_offset), and it matches the corpus fixture's own, so subtracting it
  // leaves the corpus's mirror centres without a mean horizontal (depth) error. On the plain
  // MJPEG decode both were ≈ +0.16 px; the restored chroma (MeasureOptions::jpeg_restore) took
  // most of it away: corpus (+0.006, +0.026) px, calibration session (+0.025, −0.022).
  ASSERT_GT(ref.mirror_offset_n, 200);
  int sightings = 0;
  const Eigen::Vector2d before = corpus_mirror_offset(Eigen::Vector2d::Zero(), &sightings);
  ASSERT_GT(sightings, 200);
  const Eigen::Vector2d after = corpus_mirror_offset(ref.mirror_offset_px, &sightings);
  std::printf(
      "calibration offset (%+.3f, %+.3f) px; corpus mean error (%+.3f, %+.3f) -> "
      "(%+.3f, %+.3f) px\n",
      ref.mirror_offset_px.x(), ref.mirror_offset_px.y(), before.x(), before.y(), after.x(),
      after.y());
  EXPECT_NEAR(ref.mirror_offset_px.x(), before.x(), 0.05);  // the session sees the corpus's
  EXPECT_LT(std::abs(after.x()), 0.05);                     // the depth coordinate's is gone
  EXPECT_LT(std::abs(after.y()), std::abs(before.y()) + 0.04);
  // The head-beads file keeps it.
  const std::string path =
      (std::filesystem::temp_directory_path() / "mother_beads_offset_test.json").string();
  ASSERT_TRUE(ref.save(path).ok());
  HeadBeads back;
  ASSERT_TRUE(HeadBeads::load(path, &back).ok());
  std::filesystem::remove(path);
  EXPECT_EQ(back.mirror_offset_n, ref.mirror_offset_n);
  EXPECT_LT((back.mirror_offset_px - ref.mirror_offset_px).norm(), 1e-9);
}

}  // namespace
}  // namespace mother::model
