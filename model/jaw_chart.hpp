// model/jaw_chart.hpp — the jaw chart (model/incisors.hpp JawChart) from the corpus itself: which
// beads ride on the mandible, and where the lower incisors' edge LT sits on it, with no chart
// from anywhere else.
//
//   model::JawChart jc;
//   model::jaw_chart_from_lips(chart_points, rigid, lip_chart, {}, &jc);  // chin beads
//   std::vector<model::TeethSighting> seen;  // per frame where the lower teeth show:
//   seen.push_back({frame_from_chart, ray_origin_in_head, ray_direction_in_head});
//   model::LtFromTeeth r = model::lt_from_teeth(seen, {});
//   if (r.ok) jc.lt = r.lt_in_chart;         // then predict_lt_from_chin as before
//
// Chin beads: the moving beads below the lowest point of the chart's lower outer lip contour
// (L10..L14) — the chin, below the mentolabial fold, is what follows the mandible on any face;
// the skin nearer the lips slides with them, and jaw_from_chin's consensus leaves those out.
// LT: in every frame where the lower teeth show between the lips, their top edge is a ray of the
// direct camera (model/incisors.hpp teeth_edge_px); LT is rigid with the jaw, so its chart
// position x satisfies J_k·x on ray k for every such frame k, J_k the jaw's motion from the
// chart to frame k (jaw_from_chin). The jaw turns by up to 20° between the corpus's postures, so
// the rays, nearly parallel in the head frame, cross once carried into the jaw's frame: linear
// least squares for x, then the frames farther than outlier_mm from the solution dropped
// (another bright run: the upper teeth, a highlight) and the solve redone. With a prior (the
// lip shape's LT) the rays are weighed against it instead (see lt_from_teeth).
// Pitfalls: the crossing needs the teeth to show at several jaw openings; where the jaw turns
// by only a few degrees across them, the depth along the rays is as good as the jaw's angle
// from the chin beads (measured on webcam sessions: rays within 0.1–0.2 mm of the true LT, the
// chin's jaw 0.3–1.3 mm off), which is why the prior keeps a say in the depth.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "model/incisors.hpp"
#include "model/lips.hpp"

namespace mother::model {

// Chin beads of `chart` (beads not rigid, below the lower outer lip by options.chin_below_lip_mm)
// with LT unknown (zero); false with fewer than 3.
bool jaw_chart_from_lips(const PointSet& chart, const std::vector<bool>& rigid,
                         const LipChart& lips, double chin_below_lip_mm, double gate_mm,
                         JawChart* out);

struct TeethSighting {
  Eigen::Matrix4d frame_from_chart;   // the jaw's motion (head frame)
  Eigen::Vector3d origin, direction;  // the teeth edge's ray, head frame, unit direction
};

struct LtFromTeethOptions {
  int min_frames = 4;         // sightings needed (inliers, with a prior)
  double outlier_mm = 1.0;    // a ray farther than this from the solution is dropped, mm
  double min_spread_deg = 5;  // no prior: the jaw must turn at least this much across the rays
  // With a prior (lt_from_teeth's `prior`): its SD per head axis, mm — how far a generic
  // placement of LT may be off on a face it was not learned on (lip thickness and the lower
  // incisors' set differ by a few mm in depth between adults, less in height; LT is on the
  // midline). Not tuned on any session: an assumption about faces, stated here.
  double prior_sd_x_mm = 2.5, prior_sd_y_mm = 0.5, prior_sd_z_mm = 1.5;
  // A ray's SD across itself, mm: at least this (the jaw's motion from the chin beads errs by
  // a few tenths of a mm under a webcam), else the kept rays' RMS distance from the solution.
  double ray_sd_floor_mm = 0.3;
  bool check(std::string* why) const;
};

struct LtFromTeeth {
  bool ok = false;
  Eigen::Vector3d lt_in_chart = Eigen::Vector3d::Zero();
  int used = 0, seen = 0;  // rays kept / given
  double rms_mm = 0;       // distance of the kept rays from the solution
  double spread_deg = 0;   // range of jaw rotation over the kept rays
  std::string why;         // when !ok
};
// `prior` (chart frame, mm; null: none): without it LT is where the rays cross, which needs the
// jaw to turn by min_spread_deg. With it, the rays are weighed against the prior (a Gaussian
// one, prior_sd_*): the rays fix what they see well (LT's height, to ~0.1 mm where the teeth
// show) and the prior keeps the depth where the jaw barely turned (a crossing of rays 4° apart
// is 1–3 mm off along them when the jaw's angle errs by a few tenths of a degree). The rays are
// first sorted by consensus: each ray with the prior proposes a solution, the one most rays
// agree with (within outlier_mm) wins — a run of the upper teeth, 8 mm higher, is dropped.
LtFromTeeth lt_from_teeth(const std::vector<TeethSighting>& sightings,
                          const LtFromTeethOptions& options,
                          const Eigen::Vector3d* prior = nullptr);

}  // namespace mother::model
