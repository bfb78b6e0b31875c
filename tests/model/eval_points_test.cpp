// Evaluation-only name matching (model/eval_points.hpp): a name is an identity over the session,
// so one posture's misname counts once and does not decide which truth bead a name stands for.
#include "model/eval_points.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace mother::model {
namespace {

// Truth: beads 0..9 on a line 10 mm apart, moving down 1 mm per posture. Ours: the same beads
// under shifted names (ours b = truth (b + 3) % 10), measured 0.2 mm off.
struct Session {
  std::vector<PointSet> meas, tru;
};

Session session(int postures) {
  Session s;
  for (int k = 0; k < postures; ++k) {
    PointSet t, m;
    for (int b = 0; b < 10; ++b) t.set(b, Eigen::Vector3d(10.0 * b, 0, -1.0 * k));
    for (int b = 0; b < 10; ++b)
      m.set(b, t.x[(b + 3) % 10] + Eigen::Vector3d(0.2, 0, 0) * std::cos(b + k));
    s.meas.push_back(m), s.tru.push_back(t);
  }
  return s;
}

TEST(EvalNames, OnePosturesMisnameCountsOnce) {
  Session s = session(12);
  // In the first posture, ours 5 (truth 8) is missing and ours 4 (truth 7) took truth 8's blob.
  s.meas[0].valid[5] = false;
  s.meas[0].x[4] = s.tru[0].x[8];
  const NameMatch m = match_bead_names(s.meas, s.tru);
  for (int b = 0; b < 10; ++b) EXPECT_EQ(m.truth_of[b], (b + 3) % 10) << "our bead " << b;
  for (int b = 10; b < kBeads; ++b) EXPECT_EQ(m.truth_of[b], -1) << "our bead " << b;
  const nlohmann::json j = point_errors(s.meas, m.renamed(s.tru), {});
  EXPECT_EQ(j["misnamed"].get<int>(), 1) << j["misnamed_beads"].dump();
  EXPECT_LT(j["errors_mm"]["beads"].get<double>(), 1.0);
}

TEST(EvalNames, FarBeadStaysUnmatched) {
  Session s = session(4);
  for (PointSet& p : s.meas) p.x[2] += Eigen::Vector3d(0, 6.0, 0);  // 6 mm off everything
  const NameMatch m = match_bead_names(s.meas, s.tru);
  EXPECT_EQ(m.truth_of[2], -1);
  EXPECT_EQ(m.truth_of[3], 6);
  const nlohmann::json j = point_errors(s.meas, m.renamed(s.tru), {});
  EXPECT_EQ(j["misnamed"].get<int>(), 4);  // unmatched: misnamed wherever measured
}

}  // namespace
}  // namespace mother::model
