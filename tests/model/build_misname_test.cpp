// The build's misname check (model/build.hpp, BuildOptions::misname_mm): a bead that took its
// neighbour's place in one posture is left out there and the model built again; a clean corpus
// loses nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "model/build.hpp"
#include "tests/model/synth_util.hpp"

namespace mother::model {
namespace {

std::vector<bool> rigid_first_ten() {
  std::vector<bool> rigid(kPoints, false);
  for (int q = 0; q < 10; ++q) rigid[q] = true;
  return rigid;
}

TEST(BuildMisname, ACleanCorpusLosesNoBead) {
  for (uint64_t seed : {3u, 11u, 29u}) {
    BuildOptions o;
    o.leave_one_out = false;
    FaceModel m;
    BuildReport r;
    std::string why;
    ASSERT_TRUE(build_model(synth::corpus(34, seed, 0.1), rigid_first_ten(), o, &m, &r, &why))
        << why;
    EXPECT_TRUE(r.misname_drops.empty())
        << "seed " << seed << ": " << r.misname_drops[0].bead << " in "
        << r.misname_drops[0].posture << " off " << r.misname_drops[0].off_mm << " mm";
  }
}

TEST(BuildMisname, ABeadOnItsNeighboursBlobIsLeftOutOfThatPosture) {
  std::vector<Posture> ps = synth::corpus(34, 11, 0.1);
  std::vector<PointSet> truth;
  for (const Posture& p : ps) truth.push_back(p.points);
  // B19 (the chin, below the mouth) takes the place of its nearest other bead in posture 7.
  const int b = point_index("B19");
  int nb = -1;
  for (int q = 0; q < kBeads; ++q)
    if (q != b && (nb < 0 || (truth[7].x[q] - truth[7].x[b]).norm() <
                                 (truth[7].x[nb] - truth[7].x[b]).norm()))
      nb = q;
  const double gap = (truth[7].x[nb] - truth[7].x[b]).norm();
  ASSERT_GT(gap, 5.0);
  ps[7].points.x[b] = truth[7].x[nb];
  BuildOptions o;
  o.leave_one_out = false;
  FaceModel kept, checked;
  BuildReport r;
  std::string why;
  ASSERT_TRUE(build_model(ps, rigid_first_ten(), o, &checked, &r, &why)) << why;
  ASSERT_EQ(r.misname_drops.size(), 1u);
  EXPECT_EQ(r.misname_drops[0].bead, "B19");
  EXPECT_EQ(r.misname_drops[0].posture, ps[7].name);
  EXPECT_GT(r.misname_drops[0].off_mm, o.misname_mm);
  o.misname_mm = 0;  // off: the misname stays in the model
  ASSERT_TRUE(build_model(ps, rigid_first_ten(), o, &kept, &r, &why)) << why;
  EXPECT_TRUE(r.misname_drops.empty());
  auto err = [&](const FaceModel& m) {
    return (m.points(m.postures[7].params).x[b] - truth[7].x[b]).norm();
  };
  std::printf("B19 in posture 7 (misnamed %.1f mm off): kept %.2f mm, left out %.2f mm\n", gap,
              err(kept), err(checked));
  EXPECT_LT(err(checked), 1.0);
  EXPECT_LT(err(checked), 0.5 * err(kept));
}

TEST(BuildMisname, ThresholdIsChecked) {
  BuildOptions o;
  std::string why;
  o.misname_mm = -1;
  EXPECT_FALSE(o.check(&why));
  EXPECT_NE(why.find("misname_mm"), std::string::npos) << why;
}

}  // namespace
}  // namespace mother::model
