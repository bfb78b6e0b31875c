// Lips from the blue contours, LT from the chin, never-seen points filled from a chart.
#include "model/lips.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "capture/decode.hpp"
#include "capture/recording.hpp"
#include "model/build.hpp"
#include "model/incisors.hpp"
#include "synth_util.hpp"

namespace mother::model {
namespace {

const std::string kDir = std::string(MOTHER_SOURCE_DIR) + "/fixtures/";

// Corpus frame `index` decoded, and the truth (rig, pose, points) of the corpus and calibration.
struct Fixture {
  Truth corpus, calib;
  cv::Mat bgr;
  bool ok = false;
};
const Fixture& fixture() {
  static Fixture f = [] {
    Fixture x;
    if (!load_truth(kDir + "corpus.truth.json", &x.corpus).ok()) return x;
    if (!load_truth(kDir + "calib.truth.json", &x.calib).ok()) return x;
    capture::RecordingReader r;
    if (!r.open(kDir + "corpus.mkv").ok()) return x;
    capture::Frame fr;
    capture::Decoder dec;
    for (int i = 0; i <= 1; ++i)
      if (!r.read(&fr).ok()) return x;
    x.ok = dec.to_bgr(fr, &x.bgr).ok();
    return x;
  }();
  return f;
}

TEST(Lips, FitsTheOpenMouthOfTheCorpusWithinAFewMm) {
  const Fixture& f = fixture();
  ASSERT_TRUE(f.ok);
  LipChart chart;  // another session's posture (biting the target) as the generic lip shape
  ASSERT_TRUE(lip_chart_from(f.calib.frames[0].points, &chart));
  const TruthFrame* t = f.corpus.frame(1);
  ASSERT_NE(t, nullptr);
  // As measure_recording does: the chart's lower lip carried by the jaw (from the chin beads).
  JawChart jc;
  ASSERT_TRUE(jaw_chart_from(f.calib.frames[0].points, f.calib.rigid, {}, &jc));
  Eigen::Matrix4d jaw;
  ASSERT_TRUE(jaw_from_chin(jc, t->points, &jaw));
  LipChart carried = chart;
  for (int i = 0; i < kLipPoints; ++i)
    if (lip_is_lower(i))
      carried[i] = jaw.topLeftCorner<3, 3>() * chart[i] + jaw.topRightCorner<3, 1>();
  LipMeasurement m;
  std::string why;
  ASSERT_TRUE(fit_lips(f.bgr, f.corpus.rig, t->camera_from_head, carried, {}, &m, &why)) << why;
  EXPECT_TRUE(m.open);  // "a": lips apart
  double s2 = 0, chart2 = 0;
  for (int i = 0; i < kLipPoints; ++i) {
    const Eigen::Vector3d truth = t->points.x[kFirstLip + i];
    s2 += (m.x[i] - truth).squaredNorm();
    chart2 += (chart[i] - truth).squaredNorm();
    EXPECT_LT((m.x[i] - truth).norm(), 5.0) << point_names()[kFirstLip + i];
  }
  const double rms = std::sqrt(s2 / kLipPoints), chart_rms = std::sqrt(chart2 / kLipPoints);
  EXPECT_LT(rms, 3.0);
  EXPECT_LT(rms, 0.5 * chart_rms);  // the fit moves the points toward the truth
  // Aperture |L17 − L22| (the open "a") within 1.5 mm.
  EXPECT_NEAR((m.x[16] - m.x[21]).norm(),
              (t->points.x[kFirstLip + 16] - t->points.x[kFirstLip + 21]).norm(), 1.5);
}

TEST(Lips, RefusesAFrameWithoutBlueLips) {
  const Fixture& f = fixture();
  ASSERT_TRUE(f.ok);
  LipChart chart;
  ASSERT_TRUE(lip_chart_from(f.calib.frames[0].points, &chart));
  cv::Mat grey(f.bgr.size(), CV_8UC3, cv::Scalar(128, 128, 128));
  LipMeasurement m;
  std::string why;
  EXPECT_FALSE(
      fit_lips(grey, f.corpus.rig, f.corpus.frames[1].camera_from_head, chart, {}, &m, &why));
  EXPECT_NE(why.find("no blue"), std::string::npos) << why;
  LipOptions bad;
  bad.poly_degree = 0;
  EXPECT_FALSE(bad.check(&why));
}

TEST(Incisors, ChinMotionCarriesLtRigidly) {
  PointSet chart = synth::face({});
  std::vector<bool> rigid(kPoints, false);
  JawChart jc;
  ASSERT_TRUE(jaw_chart_from(chart, rigid, {}, &jc));
  ASSERT_GE(jc.chin.size(), 3u);
  // Move the whole face rigidly in the mid-sagittal plane: the prediction follows exactly.
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Vector3d t(1, 0, 3);  // the jaw moves in the mid-sagittal plane
  PointSet moved;
  for (int p = 0; p < kPoints; ++p) moved.set(p, R * chart.x[p] + t);
  Eigen::Vector3d lt;
  ASSERT_TRUE(predict_lt_from_chin(jc, moved, &lt));
  EXPECT_LT((lt - (R * chart.x[kLT] + t)).norm(), 1e-9);
  PointSet none;  // no chin bead measured
  EXPECT_FALSE(predict_lt_from_chin(jc, none, &lt));
}

TEST(Incisors, CorrectionLearnsAnAffineMap) {
  const Eigen::Matrix3d A = Eigen::Matrix3d::Identity() * 1.1;
  const Eigen::Vector3d b(0.5, -0.2, 1.0);
  std::vector<Eigen::Vector3d> pred, meas;
  for (int i = 0; i < 40; ++i) {
    const Eigen::Vector3d p(std::sin(i) * 10, std::cos(1.7 * i) * 10, i * 0.5 - 10);
    pred.push_back(p), meas.push_back(A * p + b);
  }
  const LtCorrection c = fit_lt_correction(pred, meas);
  EXPECT_EQ(c.pairs, 40);
  for (int i = 0; i < 40; ++i) EXPECT_LT((c.apply(pred[i]) - meas[i]).norm(), 0.05);
  // Few pairs: the mean offset only.
  const LtCorrection o = fit_lt_correction({pred[0], pred[1]}, {pred[0] + b, pred[1] + b});
  EXPECT_LT((o.b - b).norm(), 1e-12);
  EXPECT_TRUE(o.A.isIdentity());
}

TEST(Build, NeverSeenPointFilledFromTheChartOrRefusedByName) {
  std::vector<Posture> ps = synth::corpus(20, 7);
  const int b07 = point_index("B07");
  for (Posture& p : ps) p.points.valid[b07] = false;
  FaceModel m;
  BuildReport r;
  std::string why;
  BuildOptions o;
  o.leave_one_out = false;
  EXPECT_FALSE(build_model(ps, {}, o, &m, &r, &why));
  EXPECT_NE(why.find("B07"), std::string::npos) << why;
  const PointSet chart = synth::face({});
  ASSERT_TRUE(build_model(ps, {}, o, &m, &r, &why, &chart)) << why;
  ASSERT_EQ(r.imputed_from_chart.size(), 1u);
  EXPECT_EQ(r.imputed_from_chart[0], "B07");
  EXPECT_LT((m.mean.segment<3>(3 * b07) - chart.x[b07]).norm(), 1e-9);
  for (int k = 0; k < kParams; ++k) EXPECT_LT((m.basis.block<3, 1>(3 * b07, k).norm()), 1e-9);
}

}  // namespace
}  // namespace mother::model
