// Bead names over a corpus (model/label.hpp): a frame named after a far
// posture (jaw wide open, ghost pairs around), and the corpus fixture measured end to end
// against the simulator's truth (bead RMS, misnamed count).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <random>

#include "model/label.hpp"
#include "tests/model/synth_util.hpp"

namespace mother::model {
namespace {

const std::string kDir = std::string(MOTHER_SOURCE_DIR) + "/fixtures/";

// The prior is the rest face; the frame opens the jaw by 5° and protrudes the lips (the step
// between neighbouring postures of the propagation chain: larger jumps are what the chain
// avoids), and every real bead has a ghost candidate 6–9 mm off. Every name given must be
// right, and most beads must be named.
TEST(BeadsLabel, FarPostureNamedWithoutSwaps) {
  const PointSet rest = synth::face({});
  synth::Hidden h;
  h.jaw_deg = 5, h.protrusion = 1;
  const PointSet open = synth::face(h);
  std::array<Eigen::Vector3d, kBeads> prior;
  std::array<bool, kBeads> valid{};
  std::vector<bool> rigid(kBeads, false);
  for (int b = 0; b < kBeads; ++b) prior[b] = rest.x[b], valid[b] = true, rigid[b] = b < 10;
  std::vector<BeadCandidate> c;
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 0.1);
  std::uniform_real_distribution<double> off(6, 9);
  for (int b = 0; b < kBeads; ++b) {
    if (b == 20) continue;  // hidden in one view: no candidate
    const Eigen::Vector3d n(noise(rng), noise(rng), noise(rng));
    c.push_back({b, b, open.x[b] + n, 0.2, {}, {}});
    const Eigen::Vector3d dir = Eigen::Vector3d(noise(rng), noise(rng), 1).normalized();
    c.push_back({b, 100 + b, open.x[b] + off(rng) * dir, 0.5, {}, {}});  // a ghost pair
  }
  std::array<Eigen::Vector3d, kBeads> pred;
  const std::array<int, kBeads> name = label_frame(c, prior, valid, rigid, {}, &pred);
  int named = 0;
  for (int b = 0; b < kBeads; ++b) {
    if (name[b] < 0) continue;
    ++named;
    EXPECT_LT((c[name[b]].x_in_head - open.x[b]).norm(), 1.0) << point_names()[b];
  }
  EXPECT_EQ(name[20], -1);
  EXPECT_GE(named, 26);
}

// The corpus fixture, measured from its recording (true rig, bead reference from the
// calibration recording, names from the calibration's chart): every posture has most of its
// beads, none misnamed, and the bead points are within 0.4 mm RMS of the truth.
TEST(BeadsLabel, CorpusFixtureNamesEveryPostureRight) {
  Truth truth, chart;
  ASSERT_TRUE(load_truth(kDir + "corpus.truth.json", &truth).ok());
  ASSERT_TRUE(load_truth(kDir + "calib.truth.json", &chart).ok());
  Labels labels;
  ASSERT_TRUE(load_labels(kDir + "corpus.labels.yaml", &labels).ok());
  calib::TargetLayout layout;
  ASSERT_TRUE(calib::TargetLayout::load(kDir + "target.yaml", &layout).ok());
  HeadBeads ref;
  std::string log;
  ASSERT_TRUE(
      head_beads_from_calibration(kDir + "calib.mkv", truth.rig, layout, {}, &chart, &ref, &log)
          .ok());
  PointsFile pf;
  capture::Status s =
      measure_recording(kDir + "corpus.mkv", truth.rig, ref, &labels, {}, "", &pf, &log);
  ASSERT_TRUE(s.ok()) << s.message;
  std::vector<PointSet> meas, tru;
  int misnamed = 0;
  for (const MeasuredFrame& f : pf.frames) {
    if (f.label.empty()) continue;
    const TruthFrame* t = truth.frame(f.index);
    ASSERT_NE(t, nullptr);
    meas.push_back(f.points), tru.push_back(t->points);
    misnamed += count_misnamed(f.points, t->points);
    EXPECT_GE(f.points.count_valid(PointGroup::kBead), 17) << f.label;
  }
  ASSERT_EQ(meas.size(), 34u);
  EXPECT_EQ(misnamed, 0);
  int n = 0;
  const double rms = rms_distance(meas, tru, PointGroup::kBead, &n);
  EXPECT_GT(n, 34 * 20);
  std::printf("corpus fixture beads: %.3f mm RMS over %d points\n", rms, n);
  EXPECT_LT(rms, 0.40);  // 0.336 measured (0.42 before the pixel pose and the guided chroma)
}

}  // namespace
}  // namespace mother::model
