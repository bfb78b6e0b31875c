// model/build.hpp — from measured training postures to a FaceModel, with the figures that say
// how good it is (variance per step, leave-one-out reconstruction, loadings check).
//
//   std::vector<model::Posture> postures;
//   std::string why;
//   if (!model::select_postures(points_file, &labels, &postures, &why)) die(why);  // central
//   model::FaceModel m;                                                             // frames
//   model::BuildReport report;
//   if (!model::build_model(postures, points_file.rigid, {}, &m, &report, &why)) die(why);
//   // report.loo_rmse_mm: each posture left out, fitted by its 6 parameters, RMS over its points
//
// Inputs: measured postures (points in the head frame, mm: model/measure.hpp's PointsFile), the
// rigid flags, optionally a chart. Outputs: the FaceModel (mean and six guided components, head
// frame, mm) and a BuildReport (loo_rmse_mm in mm). The functions keep no state: any thread.
//
// Bad input is refused with a message naming it: fewer postures than 6 components need, a
// posture with most of its beads missing, labels that do not match the points' frames.
// Pitfalls: leave-one-out costs N more guided PCAs (BuildOptions::leave_one_out false skips it);
// a point measured in no posture needs a chart, else the build is refused.
#pragma once

#include <string>
#include <vector>

#include "model/face_model.hpp"
#include "model/points.hpp"

namespace mother::model {

struct Posture {
  std::string name;
  int frame = -1;
  PointSet points;
};

struct BuildOptions {
  GuidedPcaOptions pca;
  double min_bead_fraction = 0.4;  // a posture needs at least this share of the corpus's beads (0,
                                   // 1]: an open [a] hides chin beads (15 of 32 seen on a
                                   // re-rendered corpus); the missing ones are imputed
  bool leave_one_out = true;       // compute loo_rmse_mm (N more guided PCAs)
  // drop_thin_postures: postures below min_bead_fraction (a frame the head pose missed, so no
  // bead measured) are left out, up to this share of the corpus, [0, 0.5]; more is an error
  // (the labels, the rig or the reference are wrong, not one frame). 0: every posture needed.
  double max_dropped_share = 0.1;
  // A moving bead measured in no posture (build_model below) follows its nearest measured
  // beads (and LT): this many of them, [1, 16]. Fewer follow the closest skin more tightly;
  // more smooth over a wider patch (and mix in beads across a fold of the face).
  int impute_neighbours = 4;
  // A bead measured in a posture farther than this (mm) from where the model, fitted to that
  // posture's other points, puts it is dropped there (report->misname_drops) and the model built
  // again without it: a bead that took its neighbour's blob in one posture. Beads are glued at
  // least 8 mm apart, so a misname moves a bead by about that; the model's own error per bead is
  // 0.3–2 mm. [0, 50]; 0 = off. Lower drops real but poorly modelled motion.
  double misname_mm = 4.0;
  bool check(std::string* why) const;
};

struct BuildReport {
  std::array<double, kParams> variance{};
  double variance_total = 0;
  int imputed_values = 0, em_iterations = 0;
  std::vector<std::string> unused_beads;   // bead slots measured in no posture: not in the model
  double loo_rmse_mm = -1;                 // -1: not computed
  std::vector<double> loo_per_posture_mm;  // same order as the postures
  std::vector<LoadingCheck> loadings;
  std::array<int, 3> lip_rank{};
  std::vector<std::string> imputed_from_chart;  // points never measured, set to the chart's
  // Of those, the moving beads, moved in each posture with their measured neighbours.
  std::vector<std::string> imputed_from_neighbours;
  // Beads dropped from a posture by the misname check (BuildOptions::misname_mm).
  struct MisnameDrop {
    std::string bead, posture;
    double off_mm = 0;  // distance from the model's prediction from the posture's other points
  };
  std::vector<MisnameDrop> misname_drops;
};

// The labelled central frame of each posture (labels given), or every frame with a label
// (labels null: points.json frames carry them). Fails on labels naming frames not measured.
bool select_postures(const PointsFile& pf, const Labels* labels, std::vector<Posture>* out,
                     std::string* why);

// Leaves out the postures with fewer than options.min_bead_fraction of the corpus's beads (their
// names and frames returned, for the user), when they are at most options.max_dropped_share of
// the postures; otherwise leaves `postures` alone and build_model names the first one.
std::vector<std::string> drop_thin_postures(std::vector<Posture>* postures,
                                            const BuildOptions& options);

// A point measured in no posture (e.g. a bead no view sees, or one named in too few frames to be
// trusted) cannot be imputed from its own data: with a chart (a posture of known points, e.g.
// the chart that named the beads) it starts from the chart's position, named in
// report->imputed_from_chart; without one the guided PCA refuses it by name. A rigid point stays
// there (a fixed point of the model). A moving bead is carried in each posture by the inverse
// squared distance weighted mean of its options.impute_neighbours nearest measured beads' (and
// LT's) displacements from the chart, distances at the chart (report->imputed_from_neighbours):
// skin moves smoothly, and a bead held still on a moving cheek was 4.9 mm off its true place
// over the fixture's apa-ipi-upu. An approximation: it ignores the face's folds between them.
// With options.misname_mm > 0 the model is first built once, then each measured bead of each
// posture predicted from the posture's other points; beads off by more are dropped there
// (report->misname_drops) and the model built again.
bool build_model(const std::vector<Posture>& postures, const std::vector<bool>& rigid,
                 const BuildOptions& options, FaceModel* model, BuildReport* report,
                 std::string* why, const PointSet* chart = nullptr);

// Leave-one-out: for each posture, a guided PCA on the others, its parameters fitted to its own
// points, the reconstruction's RMS 3D error over those points. Returns the overall RMS.
double leave_one_out(const std::vector<Posture>& postures, const GuidedPcaOptions& options,
                     std::vector<double>* per_posture);

}  // namespace mother::model
