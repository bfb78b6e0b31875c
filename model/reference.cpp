#include "model/reference.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>

namespace mother::model {

using base::Status;

namespace {

Status bad(const std::string& m) { return Status::Error(Status::kBadInput, m); }

Eigen::Matrix4d rigid_inverse(const Eigen::Matrix4d& T) {
  Eigen::Matrix4d r = Eigen::Matrix4d::Identity();
  r.topLeftCorner<3, 3>() = T.topLeftCorner<3, 3>().transpose();
  r.topRightCorner<3, 1>() = -r.topLeftCorner<3, 3>() * T.topRightCorner<3, 1>();
  return r;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

}  // namespace

void name_reference(std::vector<RefBead> beads, HeadBeads* ref, std::string* log) {
  if (int(beads.size()) > kBeads) {
    std::stable_sort(beads.begin(), beads.end(),
                     [](const RefBead& a, const RefBead& b) { return a.sightings > b.sightings; });
    if (log)
      *log += std::to_string(beads.size() - kBeads) + " of " + std::to_string(beads.size()) +
              " calibration beads seen least often left unnamed (the model holds " +
              std::to_string(kBeads) + ")\n";
    beads.resize(kBeads);
  }
  std::sort(beads.begin(), beads.end(), [](const RefBead& a, const RefBead& b) {
    const double dz = a.x_in_head.z() - b.x_in_head.z();
    if (std::abs(dz) > 0.5) return dz > 0;
    return a.x_in_head.x() > b.x_in_head.x();
  });
  ref->valid.fill(false);
  std::fill(ref->rigid.begin(), ref->rigid.end(), false);
  for (int b = 0; b < int(beads.size()); ++b) ref->x[b] = beads[b].x_in_head, ref->valid[b] = true;
}

bool RigidOptions::check(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (!(seed_share > 0 && seed_share <= 1)) return fail("seed_share must be in (0, 1]");
  if (!(gate_mm > 0)) return fail("gate_mm must be > 0");
  if (!(rigid_noise_factor >= 1)) return fail("rigid_noise_factor must be ≥ 1");
  if (!(min_noise_px > 0) || !(rigid_max_factor >= 1))
    return fail("need min_noise_px > 0, rigid_max_factor ≥ 1");
  if (!(min_seen_share >= 0 && min_seen_share <= 1)) return fail("min_seen_share in [0, 1]");
  if (min_rigid_set < 3) return fail("min_rigid_set must be ≥ 3 (a head pose needs 3 beads)");
  if (direct_below < 0) return fail("direct_below must be ≥ 0");
  return true;
}

std::string RigidReport::table() const {
  std::string t;
  char line[160];
  std::snprintf(line, sizeof line,
                "rigid beads: direct-view noise level %.3f px over %d posed frames (%d rounds)\n",
                noise_px, frames_posed, rounds);
  t += line;
  if (!direct_fallback.empty()) {
    t += "  (pairs alone: " + direct_fallback +
         "; beads the direct view alone sees taken as well)\n";
  }
  if (held_from > 0) {
    std::snprintf(line, sizeof line,
                  "  (the last round's verdict, %d rigid, is too few to pose the head: the set "
                  "it tested is kept)\n",
                  held_from);
    t += line;
  }
  for (int b = 0; b < kBeads; ++b) {
    if (seen[b] == 0) continue;
    std::snprintf(line, sizeof line,
                  "  %s %-6s RMS %.3f px, max %.3f px about its mean offset, in %d "
                  "frames (%d by the direct view alone)\n",
                  point_names()[b].c_str(), rigid[b] ? "rigid" : "moves", rms_px[b], max_px[b],
                  seen[b], seen_direct_only[b]);
    t += line;
  }
  return t;
}

namespace {

// One analysis: with direct_blobs null, on the pairs alone.
Status rigid_pass(const std::vector<std::vector<Bead3>>& frames, const calib::Rig& rig,
                  const MeasureOptions& mo, const RigidOptions& o, HeadBeads* ref,
                  RigidReport* report, const std::vector<std::vector<cv::Point2d>>* direct_blobs) {
  std::vector<int> named;
  for (int b = 0; b < kBeads; ++b)
    if (ref->valid[b]) named.push_back(b);
  if (named.size() < 3) return bad("fewer than 3 beads in the reference: no head pose");
  if (direct_blobs && direct_blobs->size() != frames.size())
    return bad("rigid beads: direct blobs for " + std::to_string(direct_blobs->size()) +
               " frames, pairs for " + std::to_string(frames.size()));
  // Seed: the highest beads (names are by height, B01 the highest).
  const int n_seed = std::max(4, int(std::ceil(o.seed_share * named.size())));
  std::vector<bool> rigid(kBeads, false);
  for (int i = 0; i < n_seed && i < int(named.size()); ++i) rigid[named[i]] = true;
  RigidReport r;
  for (int round = 0; round < 6; ++round) {
    r = RigidReport{};
    r.rounds = round + 1;
    HeadBeads h = *ref;
    for (int b = 0; b < kBeads; ++b) h.rigid[b] = rigid[b];
    int n_rigid = 0;
    for (int b = 0; b < kBeads; ++b) n_rigid += rigid[b];
    MeasureOptions m = mo;
    // A pose from the pairs needs all but one rigid bead paired, at least 3; with the direct
    // view's sightings (beads the mirror does not pair), 3 paired, the rest from the direct view.
    m.min_rigid = direct_blobs ? 3 : std::min(mo.min_rigid, std::max(3, n_rigid - 1));
    std::array<double, kBeads> s2{};
    std::array<std::vector<Eigen::Vector2d>, kBeads> res;
    std::optional<Eigen::Matrix4d> prev;
    for (size_t fi = 0; fi < frames.size(); ++fi) {
      const std::vector<Bead3>& beads = frames[fi];
      std::vector<Eigen::Vector3d> P;
      for (const Bead3& b : beads) P.push_back(b.x_in_camera);
      Eigen::Matrix4d cfh;
      if (!find_head_pose(h, P, prev ? &*prev : nullptr, m, &cfh, nullptr)) continue;
      prev = cfh;
      // Each reference bead's sighting: the nearest bead in the head frame, one-to-one.
      std::array<int, kBeads> at;
      at.fill(-1);
      std::vector<bool> used(P.size());
      const Eigen::Matrix4d hfc = rigid_inverse(cfh);
      for (int b : named) {
        double bd = o.gate_mm;
        for (int j = 0; j < int(P.size()); ++j) {
          const double d = (apply_transform(hfc, P[j]) - ref->x[b]).norm();
          if (!used[j] && d < bd) bd = d, at[b] = j;
        }
        if (at[b] >= 0) used[at[b]] = true;
      }
      // Beads no pair holds, seen by the direct view alone (high on the forehead, or hidden from
      // the mirror by the nose): the direct blob nearest the bead's projection, within gate_mm
      // at the bead's depth, when no other bead's projection is nearer to that blob.
      std::array<cv::Point2d, kBeads> direct_only;
      std::array<bool, kBeads> has_direct_only{};
      if (direct_blobs) {
        const std::vector<cv::Point2d>& blobs = (*direct_blobs)[fi];
        std::array<cv::Point2d, kBeads> proj;
        std::array<bool, kBeads> proj_ok{};
        for (int b : named) {
          const Eigen::Vector3d xc = apply_transform(cfh, ref->x[b]);
          const calib::Rig::Projection pr = rig.project(xc);
          proj_ok[b] = pr.direct_valid && xc.z() > 1;
          if (proj_ok[b]) proj[b] = pr.direct;
        }
        for (int b : named) {
          if (at[b] >= 0 || !proj_ok[b]) continue;
          const Eigen::Vector3d xc = apply_transform(cfh, ref->x[b]);
          const double gate_px = o.gate_mm * rig.K(0, 0) / xc.z();
          int best = -1;
          double bd = gate_px;
          for (int j = 0; j < int(blobs.size()); ++j) {
            const double d = cv::norm(blobs[j] - proj[b]);
            if (d < bd) bd = d, best = j;
          }
          if (best < 0) continue;
          bool nearer_other = false;
          for (int c : named)
            nearer_other =
                nearer_other || (c != b && proj_ok[c] && cv::norm(blobs[best] - proj[c]) < bd);
          if (nearer_other) continue;
          direct_only[b] = blobs[best], has_direct_only[b] = true;
        }
      }
      // The pose refitted on the rigid beads' pixels in both views (the mirror's weighed down:
      // its oblique profile centres carry per-bead biases, model/measure.hpp mirror_weight), and
      // on the direct view alone for those no pair holds.
      std::vector<Eigen::Vector3d> obj;
      std::vector<cv::Point2d> px;
      std::vector<bool> in_mirror;
      int n_obj = 0;
      for (int b : named) {
        if (!rigid[b]) continue;
        if (at[b] >= 0) {
          obj.push_back(ref->x[b]), px.push_back(beads[at[b]].direct), in_mirror.push_back(false);
          obj.push_back(ref->x[b]), px.push_back(beads[at[b]].mirror), in_mirror.push_back(true);
          ++n_obj;
        } else if (has_direct_only[b]) {
          obj.push_back(ref->x[b]), px.push_back(direct_only[b]), in_mirror.push_back(false);
          ++n_obj;
        }
      }
      if (n_obj >= 3) cfh = pose_from_pixels(rig, cfh, obj, px, in_mirror, mo.mirror_weight);
      ++r.frames_posed;
      // Displacement in the direct view, px: the view whose centres are unbiased (0.05 px); a
      // bead moving with the jaw or lips moves there by a pixel or more between postures.
      for (int b : named) {
        if (at[b] < 0 && !has_direct_only[b]) continue;
        const calib::Rig::Projection pr = rig.project(apply_transform(cfh, ref->x[b]));
        if (!pr.direct_valid) continue;
        const cv::Point2d d = (at[b] >= 0 ? beads[at[b]].direct : direct_only[b]) - pr.direct;
        ++r.seen[b];
        r.seen_direct_only[b] += at[b] < 0;
        res[b].push_back({d.x, d.y});
      }
    }
    // A bead's residuals about their own mean: a constant offset (its calibration position a
    // little off, or the pose's poorly seen pitch, the same in every frame of a still head) is
    // not motion; motion differs from posture to posture.
    for (int b : named) {
      if (res[b].empty()) continue;
      Eigen::Vector2d m = Eigen::Vector2d::Zero();
      for (const auto& d : res[b]) m += d;
      m /= double(res[b].size());
      for (const auto& d : res[b]) {
        s2[b] += (d - m).squaredNorm();
        r.max_px[b] = std::max(r.max_px[b], (d - m).norm());
      }
    }
    if (r.frames_posed == 0) return bad("no corpus frame has a head pose from the highest beads");
    std::vector<double> seed_rms;
    for (int b : named) {
      r.rms_px[b] = r.seen[b] ? std::sqrt(s2[b] / r.seen[b]) : 0;
      if (rigid[b] && r.seen[b]) seed_rms.push_back(r.rms_px[b]);
    }
    r.noise_px = std::max(o.min_noise_px, median(seed_rms));
    std::vector<bool> next(kBeads, false);
    for (int b : named)
      next[b] = r.seen[b] >= o.min_seen_share * r.frames_posed &&
                r.rms_px[b] <= o.rigid_noise_factor * r.noise_px &&
                r.max_px[b] <= o.rigid_max_factor * o.rigid_noise_factor * r.noise_px;
    const bool same = next == rigid;
    const int n_next = int(std::count(next.begin(), next.end(), true));
    if (round > 0 && !same && n_next < o.min_rigid_set) {
      r.held_from = n_next;  // keep `rigid`: the set these poses were fitted on
      break;
    }
    rigid = next;
    if (same) break;
  }
  int n = 0;
  for (int b = 0; b < kBeads; ++b) n += rigid[b], r.rigid[b] = rigid[b];
  if (report) *report = r;
  // The measurement poses a frame from mo.min_rigid rigid beads: fewer would pose none.
  const int need = std::max(3, mo.min_rigid);
  if (n < need)
    return bad("only " + std::to_string(n) +
               " beads stay rigid with the skull over the corpus: a head pose needs " +
               std::to_string(need) +
               " (glue more beads on the forehead, nose or temples, where both views see them)");
  for (int b = 0; b < kBeads; ++b) ref->rigid[b] = rigid[b];
  ref->rigid_known = true;
  return Status::Ok();
}

}  // namespace

Status find_rigid_beads(const std::vector<std::vector<Bead3>>& frames, const calib::Rig& rig,
                        const MeasureOptions& mo, const RigidOptions& o, HeadBeads* ref,
                        RigidReport* report,
                        const std::vector<std::vector<cv::Point2d>>* direct_blobs) {
  std::string why;
  if (!o.check(&why)) return bad("rigid options: " + why);
  HeadBeads first = *ref;
  RigidReport r;
  Status s = rigid_pass(frames, rig, mo, o, &first, &r, nullptr);
  int n = 0;
  for (int b = 0; b < kBeads; ++b) n += first.rigid[b];
  if (direct_blobs && (!s.ok() || n < o.direct_below)) {
    HeadBeads second = *ref;
    RigidReport r2;
    const Status s2 = rigid_pass(frames, rig, mo, o, &second, &r2, direct_blobs);
    r2.direct_fallback = s.ok() ? std::to_string(n) + " rigid" : s.message;
    if (report) *report = r2;
    if (s2.ok()) *ref = second;
    return s2;
  }
  if (report) *report = r;
  if (s.ok()) *ref = first;
  return s;
}

std::string background_blob_warning(const std::string& path, std::vector<int> counts,
                                    const HeadBeads& ref) {
  if (counts.empty()) return "";
  std::nth_element(counts.begin(), counts.begin() + counts.size() / 2, counts.end());
  const int median_count = counts[counts.size() / 2];
  int n_ref = 0;
  for (int b = 0; b < kBeads; ++b) n_ref += ref.valid[b];
  if (median_count <= 1.5 * std::max(n_ref, 1)) return "";
  return path + ": warning: " + std::to_string(median_count) +
         " green blobs in a median frame's direct view for " + std::to_string(n_ref) +
         " beads: the room behind the speaker? --min-skin-share 0.4 keeps only blobs ringed by "
         "skin\n";
}

}  // namespace mother::model
