#include "model/mirror_only.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <map>

namespace mother::model {

MirrorRay mirror_ray(const calib::Rig& rig, cv::Point2d mirror_px,
                     const Eigen::Matrix4d& head_from_camera, int frame) {
  // The mirror view is the camera's view of the reflected world: the point's reflection x' lies
  // on the camera ray through the undistorted pixel, and x = D·x' (D its own inverse).
  const cv::Point2d u = rig.undistort(mirror_px);
  const Eigen::Vector3d dv = Eigen::Vector3d(u.x, u.y, 1).normalized();
  const Eigen::Vector3d o_cam = rig.reflect(Eigen::Vector3d::Zero());
  const Eigen::Vector3d d_cam = (rig.reflect(dv) - o_cam).normalized();
  MirrorRay r;
  r.origin =
      head_from_camera.topLeftCorner<3, 3>() * o_cam + head_from_camera.topRightCorner<3, 1>();
  r.direction = head_from_camera.topLeftCorner<3, 3>() * d_cam;
  r.frame = frame;
  return r;
}

namespace {

double ray_distance(const MirrorRay& r, const Eigen::Vector3d& x) {
  const Eigen::Vector3d v = x - r.origin;
  if (v.dot(r.direction) <= 0) return 1e9;  // behind the (virtual) camera
  return (v - v.dot(r.direction) * r.direction).norm();
}

struct Cand {
  Eigen::Vector3d x;
  int a, b;  // the two rays
};

}  // namespace

std::vector<Eigen::Vector3d> locate_mirror_only(const std::vector<MirrorRay>& rays, int frames,
                                                const MirrorOnlyOptions& o,
                                                const std::vector<Eigen::Vector3d>& known,
                                                double known_gate_mm) {
  auto near_known = [&](const Eigen::Vector3d& x) {
    for (const Eigen::Vector3d& k : known)
      if ((k - x).norm() < known_gate_mm) return true;
    return false;
  };
  const int N = int(rays.size());
  const int need = std::max(3, int(std::ceil(o.min_frame_share * frames)));
  const double cos_spread = std::cos(o.min_spread_deg * M_PI / 180);
  // Candidates: where two rays of different frames, turned by at least the spread, meet. A long
  // session has many rays: pairs are thinned to about 400 000.
  std::vector<Cand> cand;
  const long pairs = long(N) * (N - 1) / 2;
  const int stride = int(std::max<long>(1, pairs / 400000));
  long pair = 0;
  for (int i = 0; i < N; ++i)
    for (int j = i + 1; j < N; ++j) {
      if (pair++ % stride != 0 || rays[i].frame == rays[j].frame) continue;
      const Eigen::Vector3d &di = rays[i].direction, &dj = rays[j].direction;
      const double b = di.dot(dj);
      if (std::abs(b) > cos_spread) continue;
      const Eigen::Vector3d w = rays[i].origin - rays[j].origin;
      const double d = di.dot(w), e = dj.dot(w), den = 1 - b * b;
      const double s = (b * e - d) / den, t = (e - b * d) / den;
      if (s <= 0 || t <= 0) continue;
      const Eigen::Vector3d pi = rays[i].origin + s * di, pj = rays[j].origin + t * dj;
      if ((pi - pj).norm() < o.gate_mm) cand.push_back({0.5 * (pi + pj), i, j});
    }
  std::vector<bool> ray_alive(N, true), cand_alive(cand.size(), true);
  std::vector<Eigen::Vector3d> out;
  const double voxel = 2 * o.gate_mm;
  const double s2 = std::pow(std::sin(o.min_spread_deg * M_PI / 180), 2);
  for (int attempt = 0;
       attempt < 4 * (o.max_points + int(known.size())) && int(out.size()) < o.max_points;
       ++attempt) {
    // The densest voxel of live candidates (ties: the smallest key, for determinism).
    std::map<std::array<long, 3>, std::vector<int>> grid;
    for (size_t c = 0; c < cand.size(); ++c) {
      if (!cand_alive[c]) continue;
      const Eigen::Vector3d& x = cand[c].x;
      grid[{long(std::floor(x.x() / voxel)), long(std::floor(x.y() / voxel)),
            long(std::floor(x.z() / voxel))}]
          .push_back(int(c));
    }
    const std::vector<int>* best = nullptr;
    for (const auto& [key, v] : grid)
      if (!best || v.size() > best->size()) best = &v;
    if (!best || int(best->size()) < need - 1) break;
    Eigen::Vector3d x = Eigen::Vector3d::Zero();
    for (int c : *best) x += cand[size_t(c)].x;
    x /= double(best->size());
    // Refine: the least-squares meeting point of the supporting rays (one per frame, the
    // nearest), gate widened on the first round.
    std::vector<int> inl;
    bool ok = false;
    for (int round = 0; round < 4; ++round) {
      const double gate = round == 0 ? 2 * o.gate_mm : o.gate_mm;
      std::map<int, std::pair<double, int>> per_frame;
      for (int r = 0; r < N; ++r) {
        if (!ray_alive[r]) continue;
        const double dr = ray_distance(rays[r], x);
        if (dr >= gate) continue;
        auto it = per_frame.find(rays[r].frame);
        if (it == per_frame.end() || dr < it->second.first) per_frame[rays[r].frame] = {dr, r};
      }
      inl.clear();
      for (const auto& [f, dr] : per_frame) inl.push_back(dr.second);
      if (int(inl.size()) < need) break;
      Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
      Eigen::Vector3d bb = Eigen::Vector3d::Zero();
      for (int r : inl) {
        const Eigen::Matrix3d P =
            Eigen::Matrix3d::Identity() - rays[r].direction * rays[r].direction.transpose();
        A += P, bb += P * rays[r].origin;
      }
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(A);
      if (es.eigenvalues()(0) < double(inl.size()) * s2) break;
      x = A.ldlt().solve(bb);
      ok = round >= 1;
    }
    for (int c : *best) cand_alive[size_t(c)] = false;
    if (!ok) continue;
    // A known bead's own unpaired blobs: their rays are spent, the point is not one of ours.
    for (int r : inl) ray_alive[r] = false;
    for (size_t c = 0; c < cand.size(); ++c)
      if (!ray_alive[cand[c].a] || !ray_alive[cand[c].b]) cand_alive[c] = false;
    if (near_known(x)) continue;
    out.push_back(x);
  }
  return out;
}

}  // namespace mother::model
