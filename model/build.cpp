#include "model/build.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <utility>

namespace mother::model {
namespace {

Eigen::MatrixXd stack(const std::vector<Posture>& ps, int skip = -1) {
  Eigen::MatrixXd X(int(ps.size()) - (skip >= 0), kDims);
  int r = 0;
  for (int i = 0; i < int(ps.size()); ++i)
    if (i != skip) X.row(r++) = ps[i].points.flat().transpose();
  return X;
}

}  // namespace

bool BuildOptions::check(std::string* why) const {
  if (!(min_bead_fraction > 0 && min_bead_fraction <= 1)) {
    if (why) *why = "min_bead_fraction must be in (0, 1]";
    return false;
  }
  if (!(max_dropped_share >= 0 && max_dropped_share <= 0.5)) {
    if (why) *why = "max_dropped_share must be in [0, 0.5]";
    return false;
  }
  if (!(impute_neighbours >= 1 && impute_neighbours <= 16)) {
    if (why) *why = "impute_neighbours must be in [1, 16]";
    return false;
  }
  if (!(misname_mm >= 0 && misname_mm <= 50)) {
    if (why) *why = "misname_mm must be in [0, 50]";
    return false;
  }
  return pca.check(why);
}

bool select_postures(const PointsFile& pf, const Labels* labels, std::vector<Posture>* out,
                     std::string* why) {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  out->clear();
  std::map<int, const MeasuredFrame*> by_index;
  for (const MeasuredFrame& f : pf.frames) by_index[f.index] = &f;
  if (labels) {
    std::string w;
    if (!labels->check(&w)) return fail("inconsistent labels: " + w);
    for (const Segment& s : labels->segments) {
      const int c = s.central_frame();
      auto it = by_index.find(c);
      if (it == by_index.end())
        return fail("inconsistent labels: posture '" + s.name + "' names frame " +
                    std::to_string(c) + ", which was not measured");
      if (!it->second->label.empty() && it->second->label != s.name)
        return fail("inconsistent labels: frame " + std::to_string(c) + " is labelled '" +
                    it->second->label + "' in the points file but '" + s.name + "' in the labels");
      out->push_back({s.name, c, it->second->points});
    }
  } else {
    std::map<std::string, int> seen;
    for (const MeasuredFrame& f : pf.frames) {
      if (f.label.empty()) continue;
      if (seen.count(f.label))
        return fail("inconsistent labels: posture '" + f.label + "' appears on frames " +
                    std::to_string(seen[f.label]) + " and " + std::to_string(f.index) +
                    " (give --labels to pick the central frame)");
      seen[f.label] = f.index;
      out->push_back({f.label, f.index, f.points});
    }
  }
  if (out->empty()) return fail("no labelled postures (give --labels)");
  return true;
}

double leave_one_out(const std::vector<Posture>& ps, const GuidedPcaOptions& options,
                     std::vector<double>* per) {
  per->assign(ps.size(), -1);
  double sum = 0;
  int n = 0;
  for (int i = 0; i < int(ps.size()); ++i) {
    GuidedPca g;
    std::string why;
    if (!guided_pca(stack(ps, i), options, &g, &why)) continue;
    const Eigen::VectorXd x = ps[i].points.flat();
    const Eigen::VectorXd p = fit_params(g.mean, g.basis, x);
    const Eigen::VectorXd rec = g.mean + g.basis * p;
    double s = 0;
    int m = 0;
    for (int k = 0; k < kPoints; ++k) {
      if (!ps[i].points.valid[k]) continue;
      s += (rec.segment<3>(3 * k) - ps[i].points.x[k]).squaredNorm();
      ++m;
    }
    if (m == 0) continue;
    (*per)[i] = std::sqrt(s / m);
    sum += s, n += m;
  }
  return n ? std::sqrt(sum / n) : -1;
}

namespace {
int corpus_bead_count(const std::vector<Posture>& ps) {
  int n = 0;
  for (int q = 0; q < kBeads; ++q) {
    bool seen = false;
    for (const Posture& p : ps) seen = seen || p.points.valid[q];
    n += seen;
  }
  return n;
}
}  // namespace

std::vector<std::string> drop_thin_postures(std::vector<Posture>* postures,
                                            const BuildOptions& options) {
  const int corpus_beads = corpus_bead_count(*postures);
  std::vector<Posture> kept;
  std::vector<std::string> dropped;
  for (const Posture& p : *postures) {
    if (p.points.count_valid(PointGroup::kBead) < options.min_bead_fraction * corpus_beads)
      dropped.push_back(p.name + " (frame " + std::to_string(p.frame) + ")");
    else
      kept.push_back(p);
  }
  if (dropped.empty() || dropped.size() > options.max_dropped_share * postures->size() ||
      int(kept.size()) < kParams + 1)
    return {};
  *postures = std::move(kept);
  return dropped;
}

bool build_model(const std::vector<Posture>& measured, const std::vector<bool>& rigid,
                 const BuildOptions& options, FaceModel* model, BuildReport* report,
                 std::string* why, const PointSet* chart) {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!options.check(why)) return false;
  std::vector<Posture> ps = measured;
  std::vector<BuildReport::MisnameDrop> drops;
  if (options.misname_mm > 0) {
    // A first model, then each measured bead predicted from its posture's other points (the
    // model's parameters fitted without it): one posture's misname cannot hide in its own fit.
    BuildOptions first = options;
    first.misname_mm = 0, first.leave_one_out = false;
    FaceModel m0;
    if (!build_model(measured, rigid, first, &m0, nullptr, why, chart)) return false;
    for (Posture& p : ps) {
      const Eigen::VectorXd x = p.points.flat();
      std::vector<int> off;
      for (int b = 0; b < kBeads; ++b) {
        if (!p.points.valid[b]) continue;
        Eigen::VectorXd y = x;
        y.segment<3>(3 * b).setConstant(std::numeric_limits<double>::quiet_NaN());
        const Eigen::VectorXd rec = m0.mean + m0.basis * fit_params(m0.mean, m0.basis, y);
        const double d = (rec.segment<3>(3 * b) - p.points.x[b]).norm();
        if (d > options.misname_mm)
          drops.push_back({point_names()[b], p.name, d}), off.push_back(b);
      }
      for (int b : off) p.points.valid[b] = false;
    }
  }
  if (int(ps.size()) < kParams + 1)
    return fail(std::to_string(ps.size()) + " postures: the 6 components need at least " +
                std::to_string(kParams + 1));
  // The share is of the beads the corpus has (measured in some posture), not of the model's 32
  // slots: a speaker wearing fewer beads, or whose reference names fewer, leaves slots empty.
  const int corpus_beads = corpus_bead_count(ps);
  for (const Posture& p : ps) {
    const int beads = p.points.count_valid(PointGroup::kBead);
    if (beads < options.min_bead_fraction * corpus_beads)
      return fail("posture '" + p.name + "' (frame " + std::to_string(p.frame) + "): only " +
                  std::to_string(beads) + " of the corpus's " + std::to_string(corpus_beads) +
                  " beads measured");
  }
  std::vector<std::string> from_chart, from_neighbours;
  if (chart) {
    std::vector<bool> seen(kPoints, false);
    for (const Posture& p : ps)
      for (int q = 0; q < kPoints; ++q) seen[q] = seen[q] || p.points.valid[q];
    std::vector<int> candidates;  // measured beads and LT the chart knows
    for (int q = 0; q < kPoints; ++q)
      if ((q < kBeads || q == kLT) && seen[q] && chart->valid[q]) candidates.push_back(q);
    for (int q = 0; q < kPoints; ++q) {
      if (seen[q] || !chart->valid[q]) continue;
      from_chart.push_back(point_names()[q]);
      const bool moving = q < kBeads && rigid.size() == kPoints && !rigid[q];
      if (moving && !candidates.empty()) from_neighbours.push_back(point_names()[q]);
      for (Posture& p : ps) {
        Eigen::Vector3d x = chart->x[q];
        if (moving) {
          std::vector<std::pair<double, int>> near;  // squared chart distance, point
          for (int c : candidates)
            if (p.points.valid[c]) near.push_back({(chart->x[c] - chart->x[q]).squaredNorm(), c});
          const size_t k = std::min(near.size(), size_t(options.impute_neighbours));
          std::partial_sort(near.begin(), near.begin() + k, near.end());
          Eigen::Vector3d d = Eigen::Vector3d::Zero();
          double w_sum = 0;
          for (size_t i = 0; i < k; ++i) {
            const double w = 1 / (near[i].first + 1.0);  // + 1 mm²: no division by zero
            d += w * (p.points.x[near[i].second] - chart->x[near[i].second]), w_sum += w;
          }
          if (w_sum > 0) x += d / w_sum;
        }
        p.points.set(q, x);
      }
    }
  }
  // A bead slot no posture measured and no chart knows (a name the reference never gave, or a
  // bead hidden in every frame) is not part of the model: held at the origin (no variance) and
  // left out of the mesh.
  std::vector<bool> unused(kPoints, false);
  std::vector<std::string> unused_names;
  for (int q = 0; q < kBeads; ++q) {
    bool seen = false;
    for (const Posture& p : ps) seen = seen || p.points.valid[q];
    if (seen) continue;
    unused[q] = true;
    unused_names.push_back(point_names()[q]);
    for (Posture& p : ps) p.points.set(q, Eigen::Vector3d::Zero());
  }
  GuidedPca g;
  if (!guided_pca(stack(ps), options.pca, &g, why)) return false;
  FaceModel m;
  m.mean = g.mean;
  m.basis = g.basis;
  m.scale = g.scale;
  m.variance = g.variance;
  m.variance_total = g.total;
  m.imputed_values = g.imputed_values;
  if (rigid.size() == kPoints) m.rigid = rigid;
  for (int i = 0; i < int(ps.size()); ++i)
    m.postures.push_back({ps[i].name, ps[i].frame, g.params.row(i).transpose()});
  PointSet mean_points = PointSet::from_flat(g.mean);
  for (int q = 0; q < kBeads; ++q)
    if (unused[q]) mean_points.valid[q] = false;
  m.topology = build_topology(mean_points);
  std::vector<Eigen::Vector3d> lt;
  for (int i = 0; i < int(ps.size()); ++i)
    lt.push_back(g.completed.row(i).segment<3>(3 * kLT).transpose());
  if (!fit_jaw(lt, g.params, &m.jaw, why)) return false;
  BuildReport r;
  r.variance = g.variance;
  r.variance_total = g.total;
  r.imputed_values = g.imputed_values;
  r.em_iterations = g.iterations;
  r.loadings = check_loadings(g.basis);
  r.lip_rank = g.lip_rank;
  r.imputed_from_chart = from_chart;
  r.imputed_from_neighbours = from_neighbours;
  r.unused_beads = unused_names;
  r.misname_drops = drops;
  if (options.leave_one_out) r.loo_rmse_mm = leave_one_out(ps, options.pca, &r.loo_per_posture_mm);
  *model = std::move(m);
  if (report) *report = std::move(r);
  return true;
}

}  // namespace mother::model
