// FrameSimulator's webcam exposure: how many sub-frame renders a frame needs (from how far the
// scene's points move in the image while the shutter is open), their poses and per-row weights.
// The clean sub-frame loop stays in sim/simulate.cpp. (sim/webcam.hpp explains the choice of
// sub-frame poses over a blur along the projected motion.)
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "sim/occluder.hpp"
#include "sim/simulate.hpp"
#include "sim/webcam.hpp"

namespace mother::sim {
namespace {

// Largest image displacement (px, direct or mirror view) of the points between two poses.
template <typename Points>
double max_motion_px(const Rig& rig, const Points& pa, const Eigen::Matrix4d& ca, const Points& pb,
                     const Eigen::Matrix4d& cb) {
  double m = 0;
  for (size_t i = 0; i < pa.size() && i < pb.size(); ++i) {
    const Eigen::Vector3d xa =
        (ca * pa[i].template cast<double>().homogeneous()).template head<3>();
    const Eigen::Vector3d xb =
        (cb * pb[i].template cast<double>().homogeneous()).template head<3>();
    Eigen::Vector2d ua, ub;
    if (rig.camera.project(xa, &ua) && rig.camera.project(xb, &ub))
      m = std::max(m, (ua - ub).norm());
    if (rig.has_mirror() && rig.camera.project(rig.reflect(xa), &ua) &&
        rig.camera.project(rig.reflect(xb), &ub))
      m = std::max(m, (ua - ub).norm());
  }
  return m;
}

}  // namespace

void FrameSimulator::expose_webcam(int index, const Lighting& lights) {
  const Scene& s = scene_;
  const Rig& rig = renderer_->rig();
  const WebcamOptions& w = rig.webcam;
  const double fps = rig.fps;
  // Held postures do not move within a frame (their script is piecewise constant: sampling it
  // off the frame time would blend two postures at their boundary).
  const bool held = !s.postures.empty();
  auto articulators_at = [&](double fi) {
    return s.script_at(held ? double(index) : fi).articulators;
  };
  // The motion over the whole span (exposure + readout): the posed points at both ends.
  const double span_frames =
      (std::min(w.exposure_ms * 1e-3, 1 / fps) + std::min(w.rolling_shutter_ms * 1e-3, 1 / fps)) *
      fps;
  double motion = 0;
  if (w.max_subframes > 1) {
    const double fa = index - span_frames / 2, fb = index + span_frames / 2;
    const Articulators aa = articulators_at(fa), ab = articulators_at(fb);
    const Eigen::Matrix4d ca = s.camera_from_head(fa), cb = s.camera_from_head(fb);
    PointArray pa, pb;
    speaker_->pose(aa, &scratch_, &pa);
    if (aa.values() == ab.values()) {
      // Held posture: only the head moves (and a still head not at all: skip the projections).
      if (!(ca - cb).isZero(0)) motion = max_motion_px(rig, pa, ca, pa, cb);
    } else {
      speaker_->pose(ab, &scratch_, &pb);
      motion = max_motion_px(rig, pa, ca, pb, cb);
    }
    // The hand moves fast: its own sweep across the span (palm centre, in the head frame).
    Eigen::Matrix4d ha, hb;
    if (hand_pose(s.occluder, fa, &ha) && hand_pose(s.occluder, fb, &hb)) {
      const std::vector<Eigen::Vector3f> c = {Eigen::Vector3f::Zero()};
      motion = std::max(motion, max_motion_px(rig, c, s.camera_from_head(fa) * ha, c,
                                              s.camera_from_head(fb) * hb));
    }
  }
  const ExposurePlan plan = plan_exposure(w, fps, motion);
  const int H = rig.camera.width > 0 ? rig.camera.height : 1;
  std::vector<SceneObject> objs;
  for (size_t k = 0; k < plan.offsets_s.size(); ++k) {
    const double fi = index + plan.offsets_s[k] * fps;
    speaker_->pose(articulators_at(fi), &head_, &points_);
    const Eigen::Matrix4d cfh = s.camera_from_head(fi);
    objs.clear();
    objs.push_back({&head_, cfh, kIdHead});
    if (s.target) objs.push_back({&target_, cfh * head_from_target_, kIdTarget});
    Eigen::Matrix4d hfh;
    if (hand_pose(s.occluder, fi, &hfh)) objs.push_back({&hand_, cfh * hfh, kIdHand});
    if (plan.readout_s > 0)
      renderer_->accumulate_rows(objs, lights, [&](double v) {
        return plan.weight(int(k), std::clamp(v, 0.0, H - 1.0), H);
      });
    else
      renderer_->accumulate(objs, lights, 1.f / float(plan.offsets_s.size()));
  }
}

}  // namespace mother::sim
