// Guided PCA, missing-data imputation, leave-one-out and the bad-input refusals, on the made-up
// nonlinear face of synth_util (the simulator's corpus is tested in corpus_test.cpp).
#include "model/guided_pca.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "model/build.hpp"
#include "tests/model/synth_util.hpp"

namespace mother::model {
namespace {

Eigen::MatrixXd stack(const std::vector<Posture>& ps) {
  Eigen::MatrixXd X(ps.size(), kDims);
  for (size_t i = 0; i < ps.size(); ++i) X.row(i) = ps[i].points.flat().transpose();
  return X;
}

TEST(GuidedPca, ExplainsTheNonlinearFaceAndLabelsEachParameter) {
  const auto ps = synth::corpus(34, 3);
  GuidedPca g;
  std::string why;
  ASSERT_TRUE(guided_pca(stack(ps), {}, &g, &why)) << why;
  EXPECT_GT(g.total, 0.95);
  EXPECT_LT(g.total, 1.0);  // the face is nonlinear: not everything is explained
  double sum = 0;
  for (double v : g.variance) {
    EXPECT_GE(v, 0);
    sum += v;
  }
  EXPECT_NEAR(sum, g.total, 1e-12);
  // Unit variance, zero mean parameters.
  for (int k = 0; k < kParams; ++k) {
    EXPECT_NEAR(g.params.col(k).mean(), 0, 1e-9);
    EXPECT_NEAR(g.params.col(k).squaredNorm() / 33, 1, 1e-9);
  }
  for (const LoadingCheck& c : check_loadings(g.basis))
    EXPECT_TRUE(c.ok) << c.name << ": " << c.detail;
}

// The label checks can fail: a basis with two parameters swapped, or a lip gesture in the
// pharyngeal slot, is refused by name.
TEST(GuidedPca, LabelChecksRefuseASwappedOrLipOnlyBasis) {
  const auto ps = synth::corpus(34, 3);
  GuidedPca g;
  std::string why;
  ASSERT_TRUE(guided_pca(stack(ps), {}, &g, &why)) << why;
  auto ok_of = [](const Basis& b, const std::string& name) {
    for (const LoadingCheck& c : check_loadings(b))
      if (c.name == name) return c.ok;
    ADD_FAILURE() << "no check named " << name;
    return false;
  };
  ASSERT_TRUE(ok_of(g.basis, "pharyngeal"));
  Basis lip_only = g.basis;
  lip_only.col(kPharyngeal) = g.basis.col(kLipClosing);  // the skin's share is the lips' own
  EXPECT_FALSE(ok_of(lip_only, "pharyngeal"));
  Basis swapped = g.basis;
  swapped.col(kJawOpening).swap(swapped.col(kLipProtrusion));
  EXPECT_FALSE(ok_of(swapped, "jaw_opening"));
  EXPECT_FALSE(ok_of(swapped, "lip_protrusion"));
}

TEST(GuidedPca, JawOpeningFollowsTheHiddenJawRotation) {
  std::vector<synth::Hidden> hidden;
  const auto ps = synth::corpus(34, 5, 0.05, &hidden);
  GuidedPca g;
  std::string why;
  ASSERT_TRUE(guided_pca(stack(ps), {}, &g, &why)) << why;
  Eigen::VectorXd jaw(34), prot(34);
  for (int i = 0; i < 34; ++i) jaw(i) = hidden[i].jaw_deg, prot(i) = hidden[i].protrusion;
  auto corr = [](Eigen::VectorXd a, Eigen::VectorXd b) {
    a.array() -= a.mean();
    b.array() -= b.mean();
    return a.dot(b) / (a.norm() * b.norm());
  };
  EXPECT_GT(corr(g.params.col(kJawOpening), jaw), 0.97);  // positive = open
  EXPECT_GT(corr(g.params.col(kLipProtrusion), prot), 0.8);
}

TEST(GuidedPca, ImputesMissingPointsInsteadOfDroppingThem) {
  const auto ps = synth::corpus(34, 7, 0.05);
  Eigen::MatrixXd X = stack(ps), full = X;
  std::mt19937 rng(1);
  std::vector<std::pair<int, int>> hidden;
  for (int r = 0; r < 34; ++r)
    for (int k = 0; k < kPoints; ++k)
      if (k != kUT && rng() % 20 == 0) {
        X.block<1, 3>(r, 3 * k).setConstant(std::nan(""));
        hidden.push_back({r, k});
      }
  ASSERT_GT(hidden.size(), 50u);
  GuidedPca g;
  std::string why;
  ASSERT_TRUE(guided_pca(X, {}, &g, &why)) << why;
  EXPECT_EQ(g.imputed_values, int(3 * hidden.size()));
  EXPECT_GT(g.iterations, 1);
  double e = 0, e_mean = 0;
  for (auto [r, k] : hidden) {
    e += (g.completed.block<1, 3>(r, 3 * k) - full.block<1, 3>(r, 3 * k)).squaredNorm();
    e_mean += (g.mean.segment<3>(3 * k).transpose() - full.block<1, 3>(r, 3 * k)).squaredNorm();
  }
  e = std::sqrt(e / hidden.size());
  e_mean = std::sqrt(e_mean / hidden.size());
  EXPECT_LT(e, 0.6);            // mm: recovered from the other points
  EXPECT_LT(e, 0.25 * e_mean);  // far better than filling in the mean posture
}

TEST(GuidedPca, RefusesTooFewPosturesAndAPointNeverSeen) {
  const auto ps = synth::corpus(6, 1);
  GuidedPca g;
  std::string why;
  EXPECT_FALSE(guided_pca(stack(ps), {}, &g, &why));
  EXPECT_NE(why.find("at least 7"), std::string::npos) << why;
  Eigen::MatrixXd X = stack(synth::corpus(10, 1));
  X.col(3 * 40 + 1).setConstant(std::nan(""));
  EXPECT_FALSE(guided_pca(X, {}, &g, &why));
  EXPECT_NE(why.find("L09"), std::string::npos) << why;
}

TEST(GuidedPca, FitParamsRecoversTheParametersOfAModelPosture) {
  const auto ps = synth::corpus(34, 11);
  GuidedPca g;
  std::string why;
  ASSERT_TRUE(guided_pca(stack(ps), {}, &g, &why));
  Eigen::Matrix<double, 6, 1> p;
  p << 1.5, -0.7, 2.0, 0.3, -1.1, 0.8;
  Eigen::VectorXd x = g.mean + g.basis * p;
  for (int k = 40; k < 50; ++k) x.segment<3>(3 * k).setConstant(std::nan(""));  // some missing
  const Eigen::VectorXd q = fit_params(g.mean, g.basis, x);
  EXPECT_LT((q - p).norm(), 1e-4);
}

TEST(Build, LeaveOneOutAndBadPostures) {
  auto ps = synth::corpus(34, 13);
  FaceModel m;
  BuildReport r;
  std::string why;
  ASSERT_TRUE(build_model(ps, {}, {}, &m, &r, &why)) << why;
  ASSERT_EQ(r.loo_per_posture_mm.size(), 34u);
  EXPECT_GT(r.loo_rmse_mm, 0.05);  // noise alone is 0.05 mm per coordinate
  EXPECT_LT(r.loo_rmse_mm, 1.0);
  EXPECT_EQ(m.postures.size(), 34u);
  EXPECT_EQ(m.postures[3].name, "P3");
  // A posture with most beads missing is refused by name.
  for (int b = 0; b < 20; ++b) ps[7].points.valid[b] = false;
  EXPECT_FALSE(build_model(ps, {}, {}, &m, &r, &why));
  EXPECT_NE(why.find("'P7'"), std::string::npos) << why;
  ps.resize(5);
  EXPECT_FALSE(build_model(ps, {}, {}, &m, &r, &why));
  EXPECT_NE(why.find("5 postures"), std::string::npos) << why;
}

}  // namespace
}  // namespace mother::model
