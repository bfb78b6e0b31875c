// Mesh topology, jaw kinematics, model.yaml / points.json / labels round trips.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>

#include "model/build.hpp"
#include "model/face_model.hpp"
#include "tests/model/synth_util.hpp"

namespace mother::model {
namespace {

std::string tmp(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("mother_model_" + name)).string();
}

TEST(Mesh, PaperCountsAndLipInterpolationThroughThePoints) {
  const PointSet p = synth::face({});
  const Topology t = build_topology(p);
  EXPECT_EQ(t.quads.size(), 144u);
  EXPECT_EQ(t.sewing.size(), 39u);
  EXPECT_GT(t.skin.size(), 20u);
  const auto v = mesh_vertices(t, p);
  for (const auto& q : t.quads)
    for (int i : q) ASSERT_TRUE(i >= 0 && i < t.vertex_count());
  std::set<int> used;
  for (const auto& tr : t.sewing) used.insert(tr.begin(), tr.end());
  int beads = 0;
  for (int i : used) beads += i < kBeads;
  EXPECT_EQ(beads, 15);
  // The mid column (s = 0) of the upper lip's outer row passes through L06 (s = 0) up to the
  // least-squares smoothing; the inner row through L17.
  const int per_lip = (t.lip_cols - 1) * (t.lip_rows + 1);
  const int mid = kPoints + (t.lip_cols / 2 - 1) * (t.lip_rows + 1);
  EXPECT_LT((v[mid] - p.x[kFirstLip + 5]).norm(), 0.3);
  EXPECT_LT((v[mid + t.lip_rows] - p.x[kFirstLip + 16]).norm(), 0.3);
  EXPECT_LT((v[mid + per_lip + t.lip_rows] - p.x[kFirstLip + 21]).norm(), 0.3);  // L22
  // Weights of every lip vertex sum to one (affine: the mesh moves with the points).
  for (int r = 0; r < t.lip_weights.rows(); ++r) EXPECT_NEAR(t.lip_weights.row(r).sum(), 1, 1e-9);
}

TEST(Jaw, RecoversTheCondyleOfAPureRotation) {
  // LT on a circle about the condyle, opening linear in p1, advance linear in p5.
  const Eigen::Vector3d C(synth::kCondyleX, 0, synth::kCondyleZ), lt0(-1.5, 0, -1);
  std::vector<Eigen::Vector3d> lt;
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(30, 6);
  for (int i = 0; i < 30; ++i) {
    const double th = (i - 14.5) / 14.5 * 0.18, adv = ((i * 7) % 11 - 5) * 0.3;
    P(i, 0) = th / 0.1, P(i, 4) = adv / 1.5;
    const Eigen::Matrix3d R = Eigen::AngleAxisd(th, Eigen::Vector3d::UnitY()).toRotationMatrix();
    lt.push_back(C + R * (lt0 - C) + Eigen::Vector3d(adv, 0, 0));
  }
  JawKinematics j;
  std::string why;
  ASSERT_TRUE(fit_jaw(lt, P, &j, &why)) << why;
  EXPECT_LT(j.rms_mm, 0.05);
  EXPECT_NEAR(j.condyle_in_head.x(), C.x(), 8);
  EXPECT_NEAR(j.condyle_in_head.z(), C.z(), 8);
  EXPECT_NEAR(j.rad_per_param(0), 0.1, 0.01);
  EXPECT_NEAR(j.mm_per_param(4), 1.5, 0.1);
  // head_from_rest moves the rest LT where the fit says.
  Eigen::Matrix<double, 6, 1> p = Eigen::Matrix<double, 6, 1>::Zero();
  p(0) = P(3, 0), p(4) = P(3, 4);
  const Eigen::Vector4d q = j.head_from_rest(p) * j.lt_rest.homogeneous();
  EXPECT_LT((q.head<3>() - lt[3]).norm(), 0.5);
}

TEST(ModelFile, RoundTrip) {
  const auto ps = synth::corpus(20, 21);
  FaceModel m;
  BuildReport r;
  std::string why;
  BuildOptions o;
  o.leave_one_out = false;
  ASSERT_TRUE(build_model(ps, std::vector<bool>(64, false), o, &m, &r, &why)) << why;
  const std::string path = tmp("model.yaml");
  ASSERT_TRUE(m.save(path).ok());
  FaceModel n;
  base::Status s = FaceModel::load(path, &n);
  ASSERT_TRUE(s.ok()) << s.message;
  EXPECT_LT((n.mean - m.mean).norm(), 1e-6);
  EXPECT_LT((n.basis - m.basis).norm(), 1e-6);
  EXPECT_EQ(n.postures.size(), 20u);
  EXPECT_EQ(n.postures[4].name, "P4");
  EXPECT_EQ(n.topology.quads, m.topology.quads);
  EXPECT_EQ(n.topology.sewing, m.topology.sewing);
  EXPECT_EQ(n.topology.skin, m.topology.skin);
  EXPECT_NEAR(n.jaw.condyle_in_head.x(), m.jaw.condyle_in_head.x(), 1e-6);
  EXPECT_NEAR(n.variance_total, m.variance_total, 1e-9);
  // A posture of the model is fitted back.
  Params p;
  p << 1, 2, -1, 0.5, 0, -2;
  EXPECT_LT((n.fit(n.points(p)) - p).norm(), 1e-4);
  // Damaged files are refused with the path in the message.
  std::ofstream(path) << "format: mother-model-1\npoint_names: [a]\n";
  s = FaceModel::load(path, &n);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message.find(path), std::string::npos);
  std::remove(path.c_str());
}

TEST(PointsFile, RoundTripKeepsMissingPoints) {
  PointsFile pf;
  pf.rigid[3] = true;
  MeasuredFrame f;
  f.index = 12;
  f.label = "a";
  f.points = synth::face({});
  f.points.valid[5] = false;
  f.camera_from_head = Eigen::Matrix4d::Identity();
  (*f.camera_from_head)(0, 3) = 12.5;
  pf.frames.push_back(f);
  f.index = 13;
  f.label = "";
  f.camera_from_head.reset();
  pf.frames.push_back(f);
  const std::string path = tmp("points.json");
  ASSERT_TRUE(save_points(path, pf).ok());
  PointsFile q;
  ASSERT_TRUE(load_points(path, &q).ok());
  ASSERT_EQ(q.frames.size(), 2u);
  EXPECT_TRUE(q.rigid[3]);
  EXPECT_EQ(q.frames[0].label, "a");
  EXPECT_FALSE(q.frames[0].points.valid[5]);
  EXPECT_TRUE(q.frames[0].points.valid[6]);
  EXPECT_LT((q.frames[0].points.x[6] - f.points.x[6]).norm(), 1e-9);
  EXPECT_NEAR((*q.frames[0].camera_from_head)(0, 3), 12.5, 1e-12);
  EXPECT_FALSE(q.frames[1].camera_from_head.has_value());
  std::remove(path.c_str());
}

TEST(Labels, InconsistentLabelsAreRefused) {
  Labels l;
  l.frames = 100;
  l.segments = {{"a", 0, 9, 5}, {"i", 10, 19, 15}};
  std::string why;
  EXPECT_TRUE(l.check(&why)) << why;
  const std::string path = tmp("labels.yaml");
  ASSERT_TRUE(save_labels(path, l).ok());
  Labels m;
  ASSERT_TRUE(load_labels(path, &m).ok());
  ASSERT_EQ(m.segments.size(), 2u);
  EXPECT_EQ(m.segments[1].center, 15);
  l.segments.push_back({"a", 20, 29, 25});
  EXPECT_FALSE(l.check(&why));
  EXPECT_NE(why.find("'a'"), std::string::npos);
  l.segments.back() = {"o", 15, 29, 25};
  EXPECT_FALSE(l.check(&why));
  // Labels naming a frame that was not measured.
  PointsFile pf;
  MeasuredFrame f;
  f.index = 5;
  pf.frames.push_back(f);
  l.segments.pop_back();
  std::vector<Posture> ps;
  EXPECT_FALSE(select_postures(pf, &l, &ps, &why));
  EXPECT_NE(why.find("'i'"), std::string::npos) << why;
  std::remove(path.c_str());
}

}  // namespace
}  // namespace mother::model
