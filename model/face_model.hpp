// model/face_model.hpp — the 6-parameter articulatory face model and its file (model.yaml).
//
//   model::FaceModel m;
//   base::Status s = model::FaceModel::load("model.yaml", &m);
//   model::Params p = model::Params::Zero();
//   p[model::kJawOpening] = 2;                      // +2 standard deviations: mouth open
//   model::PointSet pts = m.points(p);              // 64 points, head frame, mm
//   std::vector<Eigen::Vector3d> v = model::mesh_vertices(m.topology, pts);
//   Eigen::Matrix4d jaw = m.jaw.head_from_rest(p);  // to place a jaw/teeth model
//   model::Params q = m.fit(measured);              // least-squares parameters of a posture
//
// model.yaml (yaml-cpp; numbers as flow lists): format, point_names [64], parameter_names [6],
// rigid [64], mean [192], basis [6][192] (row k = mm per unit of parameter k, point-major),
// scale [6] (corpus std of the raw scores, mm), variance {steps [6], total, imputed_values},
// postures [{name, frame, params [6]}], topology {lip_cols, lip_rows, lip_weights [V][30],
// quads, sewing, skin}, jaw {condyle_in_head, axis, advance_dir, rad_per_param [6],
// mm_per_param [6], lt_rest, rms_mm}.
// Pitfalls: parameters are in corpus standard deviations (±3 spans the training range);
// the basis is not orthonormal (guided PCA), so use fit() rather than projections.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "base/status.hpp"
#include "model/guided_pca.hpp"
#include "model/jaw.hpp"
#include "model/mesh.hpp"
#include "model/points.hpp"

namespace mother::model {

using Params = Eigen::Matrix<double, kParams, 1>;

struct PostureRecord {
  std::string name;
  int frame = -1;  // frame index in the corpus recording
  Params params = Params::Zero();
};

struct FaceModel {
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(kDims);
  Basis basis = Basis::Zero();
  std::array<double, kParams> scale{};
  std::array<double, kParams> variance{};
  double variance_total = 0;
  int imputed_values = 0;
  std::vector<bool> rigid = std::vector<bool>(kPoints, false);
  std::vector<PostureRecord> postures;
  Topology topology;
  JawKinematics jaw;

  Eigen::VectorXd shape(const Params& p) const { return mean + basis * p; }
  PointSet points(const Params& p) const { return PointSet::from_flat(shape(p)); }
  Params fit(const PointSet& measured) const { return fit_params(mean, basis, measured.flat()); }

  // Finite numbers, positive scales, shares in 0..1, unit jaw directions and a topology whose
  // sizes agree (Topology::check); `why` names the model.yaml key and what was expected.
  bool check(std::string* why) const;
  base::Status save(const std::string& path) const;
  // Refuses a file that fails check() (or is not a model) with kBadInput and one line naming
  // the file and the key.
  static base::Status load(const std::string& path, FaceModel* model);
};

}  // namespace mother::model
