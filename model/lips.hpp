// model/lips.hpp — the 30 lip points L01..L30 of a frame, from the blue lip contours in both
// views: a generic 3D lip model (after Revéret & Benoit 1998) driven by anatomy-like parameters
// measured in the images.
//
//   model::LipChart chart;  model::LipBias bias;  // a posture's lips, from its images:
//   model::lip_chart_from_image(bgr0, rig, cfh0, model::LipShape::generic(), {}, &chart, &bias,
//                               nullptr);
//   model::LipMeasurement m;
//   if (model::fit_lips(bgr, rig, camera_from_head, chart, bias, {}, &m)) use(m.x);  // head, mm
//
// Layout (sim/speaker.hpp documents it): L01/L02 corners, L03..L09 upper outer contour,
// L10..L14 lower outer, L15..L19 upper inner (contact edge), L20..L24 lower inner, L25..L30 the
// two most anterior lines. The chart (the speaker's own lips in one posture, lower lip carried
// by the jaw) gives the speaker's shape; the generic model (LipModel) says how each point moves
// with three parameters measured per frame:
//  - P_up, P_lo: protrusion of the upper / lower lip — the front of the blue profile in the
//    mirror (profile) view, read in the mid-sagittal plane (most anterior x over the lip's z
//    range, a 50 % crossing between background and lip levels);
//  - W: the mouth width — the extreme blue columns of the direct view (the commissures), their
//    rays cut at the corners' depth.
// ΔP and ΔW are the features against the chart's own, less the speaker's bias (what they read
// at the chart itself: LipBias below), so 0 at the chart posture for any speaker.
// Per point: depth x = chart x + a·ΔP + b·ΔW + c; lateral y = a fixed (width-dependent) share
// of the corner-to-corner span; height z from the direct view: on the vertical line (x, y) of
// the head frame, projected into the image, the contour's 50 % blueness crossing (outer and
// inner edges; closed lips: the darkest row of the single run), plus a learned offset; the
// anterior lines at a learned share between the outer and the inner contour. So every point
// sits along its contour where the model puts it (not where a polynomial's column lands) and
// in depth where the lip's measured protrusion and width put it.
// The generic coefficients (LipModel::generic(), model/lips_generic.cpp) were learned by
// learn_lip_model on a reference session with known 3D lips (fixtures/apa-ipi-upu: another
// recording than the corpus, as Revéret & Benoit's model came from a reference speaker — but
// of the fixtures' speaker: learned on other speakers, the lip-raising label check fails on
// the fixture; docs/notes/model.md). tests/model/lips_test.cpp re-learns them;
// MOTHER_LIP_MODEL_FROM=DIR:DIR… learns them from other sessions (observe_lip_training).
// The outer points' depth in a speaker's chart is the mirror's where it sees them
// (mirror_contour_depth, model/corpus_chart.hpp).
// Pitfalls: the learned constants absorb the measurement's systematic offsets for this rig's
// geometry (mirror angle, resolution): another rig wants a re-learned model. Corners are hidden
// in the cheeks: they are extrapolated from the extreme blue columns.
#pragma once

#include <Eigen/Core>
#include <array>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "calib/rig.hpp"
#include "model/points.hpp"

namespace mother::model {

struct LipOptions {
  double min_blueness = 0.12;      // chroma (b − max(r,g))/(r+g+b) of lip pixels, 0..1 (skin < 0)
  int margin_px = 14;              // corner search window round the chart's projected lips, px
  double step_mm = 0.1;            // sampling step along the vertical lines and profiles, mm
  double search_mm = 10;           // vertical search beyond the chart's lips, mm
  double min_run_mm = 0.8;         // a lip run is at least this tall, mm (shorter: noise)
  double edge_window_mm = 2;       // levels for the 50 % crossing: within this of the edge, mm
  double max_shift_mm = 16;        // protrusion search range round the chart, ± mm
  int iterations = 3;              // depth ↔ width ↔ slit refinement rounds, 1..10
  double mirror_gate_mm = 4;       // a mirror depth (mirror_contour_depth) is taken within this of
                                   // the expected depth, mm
  double mirror_max_slide_mm = 1;  // ... and refused where it moves more than this over its
                                   // three heights (a border level in profile), mm
  double band_mm = 0.6;  // contours: mean of the lines at y ± this and y, mm (0: one line;
                         // wider averages more noise but rounds the Cupid's bow)
  bool check(std::string* why) const;
};

using LipChart = std::array<Eigen::Vector3d, kLipPoints>;  // head frame, mm
// The chart's lip points (all 30 must be valid; false otherwise).
bool lip_chart_from(const PointSet& chart, LipChart* out);

// Which edge of the lip's blue the mirror view shows a point on (mirror_contour_depth).
enum class MirrorEdge { kNone, kBack, kFrontUpper, kFrontLower };

// The generic lip model: per point i, how it moves with the frame's parameters.
struct LipModel {
  // x − chart x = d[0]·ΔP_up + d[1]·ΔP_lo + d[2]·ΔW + d[3]  (mm; ΔP, ΔW against the chart,
  // less the bias).
  std::array<std::array<double, 4>, kLipPoints> depth{};
  // Corners: y = y_seen + l[0] + l[1]·ΔW; others: y = y_L01 + (l[0] + l[1]·ΔW)(y_L02 − y_L01).
  std::array<std::array<double, 2>, kLipPoints> lateral{};
  // z = z_outer + h[0]·(z_inner − z_outer) + h[1] + h[2]·ΔP_own + h[3]·ΔW (contour points:
  // h[0] = 0 for outer, 1 for inner; the offsets: where the landmark sits against the image
  // edge, which turns with the lip); corners: z seen at the extreme column + the offsets.
  std::array<std::array<double, 4>, kLipPoints> height{};
  // Outer contour points the mirror view sees in depth (mirror_contour_depth, mirror_edge): the
  // lateral ones L03, L04, L08, L09, L10, L14 (the back edge of the lip's blue at their height:
  // there the border runs steeply in profile) and the midline's L06, L12 (on the profile's
  // silhouette: its front edge just inside the lip). The seen depth plus this learned offset
  // (true − seen x, mm; the mean over the training frames) is where the point is. A speaker's
  // chart takes its depth from them (model/corpus_chart.hpp): a lip arch deeper or flatter than
  // the generic shape's. Between the lateral points and the midline the border runs level in
  // profile and a scan at its height only grazes it; the inner contours are hidden.
  std::array<double, kLipPoints> mirror_dx{};
  static MirrorEdge mirror_edge(int i);
  static bool uses_mirror_depth(int i) { return mirror_edge(i) != MirrorEdge::kNone; }
  int frames = 0;  // training frames
  static const LipModel& generic();
};

// The parameters measured in a frame.
struct LipFeatures {
  double p_up = 0, p_lo = 0;             // protrusion: front of the mirror profile, head x, mm
  double width = 0;                      // y_seen(L02) − y_seen(L01), mm
  std::array<double, 2> y_seen{};        // corners: extreme blue column's ray at the corner depth
  std::array<double, 2> z_seen{};        // ... and its height there
  std::array<cv::Point2d, 2> corner_px;  // the extreme blue columns (L01, L02), px
  double z_slit = 0;                     // midline contact height used to split the profile, mm
};

struct LipMeasurement {
  std::array<Eigen::Vector3d, kLipPoints> x;  // head frame, mm
  std::array<cv::Point2d, kLipPoints> direct_px;
  double shift_upper_mm = 0, shift_lower_mm = 0;  // protrusion relative to the chart
  LipFeatures features;
  // Inner contours at the midline in the direct view (for the incisors), px.
  cv::Point2d lower_inner_mid_px, upper_inner_mid_px;
  bool open = false;  // two blue runs at the midline (lips apart)
};

// Lip point i (0..29 = L01..L30) on the lower lip (L10..L14, L20..L24, L28..L30), the upper
// (L03..L09, L15..L19, L25..L27); the corners L01, L02 are neither.
bool lip_is_lower(int i);
bool lip_is_upper(int i);

// Shading-robust blueness of a BGR pixel.
double blueness(const cv::Vec3b& bgr);

// Direct-view pixel → the camera ray in the head frame: origin, direction (unit).
void ray_in_head(const calib::Rig& rig, const Eigen::Matrix4d& camera_from_head, cv::Point2d px,
                 Eigen::Vector3d* origin, Eigen::Vector3d* direction);

// The four contour heights on the head frame's vertical line (x, y), seen in the direct view.
struct LipContours {
  double upper_outer = 0, upper_inner = 0, lower_inner = 0, lower_outer = 0;  // z, mm
  bool open = false;  // two runs (lips apart); closed: both inner = the contact line
};
bool contours_at(const cv::Mat& bgr, const calib::Rig& rig, const Eigen::Matrix4d& camera_from_head,
                 double x, double y, double z_top, double z_bottom, const LipOptions& options,
                 LipContours* out);

// The speaker's bias: what the features read at the chart posture itself, against the chart's
// own values — (P_up − x(L26), P_lo − x(L29), W − (y(L02) − y(L01))), mm. The profile's 50 %
// front and the extreme blue columns sit where this speaker's lip thickness and shape put them,
// not on the landmarks; the model's ΔP and ΔW are the features less this bias, so that they are
// 0 at the chart posture for every speaker and a model learned on some speakers holds for
// others. A chart measured from the images (model/lip_shape.hpp) brings its bias with it; a
// known chart (training) takes the mean of measured − true over the speaker's frames.
using LipBias = Eigen::Vector3d;
Eigen::Vector3d chart_feature_bias(const LipFeatures& features, const LipChart& chart);

bool fit_lips(const cv::Mat& bgr, const calib::Rig& rig, const Eigen::Matrix4d& camera_from_head,
              const LipChart& chart, const LipBias& bias, const LipOptions& options,
              LipMeasurement* out, std::string* why = nullptr);
bool fit_lips(const cv::Mat& bgr, const calib::Rig& rig, const Eigen::Matrix4d& camera_from_head,
              const LipChart& chart, const LipBias& bias, const LipModel& model,
              const LipOptions& options, LipMeasurement* out, std::string* why = nullptr);

// The depth x of a lip contour point at (y, z) (head frame, mm) from the mirror (profile) view,
// on the line (x, ±y, z) through the side the mirror sees: kBack, the back edge of a blue run
// (lip, then skin, going back: seen from the side, a lateral outer contour is where the lip's
// blue ends at its height); kFrontUpper / kFrontLower, the front edge just below / above z (a
// midline border point on the profile's silhouette). The edge nearest x_guess, within
// LipOptions::mirror_gate_mm of it and steady over three heights (mirror_max_slide_mm). false:
// no such edge, kNone, or no mirror.
bool mirror_contour_depth(const cv::Mat& bgr, const calib::Rig& rig,
                          const Eigen::Matrix4d& camera_from_head, double y, double z,
                          double x_guess, MirrorEdge edge, const LipOptions& options, double* x);

// Learning the generic model from a reference session with known lips (truth, head frame).
struct LipTrainingFrame {
  LipChart chart, truth;
  LipFeatures features;                    // measured at the true depths
  std::array<LipContours, kLipPoints> at;  // contours on each point's true (x, y)
  std::array<bool, kLipPoints> seen{};
  std::array<double, kLipPoints> mirror_x{};  // mirror_contour_depth at the true (y, z); NaN: none
  LipBias bias = LipBias::Zero();  // the frame's speaker's (lip_feature_bias over its frames)
};
bool observe_lip_training(const cv::Mat& bgr, const calib::Rig& rig,
                          const Eigen::Matrix4d& camera_from_head, const LipChart& chart,
                          const LipChart& truth, const LipOptions& options, LipTrainingFrame* out,
                          std::string* why = nullptr);
// One speaker's bias from its training frames: the mean of measured − true features.
LipBias lip_feature_bias(const std::vector<LipTrainingFrame>& one_speaker);
// Least squares per point and coordinate (needs ≥ 8 frames).
bool learn_lip_model(const std::vector<LipTrainingFrame>& frames, LipModel* out,
                     std::string* why = nullptr);

}  // namespace mother::model
