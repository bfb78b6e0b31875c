// LT from the chin beads' consensus motion; UT at the head frame's origin.
#include "model/eval_truth.hpp"
#include "model/incisors.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "synth_util.hpp"

namespace mother::model {
namespace {

const std::string kDir = std::string(MOTHER_SOURCE_DIR) + "/fixtures/";

PointSet moved(const PointSet& p, double angle, const Eigen::Vector3d& t) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitY()).toRotationMatrix();
  PointSet out;
  for (int q = 0; q < kPoints; ++q) out.set(q, R * p.x[q] + t);
  return out;
}

TEST(Incisors, ChinMotionCarriesLtRigidly) {
  const PointSet chart = synth::face({});
  std::vector<bool> rigid(kPoints, false);
  JawChart jc;
  ASSERT_TRUE(jaw_chart_from(chart, rigid, {}, &jc));
  ASSERT_GE(jc.chin.size(), 3u);
  // The whole face moved rigidly in the mid-sagittal plane: the prediction follows exactly.
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Vector3d t(1, 0, 3);
  Eigen::Vector3d lt;
  ASSERT_TRUE(predict_lt_from_chin(jc, moved(chart, 0.2, t), &lt));
  EXPECT_LT((lt - (R * chart.x[kLT] + t)).norm(), 1e-9);
  PointSet none;  // no chin bead measured
  EXPECT_FALSE(predict_lt_from_chin(jc, none, &lt));
  IncisorOptions bad;
  bad.chin_gate_mm = 0;
  std::string why;
  EXPECT_FALSE(bad.check(&why));
}

TEST(Incisors, AMisnamedChinBeadDoesNotTiltTheJaw) {
  const PointSet chart = synth::face({});
  JawChart jc;
  ASSERT_TRUE(jaw_chart_from(chart, std::vector<bool>(kPoints, false), {}, &jc));
  ASSERT_GE(jc.chin.size(), 4u);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.15, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Vector3d t(0.5, 0, -2);
  PointSet f = moved(chart, 0.15, t);
  // One chin bead takes its neighbour's place 6 mm away (a misnamed bead).
  f.x[jc.chin[0]] += Eigen::Vector3d(4, 0, -4.5);
  Eigen::Vector3d lt;
  ASSERT_TRUE(predict_lt_from_chin(jc, f, &lt));
  EXPECT_LT((lt - (R * chart.x[kLT] + t)).norm(), 1e-9);
  // Without the consensus (every bead an inlier) the same bead drags LT off.
  jc.gate_mm = 100;
  ASSERT_TRUE(predict_lt_from_chin(jc, f, &lt));
  EXPECT_GT((lt - (R * chart.x[kLT] + t)).norm(), 0.3);
}

// On the corpus truth: the chin skin near the lips slides with them (rounded vowels drag it
// forward); the consensus of the beads that follow the bone keeps LT within 0.25 mm, the
// least-squares motion of all of them does not.
TEST(Incisors, CorpusLtFromTheTrueChinBeads) {
  Truth calib, corpus;
  ASSERT_TRUE(load_truth(kDir + "calib.truth.json", &calib).ok());
  ASSERT_TRUE(load_truth(kDir + "corpus.truth.json", &corpus).ok());
  Labels labels;
  ASSERT_TRUE(load_labels(kDir + "corpus.labels.yaml", &labels).ok());
  JawChart jc;
  ASSERT_TRUE(jaw_chart_from(calib.frames[0].points, calib.rigid, {}, &jc));
  auto rms = [&](double gate) {
    jc.gate_mm = gate;
    double s2 = 0;
    int n = 0;
    for (const Segment& g : labels.segments) {
      const TruthFrame* t = corpus.frame(g.central_frame());
      Eigen::Vector3d lt;
      if (!t || !predict_lt_from_chin(jc, t->points, &lt)) return -1.0;
      s2 += (lt - t->points.x[kLT]).squaredNorm(), ++n;
    }
    return std::sqrt(s2 / n);
  };
  const double consensus = rms(IncisorOptions{}.chin_gate_mm), all = rms(100);
  EXPECT_GT(consensus, 0);
  EXPECT_LT(consensus, 0.25);  // measured 0.19 mm
  EXPECT_GT(all, 0.8);         // measured 0.97 mm
  // UT is the head frame's origin (the bite plate's upper incisal edge) in every posture.
  for (const Segment& g : labels.segments)
    EXPECT_LT(corpus.frame(g.central_frame())->points.x[kUT].norm(), 1e-6) << g.name;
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

}  // namespace
}  // namespace mother::model
