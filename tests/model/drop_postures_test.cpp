// build-model leaves out a few postures that measured no beads (a frame the head pose missed),
// names them, and refuses when there are many (model/build.hpp drop_thin_postures).
#include <gtest/gtest.h>

#include "model/build.hpp"
#include "tests/model/synth_util.hpp"

namespace mother::model {
namespace {

void clear_beads(Posture* p) {
  for (int b = 0; b < kBeads; ++b) p->points.valid[b] = false;
}

TEST(DropThinPostures, AFewPosturesWithoutBeadsAreLeftOutAndNamed) {
  std::vector<Posture> ps = synth::corpus(30, 3);
  clear_beads(&ps[7]);
  clear_beads(&ps[19]);
  const std::string name7 = ps[7].name + " (frame " + std::to_string(ps[7].frame) + ")";
  const std::vector<std::string> dropped = drop_thin_postures(&ps, {});
  ASSERT_EQ(dropped.size(), 2u);
  EXPECT_EQ(dropped[0], name7);
  EXPECT_EQ(ps.size(), 28u);
  FaceModel m;
  BuildReport r;
  std::string why;
  BuildOptions o;
  o.leave_one_out = false;
  EXPECT_TRUE(build_model(ps, std::vector<bool>(kPoints, false), o, &m, &r, &why)) << why;
}

TEST(DropThinPostures, ManyArePosturesLeftAloneAndTheBuildNamesTheFirst) {
  std::vector<Posture> ps = synth::corpus(30, 3);
  for (int i : {2, 5, 8, 11}) clear_beads(&ps[size_t(i)]);  // 4 of 30 > 10 %
  EXPECT_TRUE(drop_thin_postures(&ps, {}).empty());
  EXPECT_EQ(ps.size(), 30u);
  FaceModel m;
  BuildReport r;
  std::string why;
  EXPECT_FALSE(build_model(ps, std::vector<bool>(kPoints, false), {}, &m, &r, &why));
  EXPECT_NE(why.find("posture '" + ps[2].name + "'"), std::string::npos) << why;
  BuildOptions none;
  none.max_dropped_share = 0;  // every posture needed
  std::vector<Posture> one = synth::corpus(30, 3);
  clear_beads(&one[4]);
  EXPECT_TRUE(drop_thin_postures(&one, none).empty());
}

}  // namespace
}  // namespace mother::model
