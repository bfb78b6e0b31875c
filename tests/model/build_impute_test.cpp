// A moving bead measured in no posture (model/build.hpp): carried by its nearest measured
// beads' displacements from the chart, not held at the chart's position; a rigid one stays.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "model/build.hpp"
#include "tests/model/synth_util.hpp"

namespace mother::model {
namespace {

// RMS over the postures of bead b's model position (at each posture's fitted parameters)
// against where it truly was.
double bead_rms(const FaceModel& m, const std::vector<PointSet>& truth, int b) {
  double s = 0;
  for (size_t i = 0; i < truth.size(); ++i)
    s += (m.points(m.postures[i].params).x[b] - truth[i].x[b]).squaredNorm();
  return std::sqrt(s / double(truth.size()));
}

TEST(BuildImpute, AMovingBeadNeverMeasuredFollowsItsNeighbours) {
  std::vector<Posture> ps = synth::corpus(30, 11);
  std::vector<PointSet> truth;
  for (const Posture& p : ps) truth.push_back(p.points);
  // B19 sits on the chin below the mouth (synth_util: it follows the jaw); the first 10 beads
  // are rigid.
  const int b = point_index("B19");
  for (Posture& p : ps) p.points.valid[b] = false;
  std::vector<bool> rigid(kPoints, false);
  for (int q = 0; q < 10; ++q) rigid[q] = true;
  const PointSet chart = synth::face({});
  BuildOptions o;
  o.leave_one_out = false;
  FaceModel moved, still;
  BuildReport r;
  std::string why;
  ASSERT_TRUE(build_model(ps, rigid, o, &moved, &r, &why, &chart)) << why;
  ASSERT_EQ(r.imputed_from_chart.size(), 1u);
  ASSERT_EQ(r.imputed_from_neighbours.size(), 1u);
  EXPECT_EQ(r.imputed_from_neighbours[0], "B19");
  // The same bead called rigid: held at the chart's position, as before.
  rigid[b] = true;
  ASSERT_TRUE(build_model(ps, rigid, o, &still, &r, &why, &chart)) << why;
  EXPECT_TRUE(r.imputed_from_neighbours.empty());
  for (int k = 0; k < kParams; ++k) EXPECT_LT((still.basis.block<3, 1>(3 * b, k).norm()), 1e-9);
  const double e_moved = bead_rms(moved, truth, b), e_still = bead_rms(still, truth, b);
  std::printf("B19 RMS over 30 postures: followed %.3f mm, held at the chart %.3f mm\n", e_moved,
              e_still);
  EXPECT_GT(e_still, 1.0);  // the bead does move in this corpus
  EXPECT_LT(e_moved, 0.2 * e_still);
  // Every other point is as the model measured it: the imputation adds nothing elsewhere.
  EXPECT_LT(bead_rms(moved, truth, point_index("B20")), 0.5);
}

TEST(BuildImpute, NeighbourCountIsChecked) {
  BuildOptions o;
  std::string why;
  o.impute_neighbours = 0;
  EXPECT_FALSE(o.check(&why));
  EXPECT_NE(why.find("impute_neighbours"), std::string::npos) << why;
  o.impute_neighbours = 4;
  EXPECT_TRUE(o.check(&why)) << why;
}

}  // namespace
}  // namespace mother::model
