#include "model/average.hpp"

#include <map>
#include <vector>

namespace mother::model {

// A posture is held over its segment's frames: each point of the central frame becomes the
// mean of its measurements over the segment that agree (within gate) with the central frame's
// own — or, where the central frame lacks the point, with the measurement most others agree
// with — which divides the pixel noise; a stray measurement in one frame does not drag it.
void average_segments(const Labels& labels, double gate, PointsFile* pf) {
  std::map<int, MeasuredFrame*> by_index;
  for (MeasuredFrame& f : pf->frames) by_index[f.index] = &f;
  for (const Segment& g : labels.segments) {
    auto c = by_index.find(g.central_frame());
    if (c == by_index.end()) continue;
    for (int p = 0; p < kPoints; ++p) {
      std::vector<Eigen::Vector3d> v;
      for (int i = g.first_frame; i <= g.last_frame; ++i) {
        auto f = by_index.find(i);
        if (f != by_index.end() && f->second->points.valid[p]) v.push_back(f->second->points.x[p]);
      }
      if (v.empty()) continue;
      auto agree = [&](const Eigen::Vector3d& r) {
        int n = 0;
        for (const auto& x : v) n += (x - r).norm() < gate;
        return n;
      };
      Eigen::Vector3d r = v[0];
      if (c->second->points.valid[p]) {
        r = c->second->points.x[p];
      } else {
        for (const auto& x : v)
          if (agree(x) > agree(r)) r = x;
        // A point the central frame lacks needs two agreeing frames (one could be a stray).
        if (v.size() > 1 && agree(r) < 2) continue;
      }
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      int n = 0;
      for (const auto& x : v)
        if ((x - r).norm() < gate) sum += x, ++n;
      if (n > 0) c->second->points.set(p, sum / n);
    }
  }
}

}  // namespace mother::model
