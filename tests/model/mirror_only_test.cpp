// Beads only the mirror sees (model/mirror_only.hpp): located where their mirror rays over a
// turning head meet, never from one pose; and the ghost pair such a bead makes with a named
// neighbour's direct blob (label_frame with the reference's mirror_only) resolved to the real
// pair, or the bead refused when its own mirror blob is not there.
#include "model/mirror_only.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "model/label.hpp"
#include "tests/model/fixture_util.hpp"

namespace mother::model {
namespace {

Eigen::Matrix4d head_pose(double yaw_deg, double pitch_deg) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  // Head frame: +x forward (toward the camera), +z up; camera: +z forward, +y down.
  Eigen::Matrix3d base;
  base << 0, -1, 0, 0, 0, -1, -1, 0, 0;
  T.topLeftCorner<3, 3>() =
      base * (Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitZ()) *
              Eigen::AngleAxisd(pitch_deg * M_PI / 180, Eigen::Vector3d::UnitY()))
                 .toRotationMatrix();
  T.topRightCorner<3, 1>() = Eigen::Vector3d(-120, 15, 480);
  return T;
}

Eigen::Matrix4d inverse(const Eigen::Matrix4d& T) {
  Eigen::Matrix4d I = Eigen::Matrix4d::Identity();
  I.topLeftCorner<3, 3>() = T.topLeftCorner<3, 3>().transpose();
  I.topRightCorner<3, 1>() = -I.topLeftCorner<3, 3>() * T.topRightCorner<3, 1>();
  return I;
}

Eigen::Vector3d to(const Eigen::Matrix4d& T, const Eigen::Vector3d& x) {
  return T.topLeftCorner<3, 3>() * x + T.topRightCorner<3, 1>();
}

TEST(MirrorOnly, BeadsAreLocatedWhereTheirMirrorRaysMeet) {
  const calib::Rig rig = test::synthetic_rig();
  const std::vector<Eigen::Vector3d> beads = {{5, 30, -25}, {-20, 25, -50}, {0, 35, 10}};
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0, 0.1);  // px
  std::uniform_real_distribution<double> stray(0, 1);
  auto session = [&](double turn_deg, int* seen) {
    std::vector<MirrorRay> rays;
    *seen = 0;
    for (int f = 0; f < 40; ++f) {
      const double a = turn_deg * std::sin(f * 0.3), p = 0.4 * turn_deg * std::cos(f * 0.23);
      const Eigen::Matrix4d cfh = head_pose(a, p), hfc = inverse(cfh);
      for (const Eigen::Vector3d& b : beads) {
        const calib::Rig::Projection pr = rig.project(to(cfh, b));
        if (!pr.mirror_valid) continue;
        ++*seen;
        rays.push_back(mirror_ray(rig, pr.mirror + cv::Point2d(noise(rng), noise(rng)), hfc, f));
      }
      // A stray blob per frame (a glint, a bead's ghost): its rays meet nowhere in particular.
      const cv::Rect r(rig.split.mirror.x, rig.split.mirror.y, rig.split.mirror.w,
                       rig.split.mirror.h);
      rays.push_back(mirror_ray(
          rig, cv::Point2d(r.x + stray(rng) * r.width, r.y + stray(rng) * r.height), hfc, f));
    }
    return rays;
  };
  int seen = 0;
  const std::vector<Eigen::Vector3d> got = locate_mirror_only(session(8, &seen), 40, {});
  ASSERT_GT(seen, 100);
  ASSERT_EQ(got.size(), beads.size());
  for (const Eigen::Vector3d& b : beads) {
    double best = 1e9;
    for (const Eigen::Vector3d& g : got) best = std::min(best, (g - b).norm());
    EXPECT_LT(best, 0.5) << "bead at " << b.transpose() << ": nearest located " << best << " mm";
  }
  // A head that does not turn: one direction per bead, no depth, nothing located.
  EXPECT_TRUE(locate_mirror_only(session(0, &seen), 40, {}).empty());
}

TEST(MirrorOnly, KnownBeadsUnpairedBlobsDoNotCrowdOutTheMirrorOnlyOnes) {
  // The calibration's two-view beads leave their mirror blobs unpaired in some frames; those
  // rays meet at the known beads. With more of them than max_points, the search must still
  // reach the beads only the mirror sees (the corpus fixture: 14 of the first 16 points found
  // were known beads, and a ghost pair went unresolved: 8 misnamed beads).
  const calib::Rig rig = test::synthetic_rig();
  std::vector<Eigen::Vector3d> known;
  for (int i = 0; i < 8; ++i) known.push_back({-30.0 + 4 * i, 20.0 + 3 * (i % 3), -40.0 + 9 * i});
  const std::vector<Eigen::Vector3d> only = {{5, 30, -25}, {-20, 25, -50}};
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0, 0.1);  // px
  std::vector<MirrorRay> rays;
  for (int f = 0; f < 40; ++f) {
    const Eigen::Matrix4d cfh = head_pose(8 * std::sin(f * 0.3), 3.2 * std::cos(f * 0.23));
    const Eigen::Matrix4d hfc = inverse(cfh);
    for (int list = 0; list < 2; ++list)
      for (const Eigen::Vector3d& b : list ? only : known) {
        const calib::Rig::Projection pr = rig.project(to(cfh, b));
        if (pr.mirror_valid)
          rays.push_back(mirror_ray(rig, pr.mirror + cv::Point2d(noise(rng), noise(rng)), hfc, f));
      }
  }
  MirrorOnlyOptions o;
  o.max_points = 2;
  const std::vector<Eigen::Vector3d> got = locate_mirror_only(rays, 40, o, known, 2.0);
  ASSERT_EQ(got.size(), only.size());
  for (const Eigen::Vector3d& b : only) {
    double best = 1e9;
    for (const Eigen::Vector3d& g : got) best = std::min(best, (g - b).norm());
    EXPECT_LT(best, 0.5) << "bead at " << b.transpose() << ": nearest located " << best << " mm";
  }
  // Without the known beads the budget goes to them.
  const std::vector<Eigen::Vector3d> crowded = locate_mirror_only(rays, 40, o);
  int near_known = 0;
  for (const Eigen::Vector3d& g : crowded)
    for (const Eigen::Vector3d& k : known) near_known += (g - k).norm() < 2.0;
  EXPECT_GT(near_known, 0);
}

TEST(MirrorOnly, GhostPairOfANamedBeadIsResolvedByTheMirrorOnlyBead) {
  const calib::Rig rig = test::synthetic_rig();
  const Eigen::Matrix4d cfh = head_pose(3, 0), hfc = inverse(cfh);
  const Eigen::Vector3d xb(5, 30, -25);  // the named bead, head frame
  // A bead 4 mm behind it on its direct ray: hidden in the direct view, its mirror blob on the
  // epipolar curve of the named bead's direct blob, so (b's direct, its mirror) is a perfect
  // ghost pair at its position.
  const Eigen::Vector3d ray = (to(cfh, xb)).normalized();
  const Eigen::Vector3d xq = to(hfc, to(cfh, xb) + 4 * ray);
  const calib::Rig::Projection pb = rig.project(to(cfh, xb)), pq = rig.project(to(cfh, xq));
  ASSERT_TRUE(pb.direct_valid && pb.mirror_valid && pq.mirror_valid);
  ASSERT_GT(cv::norm(pb.mirror - pq.mirror), 2.5);  // two blobs in the mirror
  const MeasureOptions o;
  std::vector<Blob> d = {{pb.direct, 10, 0}}, m = {{pb.mirror, 6, 0}, {pq.mirror, 6, 0}};
  const std::vector<BeadCandidate> c = bead_candidates(d, m, rig, hfc, o);
  ASSERT_EQ(c.size(), 2u);
  const int real = (c[0].x_in_head - xb).norm() < 0.1 ? 0 : 1, ghost = 1 - real;
  ASSERT_LT((c[size_t(ghost)].x_in_head - xq).norm(), 0.1);
  std::array<Eigen::Vector3d, kBeads> prior;
  prior.fill(Eigen::Vector3d(0, 0, 100));
  std::array<bool, kBeads> valid{};
  const int b = 20;
  valid[b] = true;
  prior[b] = xq + Eigen::Vector3d(0.2, 0, 0);  // a prediction biased toward the ghost
  const std::vector<bool> rigid(kBeads, false);
  HeadBeads ref;
  ref.valid = valid, ref.x = prior;
  ref.x[b] = xb;  // the calibration's position
  // Without the mirror-only bead, the prediction decides: the ghost.
  EXPECT_EQ(label_frame(c, prior, valid, rigid, o, nullptr, &rig, cfh, &ref)[b], ghost);
  ref.mirror_only = {xq};
  EXPECT_EQ(label_frame(c, prior, valid, rigid, o, nullptr, &rig, cfh, &ref)[b], real);
  // The named bead's own mirror blob not detected: only the ghost pair is left, and refused.
  const std::vector<BeadCandidate> c1 = bead_candidates(d, {{pq.mirror, 6, 0}}, rig, hfc, o);
  ASSERT_EQ(c1.size(), 1u);
  EXPECT_EQ(label_frame(c1, prior, valid, rigid, o, nullptr, &rig, cfh, &ref)[b], -1);
  // A prediction at the real bead keeps it, with the mirror-only bead known too.
  prior[b] = xb;
  EXPECT_EQ(label_frame(c, prior, valid, rigid, o, nullptr, &rig, cfh, &ref)[b], real);
}

}  // namespace
}  // namespace mother::model
