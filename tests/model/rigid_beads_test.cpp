// Rigid beads found from the corpus's data (model/reference.hpp find_rigid_beads): the test's
// rounds must not shrink the set below what a head pose needs when the poses, refitted on fewer
// beads, fit them better and the noise level falls.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>

#include "model/reference.hpp"
#include "tests/model/fixture_util.hpp"
#include "tests/model/synth_util.hpp"

namespace mother::model {
namespace {

struct Session {
  HeadBeads ref;                                       // calibration positions, highest first
  std::vector<std::vector<Bead3>> frames;              // the corpus's pairs
  std::vector<std::vector<cv::Point2d>> direct_blobs;  // every bead the direct view sees
};

// The synthetic face's 12 highest beads over 30 postures: the `rigid` highest are rigid, the rest
// move by `move_mm` between postures; bead `hidden[j].first` is not paired from frame
// `hidden[j].second` on.
// Direct-view noise 0.05 px.
Session make_session(int rigid, double move_mm, std::vector<std::pair<int, int>> hidden = {}) {
  const calib::Rig rig = test::synthetic_rig();
  const PointSet face = synth::face({});
  std::vector<int> order(kBeads);
  for (int b = 0; b < kBeads; ++b) order[b] = b;
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return face.x[a].z() > face.x[b].z(); });
  Session s;
  s.ref.valid.fill(false);
  const int n = 12;
  for (int i = 0; i < n; ++i) s.ref.x[i] = face.x[order[i]], s.ref.valid[i] = true;
  std::mt19937 rng(7);
  std::normal_distribution<double> g(0, 0.05);
  for (int k = 0; k < 30; ++k) {
    const Eigen::Matrix4d cfh =
        test::facing_head_pose(2 * std::sin(0.3 * k), {-118 + std::cos(0.2 * k), 28, 470});
    std::vector<Bead3> beads;
    s.direct_blobs.emplace_back();
    for (int i = 0; i < n; ++i) {
      Eigen::Vector3d x = s.ref.x[i];
      if (i >= rigid)
        x += move_mm * Eigen::Vector3d(std::sin(0.7 * k + i), 0, std::cos(0.9 * k + 2 * i));
      const Eigen::Vector3d xc = cfh.topLeftCorner<3, 3>() * x + cfh.topRightCorner<3, 1>();
      const calib::Rig::Projection pr = rig.project(xc);
      bool gone = false;
      for (const auto& [bead, from] : hidden) gone = gone || (i == bead && k >= from);
      if (!pr.direct_valid) continue;
      const cv::Point2d direct = pr.direct + cv::Point2d(g(rng), g(rng));
      s.direct_blobs.back().push_back(direct);
      if (!pr.mirror_valid || gone) continue;
      Bead3 b;
      b.x_in_camera = xc;
      b.direct = direct;
      b.mirror = pr.mirror;
      beads.push_back(b);
    }
    s.frames.push_back(beads);
  }
  return s;
}

int count_rigid(const HeadBeads& h) {
  int n = 0;
  for (int b = 0; b < kBeads; ++b) n += h.valid[b] && h.rigid[b];
  return n;
}

TEST(RigidBeads, TheRigidBeadsOfACleanCorpusAreFound) {
  // The synthetic face's four highest beads lie in a narrow band: a pose from them extrapolates
  // to the fifth with about 4 × their noise, so this test allows 5 × (the default, 3, is for
  // real faces, whose seed beads spread over forehead, nose and temples).
  Session s = make_session(5, 1.5);
  RigidOptions o;
  o.rigid_noise_factor = 5;
  RigidReport r;
  ASSERT_TRUE(find_rigid_beads(s.frames, test::synthetic_rig(), {}, o, &s.ref, &r).ok())
      << r.table();
  for (int i = 0; i < 12; ++i)
    EXPECT_EQ(s.ref.rigid[i], i < 5) << "bead " << i << "\n" << r.table();
  EXPECT_EQ(r.held_from, 0);
}

// Five seed beads, one never paired (a bead only the direct view sees, as on a real face) and one
// paired in the first 14 of 30 frames only. Round 0 (five seeds) needs four for a pose, so only
// those 14 frames are posed: bead 3 is rigid in all of them, bead 4 unseen. Round 1, with four,
// poses all 30 from three, and bead 3 is now seen in 14 of 30 (< half): the verdict would leave
// three (speaker 1003's corpus went on to two: no pose at all). The hold keeps the four it tested —
// the truth.
TEST(RigidBeads, ARoundThatWouldLeaveTooFewToPoseKeepsTheSetItTested) {
  const calib::Rig rig = test::synthetic_rig();
  RigidOptions o;
  o.seed_share = 5.0 / 12;
  RigidReport r;
  Session s = make_session(5, 1.5, {{4, 0}, {3, 14}});
  ASSERT_TRUE(find_rigid_beads(s.frames, rig, {}, o, &s.ref, &r).ok()) << r.table();
  EXPECT_EQ(count_rigid(s.ref), 4) << r.table();
  for (int i = 0; i < 12; ++i) EXPECT_EQ(s.ref.rigid[i], i < 4) << "bead " << i;  // 4: unseen
  EXPECT_EQ(r.held_from, 3) << r.table();
  EXPECT_NE(r.table().find("is kept"), std::string::npos) << r.table();
  // Without the hold the rounds end on three, fewer than the measurement's pose needs (4).
  Session t = make_session(5, 1.5, {{4, 0}, {3, 14}});
  o.min_rigid_set = 3;
  const base::Status st = find_rigid_beads(t.frames, rig, {}, o, &t.ref, &r);
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message.find("only 3 beads stay rigid"), std::string::npos) << st.message;
}

// Two of the five rigid beads are never paired (the mirror does not see them): the pairs alone
// leave three rigid, too few; the direct view's blobs find all five.
TEST(RigidBeads, BeadsTheMirrorNeverPairsAreTestedOnTheDirectView) {
  const calib::Rig rig = test::synthetic_rig();
  RigidOptions o;
  o.rigid_noise_factor = 5;  // as in the clean test (the synthetic face's narrow seed)
  RigidReport r;
  Session s = make_session(5, 1.5, {{3, 0}, {4, 0}});
  EXPECT_FALSE(find_rigid_beads(s.frames, rig, {}, o, &s.ref, &r).ok()) << r.table();
  const base::Status st = find_rigid_beads(s.frames, rig, {}, o, &s.ref, &r, &s.direct_blobs);
  ASSERT_TRUE(st.ok()) << st.message << "\n" << r.table();
  for (int i = 0; i < 12; ++i)
    EXPECT_EQ(s.ref.rigid[i], i < 5) << "bead " << i << "\n" << r.table();
  EXPECT_EQ(r.seen_direct_only[3], 30) << r.table();
  EXPECT_EQ(r.seen_direct_only[0], 0);
  EXPECT_FALSE(r.direct_fallback.empty());
  EXPECT_NE(r.table().find("direct view alone sees"), std::string::npos) << r.table();
  // Enough from the pairs: the direct view is not consulted (it cannot see motion in depth).
  Session t = make_session(5, 1.5);
  o.direct_below = 5;
  ASSERT_TRUE(find_rigid_beads(t.frames, rig, {}, o, &t.ref, &r, &t.direct_blobs).ok());
  EXPECT_TRUE(r.direct_fallback.empty());
  EXPECT_EQ(count_rigid(t.ref), 5);
}

TEST(BackgroundBlobs, AWarningWhenTheDirectViewHasFarMoreBlobsThanBeads) {
  HeadBeads ref;
  ref.valid.fill(false);
  for (int b = 0; b < 24; ++b) ref.valid[b] = true;
  EXPECT_EQ(background_blob_warning("c.mkv", {20, 25, 30, 24}, ref), "");
  const std::string w = background_blob_warning("c.mkv", {90, 95, 20, 96, 97}, ref);
  EXPECT_NE(w.find("c.mkv: warning: 95 green blobs"), std::string::npos) << w;
  EXPECT_NE(w.find("--min-skin-share"), std::string::npos) << w;
  EXPECT_EQ(background_blob_warning("c.mkv", {}, ref), "");
}

}  // namespace
}  // namespace mother::model
