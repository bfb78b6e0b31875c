// Lips from the generic lip model fitted to the blue contours of both views; never-seen points
// filled from a chart.
#include "model/lips.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>

#include "capture/decode.hpp"
#include "capture/recording.hpp"
#include "model/build.hpp"
#include "model/chroma_restore.hpp"
#include "model/eval_truth.hpp"
#include "model/incisors.hpp"
#include "model/measure.hpp"
#include "synth_util.hpp"

namespace mother::model {
namespace {

const std::string kDir = std::string(MOTHER_SOURCE_DIR) + "/fixtures/";

// A recording's frames (decoded) with its truth; `only`: the labelled central frames.
struct Session {
  Truth truth;
  std::map<int, cv::Mat> bgr;
  std::map<int, std::string> names;
  bool ok = false;
};
Session load_session(const std::string& base, bool central_only, const std::string& dir = kDir) {
  Session s;
  if (!load_truth(dir + base + ".truth.json", &s.truth).ok()) return s;
  Labels labels;
  if (central_only && !load_labels(dir + base + ".labels.yaml", &labels).ok()) return s;
  for (const Segment& g : labels.segments) s.names[g.central_frame()] = g.name;
  capture::RecordingReader r;
  if (!r.open(dir + base + ".mkv").ok()) return s;
  capture::Frame fr;
  capture::Decoder dec;
  for (int i = 0; r.read(&fr).ok(); ++i) {
    if (central_only && !s.names.count(i)) continue;
    cv::Mat bgr;
    if (!decode_restored(dec, fr, MeasureOptions{}.jpeg_restore, &bgr).ok()) return s;
    s.bgr[i] = bgr;
  }
  s.ok = !s.bgr.empty();
  return s;
}

struct Charts {
  Truth calib;
  LipChart lips;
  JawChart jaw;
  bool ok = false;
};
const Charts& charts() {
  static Charts c = [] {
    Charts x;  // another session's posture (biting the target) as the speaker's lip shape
    x.ok = load_truth(kDir + "calib.truth.json", &x.calib).ok() &&
           lip_chart_from(x.calib.frames[0].points, &x.lips) &&
           jaw_chart_from(x.calib.frames[0].points, x.calib.rigid, {}, &x.jaw);
    return x;
  }();
  return c;
}
const Session& corpus() {
  static Session s = load_session("corpus", true);
  return s;
}

// As measure_recording does: the chart's lower lip carried by the jaw (from the chin beads).
LipChart carried(const PointSet& frame) {
  const Charts& c = charts();
  LipChart out = c.lips;
  Eigen::Matrix4d jaw;
  if (jaw_from_chin(c.jaw, frame, &jaw))
    for (int i = 0; i < kLipPoints; ++i)
      if (lip_is_lower(i))
        out[i] = jaw.topLeftCorner<3, 3>() * c.lips[i] + jaw.topRightCorner<3, 1>();
  return out;
}

bool training_frames(const std::string& dir, const std::string& base,
                     std::vector<LipTrainingFrame>* out, std::string* why);

// The fixtures' speaker's feature bias for the true chart (model/lips.hpp), from another
// recording of that speaker (apa-ipi-upu) against its truth, as a training session gives it.
const LipBias& speaker_bias() {
  static const LipBias b = [] {
    std::vector<LipTrainingFrame> frames;
    std::string why;
    return training_frames(kDir, "apa-ipi-upu", &frames, &why) && !frames.empty()
               ? frames[0].bias
               : LipBias(LipBias::Constant(1e9));
  }();
  return b;
}

TEST(Lips, FitsTheOpenMouthOfTheCorpus) {
  const Session& s = corpus();
  ASSERT_TRUE(s.ok && charts().ok);
  const TruthFrame* t = s.truth.frame(1);  // "a"
  ASSERT_NE(t, nullptr);
  LipMeasurement m;
  std::string why;
  ASSERT_TRUE(fit_lips(s.bgr.at(1), s.truth.rig, t->camera_from_head, carried(t->points),
                       speaker_bias(), {}, &m, &why))
      << why;
  EXPECT_TRUE(m.open);  // lips apart
  double s2 = 0, chart2 = 0;
  for (int i = 0; i < kLipPoints; ++i) {
    const Eigen::Vector3d truth = t->points.x[kFirstLip + i];
    s2 += (m.x[i] - truth).squaredNorm();
    chart2 += (charts().lips[i] - truth).squaredNorm();
    EXPECT_LT((m.x[i] - truth).norm(), 3.0) << point_names()[kFirstLip + i];
  }
  // Measured 1.15 mm RMS, worst 2.68 mm (L03, near the corner), aperture 0.98 mm too wide, since
  // the simulator warps its lens in linear light (0.81 mm before): the blueness crossings are
  // taken on encoded values, whose blur profile changed. The corpus-wide figure is the next test.
  const double rms = std::sqrt(s2 / kLipPoints), chart_rms = std::sqrt(chart2 / kLipPoints);
  EXPECT_LT(rms, 1.3);
  EXPECT_LT(rms, 0.25 * chart_rms);  // the fit moves the points toward the truth
  // Aperture |L17 − L22| (the open "a").
  EXPECT_NEAR((m.x[16] - m.x[21]).norm(),
              (t->points.x[kFirstLip + 16] - t->points.x[kFirstLip + 21]).norm(), 1.2);
}

// The figure of issue 5 for the lip fit itself (true head pose and chin beads: the measured
// ones add their own error, see the report): every central frame of the corpus, lips ≤ 0.6 mm.
TEST(Lips, CorpusPosturesWithinTheTarget) {
  const Session& s = corpus();
  ASSERT_TRUE(s.ok && charts().ok);
  double s2 = 0, depth2 = 0;
  int n = 0, closed = 0, protruded = 0;
  for (const auto& [index, bgr] : s.bgr) {
    const TruthFrame* t = s.truth.frame(index);
    ASSERT_NE(t, nullptr);
    LipMeasurement m;
    std::string why;
    ASSERT_TRUE(fit_lips(bgr, s.truth.rig, t->camera_from_head, carried(t->points), speaker_bias(),
                         {}, &m, &why))
        << s.names.at(index) << ": " << why;
    double f2 = 0;
    for (int i = 0; i < kLipPoints; ++i) {
      const Eigen::Vector3d e = m.x[i] - t->points.x[kFirstLip + i];
      f2 += e.squaredNorm(), depth2 += e.x() * e.x();
    }
    EXPECT_LT(std::sqrt(f2 / kLipPoints), 1.2) << s.names.at(index);
    s2 += f2, n += kLipPoints;
    closed += !m.open;
    protruded += m.shift_upper_mm > 5;  // the rounded vowels and the u-context consonants
  }
  EXPECT_EQ(s.bgr.size(), 34u);
  EXPECT_LT(std::sqrt(s2 / n), 0.6);       // measured 0.558 mm
  EXPECT_LT(std::sqrt(depth2 / n), 0.35);  // depth (x) alone: 0.27 mm (uniform shift: 1.5)
  EXPECT_EQ(closed, 3);                    // apa, ipi, upu
  EXPECT_GE(protruded, 14);
}

TEST(Lips, RefusesAFrameWithoutBlueLips) {
  const Session& s = corpus();
  ASSERT_TRUE(s.ok && charts().ok);
  cv::Mat grey(s.bgr.at(1).size(), CV_8UC3, cv::Scalar(128, 128, 128));
  LipMeasurement m;
  std::string why;
  EXPECT_FALSE(fit_lips(grey, s.truth.rig, s.truth.frames[1].camera_from_head, charts().lips,
                        LipBias::Zero(), {}, &m, &why));
  EXPECT_NE(why.find("no blue"), std::string::npos) << why;
  LipOptions bad;
  bad.iterations = 0;
  EXPECT_FALSE(bad.check(&why));
  bad = {};
  bad.step_mm = 0;
  EXPECT_FALSE(bad.check(&why));
}

// One speaker's training frames: its own lips at the calibration session's posture (the true
// chart, lower lip carried by the chin beads' jaw motion, as measure_recording carries its
// measured chart) and the true lips of every frame of `base`, from the simulator's truth in
// `dir`. (Learning against the chart measured as measure_recording measures it instead is not
// a fixed point — that chart is measured with the generic model itself — and one step of it
// gave the fixture's lips 1.43 mm instead of 0.74: docs/notes/model.md.)
bool training_frames(const std::string& dir, const std::string& base,
                     std::vector<LipTrainingFrame>* out, std::string* why) {
  const Session ref = load_session(base, false, dir);
  if (!ref.ok) {
    *why = dir + base + ": not loaded";
    return false;
  }
  // The chart: the calibration session's posture where there is one, else the session's first.
  Truth calib;
  if (!load_truth(dir + "calib.truth.json", &calib).ok()) calib = ref.truth;
  LipChart lips;
  JawChart jaw;
  if (calib.frames.empty() || !lip_chart_from(calib.frames[0].points, &lips) ||
      !jaw_chart_from(calib.frames[0].points, calib.rigid, {}, &jaw)) {
    *why = dir + ": no lip or jaw chart";
    return false;
  }
  const size_t first = out->size();
  for (const auto& [index, bgr] : ref.bgr) {
    const TruthFrame* t = ref.truth.frame(index);
    LipChart truth, chart = lips;
    if (!t || !lip_chart_from(t->points, &truth)) continue;
    Eigen::Matrix4d m;
    if (jaw_from_chin(jaw, t->points, &m))
      for (int i = 0; i < kLipPoints; ++i)
        if (lip_is_lower(i))
          chart[i] = m.topLeftCorner<3, 3>() * lips[i] + m.topRightCorner<3, 1>();
    LipTrainingFrame f;
    if (observe_lip_training(bgr, ref.truth.rig, t->camera_from_head, chart, truth, {}, &f))
      out->push_back(f);
  }
  // This speaker's feature bias (model/lips.hpp), over its own frames.
  const std::vector<LipTrainingFrame> mine(out->begin() + long(first), out->end());
  const LipBias bias = lip_feature_bias(mine);
  for (size_t k = first; k < out->size(); ++k) (*out)[k].bias = bias;
  return true;
}

void print_table(const LipModel& m) {
  for (int i = 0; i < kLipPoints; ++i)
    std::printf(
        "    {%.4f, %.4f, %.4f, %.4f, %.5f, %.6f, %.4f, %.4f, %.4f, %.4f, %.4f},  // L%02d\n",
        m.depth[i][0], m.depth[i][1], m.depth[i][2], m.depth[i][3], m.lateral[i][0],
        m.lateral[i][1], m.height[i][0], m.height[i][1], m.height[i][2], m.height[i][3],
        m.mirror_dx[size_t(i)], i + 1);
}

// The generic model's baked coefficients are exactly what learn_lip_model gives on the
// reference session (provenance; MOTHER_PRINT_LIP_TABLE=1 prints the re-learned table in
// model/lips_generic.cpp's layout, then clang-format the file), with the lips' anatomy. That
// session is speaker 0's, the fixtures' speaker: learned on eight others instead
// (MOTHER_LIP_MODEL_FROM=DIR:DIR…, each DIR with apa-ipi-upu.mkv and its truth, and
// calib.truth.json where there is one) the fixture's lips measure 0.69 mm and lip raising fails
// its label check (docs/notes/model.md), so the "learned from other speakers" is not
// met yet.
TEST(Lips, GenericModelIsTheReferenceSessionsFit) {
  std::vector<LipTrainingFrame> frames;
  std::string why;
  if (const char* env = std::getenv("MOTHER_LIP_MODEL_FROM")) {
    std::stringstream ss(env);
    for (std::string d; std::getline(ss, d, ':');) {
      if (d.empty()) continue;
      ASSERT_TRUE(training_frames(d + "/", "apa-ipi-upu", &frames, &why)) << why;
    }
    std::printf("%zu training frames\n", frames.size());
  } else {
    ASSERT_TRUE(training_frames(kDir, "apa-ipi-upu", &frames, &why)) << why;
    ASSERT_EQ(frames.size(), 169u);
  }
  LipModel m;
  ASSERT_TRUE(learn_lip_model(frames, &m, &why)) << why;
  if (std::getenv("MOTHER_PRINT_LIP_TABLE")) print_table(m);
  if (std::getenv("MOTHER_LIP_MODEL_FROM")) GTEST_SKIP() << "printed a table from other sources";
  const LipModel& g = LipModel::generic();
  EXPECT_EQ(m.frames, g.frames);
  for (int i = 0; i < kLipPoints; ++i) {
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(m.depth[i][k], g.depth[i][k], 2e-4) << i << " " << k;
    for (int k = 0; k < 2; ++k) EXPECT_NEAR(m.lateral[i][k], g.lateral[i][k], 2e-5) << i;
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(m.height[i][k], g.height[i][k], 2e-4) << i << " " << k;
    EXPECT_NEAR(m.mirror_dx[size_t(i)], g.mirror_dx[size_t(i)], 2e-4) << i;
  }
  // Anatomy the model learned: the midline moves more than the corners with protrusion, and
  // spreading (ΔW > 0) pulls the lateral points back.
  EXPECT_GT(g.depth[25][0], 0.9);  // L26, upper anterior midline
  EXPECT_LT(g.depth[2][0], 0.5);   // L03, upper outer near the corner
  EXPECT_LT(g.depth[2][2], -0.1);
  frames.resize(5);
  EXPECT_FALSE(learn_lip_model(frames, &m, &why));
}

TEST(Build, NeverSeenBeadFilledFromTheChartOrLeftOutOfTheModel) {
  std::vector<Posture> ps = synth::corpus(20, 7);
  const int b07 = point_index("B07");
  for (Posture& p : ps) p.points.valid[b07] = false;
  FaceModel m;
  BuildReport r;
  std::string why;
  BuildOptions o;
  o.leave_one_out = false;
  // No chart: the bead is not part of the model (no variance, no triangle uses it).
  ASSERT_TRUE(build_model(ps, {}, o, &m, &r, &why)) << why;
  ASSERT_EQ(r.unused_beads.size(), 1u);
  EXPECT_EQ(r.unused_beads[0], "B07");
  for (int k = 0; k < kParams; ++k) EXPECT_LT((m.basis.block<3, 1>(3 * b07, k).norm()), 1e-9);
  for (const auto& t : m.topology.skin)
    for (int v : t) EXPECT_NE(v, b07);
  const PointSet chart = synth::face({});
  ASSERT_TRUE(build_model(ps, {}, o, &m, &r, &why, &chart)) << why;
  ASSERT_EQ(r.imputed_from_chart.size(), 1u);
  EXPECT_EQ(r.imputed_from_chart[0], "B07");
  EXPECT_LT((m.mean.segment<3>(3 * b07) - chart.x[b07]).norm(), 1e-9);
  for (int k = 0; k < kParams; ++k) EXPECT_LT((m.basis.block<3, 1>(3 * b07, k).norm()), 1e-9);
}

// A posture's bead share is of the beads the corpus has, not of the 32 slots: a speaker with 20
// beads whose open [a] shows 9 is a model (45 %); 7 of 20 (35 %) is refused, naming both counts.
TEST(Build, BeadShareIsOfTheCorpusBeadsNotOfTheSlots) {
  std::vector<Posture> ps = synth::corpus(20, 7);
  for (Posture& p : ps)
    for (int b = 20; b < kBeads; ++b) p.points.valid[b] = false;
  for (int b = 9; b < 20; ++b) ps[0].points.valid[b] = false;
  FaceModel m;
  BuildReport r;
  std::string why;
  BuildOptions o;
  o.leave_one_out = false;
  ASSERT_TRUE(build_model(ps, {}, o, &m, &r, &why)) << why;
  EXPECT_EQ(r.unused_beads.size(), 12u);
  for (int b = 7; b < 9; ++b) ps[0].points.valid[b] = false;
  EXPECT_FALSE(build_model(ps, {}, o, &m, &r, &why));
  EXPECT_NE(why.find("only 7 of the corpus's 20 beads"), std::string::npos) << why;
}

}  // namespace
}  // namespace mother::model
