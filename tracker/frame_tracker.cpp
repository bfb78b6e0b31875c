#include "tracker/frame_tracker.hpp"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <system_error>

#include "base/clock.hpp"
#include "model/lip_measures.hpp"

namespace mother::tracker {

bool texture_pose(const render::Texture& t, const calib::Rig& rig, Eigen::Isometry3d* pose) {
  const auto& d = t.views[0];
  const auto& m = t.views[1];
  std::vector<Eigen::Vector3d> head, cam;
  for (size_t i = 0; i < t.vertices.size() && i < d.uv.size() && i < m.uv.size(); ++i) {
    if (!d.uv[i].allFinite() || !m.uv[i].allFinite()) continue;
    const cv::Point2d pd(d.uv[i].x() + d.origin.x, d.uv[i].y() + d.origin.y);
    const cv::Point2d pm(m.uv[i].x() + m.origin.x, m.uv[i].y() + m.origin.y);
    const calib::Rig::Triangulation tr = rig.triangulate(pd, pm);
    if (!tr.ok || tr.residual_px > 3) continue;
    head.push_back(t.vertices[i].cast<double>());
    cam.push_back(tr.x_in_camera);
  }
  if (head.size() < 6) return false;
  Eigen::Matrix3Xd A(3, head.size()), B(3, head.size());
  for (size_t i = 0; i < head.size(); ++i)
    A.col(Eigen::Index(i)) = head[i], B.col(Eigen::Index(i)) = cam[i];
  const Eigen::Matrix4d T = Eigen::umeyama(A, B, false);
  pose->matrix() = T;
  return true;
}

FrameTracker::FrameTracker(const model::FaceModel& model, const render::FaceMesh& mesh,
                           const render::TextureSet& textures, const calib::Rig& rig,
                           const TrackOptions& options)
    : model_(model), rig_(rig), options_(options), fitter_(model, mesh, textures, rig, options) {
  if (options.use_face_detector) locator_.load();  // without cascades: last good pose only
  // Default start: the neutral texture's training pose (the speaker sits in the same rig).
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(0, 0, 500);
  if (!textures.textures.empty()) texture_pose(textures.textures[0], rig, &pose);
  last_good_.camera_from_head = pose;
  state_ = last_good_;
  // Until learned, the anchor is the centroid of the mean beads.
  const model::PointSet mean = model.points(model::Params::Zero());
  int n = 0;
  for (int i = 0; i < model::kBeads; ++i)
    if (mean.valid[i]) anchor_in_head_ += mean.x[i], ++n;
  if (n) anchor_in_head_ /= n;
  if (locator_.loaded()) {
    try {
      worker_ = std::thread(&FrameTracker::anchor_worker, this);
    } catch (const std::system_error&) {
      // No thread to be had: the re-learning detections run inline, as without the worker.
    }
  }
}

FrameTracker::~FrameTracker() {
  if (!worker_.joinable()) return;
  {
    const std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  worker_.join();
}

void FrameTracker::anchor_worker() {
  // Below the tracker in the kernel's eyes (a thread's nice value is its own on Linux): the
  // detection may take the time it needs, the fits come first. Failing to lower it is harmless.
  setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), 10);
  std::unique_lock<std::mutex> lock(mu_);
  for (;;) {
    cv_.wait(lock, [this] { return job_todo_ || stop_; });
    if (stop_) return;
    lock.unlock();
    FaceLocator::Detection d;
    try {
      d = locator_.detect(job_bgr_, rig_, job_width_times_depth_);
    } catch (...) {  // an OpenCV error stays here: no anchor learned from this frame
      d = FaceLocator::Detection();
    }
    lock.lock();
    job_result_ = d;
    job_todo_ = false;
    job_done_ = true;
    cv_.notify_all();
  }
}

void FrameTracker::start_anchor_job(const cv::Mat& bgr) {
  bgr.copyTo(job_bgr_);  // same size and type as the buffer made on the first frame: no allocation
  job_pose_ = state_.camera_from_head;
  job_width_times_depth_ = width_times_depth_;
  job_pending_ = true;
  job_age_ = 0;
  {
    const std::lock_guard<std::mutex> lock(mu_);
    job_todo_ = true;
  }
  cv_.notify_all();
}

void FrameTracker::finish_anchor_job() {
  if (!job_pending_) return;
  FaceLocator::Detection d;
  {
    std::unique_lock<std::mutex> lock(mu_);
    cv_.wait(lock, [this] { return job_done_; });
    job_done_ = false;
    d = job_result_;
  }
  job_pending_ = false;
  ++anchor_counts_.worker_runs;
  learn_anchor(d, job_pose_);
}

void FrameTracker::learn_anchor(const FaceLocator::Detection& d,
                                const Eigen::Isometry3d& camera_from_head) {
  if (!d.has_point || !d.direct) return;
  const Eigen::Vector3d c = camera_from_head * anchor_in_head_;
  // Depth of the face centre times the box width: depth from a box alone next time.
  width_times_depth_ = d.direct_box.width * c.z();
  if (d.mirror) anchor_in_head_ = camera_from_head.inverse() * d.point_in_camera;
  anchor_known_ = true;
}

void FrameTracker::set_initial_pose(const Eigen::Isometry3d& camera_from_head) {
  FitState s;
  s.camera_from_head = camera_from_head;
  set_initial_state(s);
}

void FrameTracker::set_initial_state(const FitState& s) {
  last_good_ = s;
  state_ = s;
  lost_ = false;
  first_ = false;
  bad_run_ = 0;
  last_rms_ = 0;
}

void FrameTracker::reset() {
  lost_ = true;
  bad_run_ = 0;
}

bool FrameTracker::is_bad(const FitStats& st) const {
  if (!std::isfinite(st.rms) || st.rms > options_.lost_rms) return true;
  if (st.samples[0] + st.samples[1] < options_.min_samples) return true;
  if (state_.params.cwiseAbs().maxCoeff() > options_.max_abs_param) return true;
  for (int v = 0; v < 2; ++v)
    if (st.samples[v] > 0 && !(state_.gain[v] > 0.5 && state_.gain[v] < 2.0)) return true;
  return false;
}

void FrameTracker::reinitialise(const cv::Mat& bgr) {
  // The anchor as an inline detection would have left it, and the locator back from the worker.
  finish_anchor_job();
  std::vector<Eigen::Isometry3d> bases = {last_good_.camera_from_head};
  if (locator_.loaded()) {
    const FaceLocator::Detection d = locator_.detect(bgr, rig_, width_times_depth_);
    if (use_worker_) reinit_detection_ = d, have_reinit_detection_ = true;
    if (d.has_point) {
      Eigen::Isometry3d p = last_good_.camera_from_head;
      p.translation() = d.point_in_camera - p.linear() * anchor_in_head_;
      bases.push_back(p);
    }
  }
  // Candidates: each base, turned a little about the head's vertical axis and nodded.
  const int level = fitter_.levels() - 1;
  std::vector<std::pair<double, FitState>> ranked;
  std::vector<int> base_of;  // per candidate, its base
  for (size_t bi = 0; bi < bases.size(); ++bi) {
    const Eigen::Isometry3d& base = bases[bi];
    const Eigen::Vector3d up = base.linear().col(2), side = base.linear().col(1);
    for (double yaw : {0.0, -12.0, 12.0})
      for (double pitch : {0.0, -8.0, 8.0}) {
        FitState c;
        const Eigen::Matrix3d turn =
            (Eigen::AngleAxisd(yaw * M_PI / 180, up) * Eigen::AngleAxisd(pitch * M_PI / 180, side))
                .toRotationMatrix();
        // Turn about the anchor (the face's centre) so it stays where it was found.
        const Eigen::Vector3d a = base * anchor_in_head_;
        c.camera_from_head.linear() = turn * base.linear();
        c.camera_from_head.translation() = a - c.camera_from_head.linear() * anchor_in_head_;
        const double cost = fitter_.coarse_cost(c, level);
        if (std::isfinite(cost)) ranked.emplace_back(cost, c), base_of.push_back(int(bi));
      }
  }
  // Best coarse cost first (stable: on a tie the earlier candidate, the unturned base), and the
  // two best of every base: the coarse cost can prefer a wrong base's candidates (a face box
  // triangulated 100 mm too near, speaker 1007's webcam session) over the right base turned
  // the wrong way; track() descends from each in turn until one fits.
  std::vector<size_t> order(ranked.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return ranked[a].first < ranked[b].first; });
  starts_.clear();
  std::vector<int> taken(bases.size(), 0);
  for (size_t i : order)
    if (taken[size_t(base_of[i])]++ < 2) starts_.push_back(ranked[i].second);
  if (starts_.empty()) {  // nothing projects: the last good pose
    starts_.emplace_back();
    starts_[0].camera_from_head = last_good_.camera_from_head;
  }
  state_ = starts_[0];  // params neutral, gain 1, offset 0
}

void FrameTracker::track(const cv::Mat& bgr, TrackResult* r) {
  const base::Stopwatch wall;
  const double cpu0 = thread_cpu_us();
  fitter_.set_frame(bgr);
  have_reinit_detection_ = false;
  if (job_pending_ && ++job_age_ >= kAnchorPickupFrames) finish_anchor_job();
  // The worker's frame buffer, made once (on the first frame, which allocates anyway).
  if (use_worker_ && worker_.joinable() && !job_pending_ &&
      (job_bgr_.size() != bgr.size() || job_bgr_.type() != bgr.type()))
    job_bgr_.create(bgr.size(), bgr.type());
  const bool was_lost = lost_;
  if (lost_) reinitialise(bgr);
  // From a re-initialisation the shading is held (at 0) until the pose has settled.
  bool hold = was_lost && options_.illumination != Illumination::kGainOffset;
  FitStats st = options_.method == Method::kSeed ? fitter_.fit_seed(&state_, hold, was_lost)
                                                 : fitter_.fit_gn(&state_, hold);
  if (was_lost && options_.method == Method::kSeed) {
    // A local descent from one start: from the next-best candidates too, keep the lowest RMS.
    for (size_t i = 1; i < starts_.size(); ++i) {
      FitState s = starts_[i];
      const FitStats t = fitter_.fit_seed(&s, hold, true);
      if (t.rms < st.rms) st = t, state_ = s;
    }
  }
  const bool seed = options_.method == Method::kSeed;
  const double restart = seed ? options_.seed_restart_ratio : options_.gn_restart_ratio;
  if (!was_lost && restart > 0 && last_rms_ > 0 && st.rms > restart * last_rms_) {
    // Left in a local minimum (see TrackOptions::seed_restart_ratio, gn_restart_ratio): descend
    // again from the pose reached with the parameters halfway to neutral, and from neutral
    // (frame 1's start); keep the lowest RMS.
    const FitState reached = state_;
    int iterations = st.iterations;
    for (const double shrink : {0.5, 0.0}) {
      FitState s = reached;
      s.params *= shrink;
      const FitStats t = seed ? fitter_.fit_seed(&s, hold, false) : fitter_.fit_gn(&s, hold);
      iterations += t.iterations;
      if (t.rms < st.rms) st = t, state_ = s;
    }
    st.iterations = iterations;
  }
  if (was_lost && options_.method == Method::kGaussNewton) {
    // From a re-initialisation (the first frame, a recovery) the pose may be degrees off, more
    // than one pass covers (6.8° left on free.yaml's first frame): more passes until it settles,
    // then (the shading released) until it settles again. From each of the best coarse
    // candidates (reinitialise) in turn while the fit is bad, keeping the lowest RMS: the
    // coarse cost alone preferred a face box triangulated 100 mm too near over the right
    // training pose on a webcam session (speaker 1007) and lost its first 10 frames.
    auto settle = [&](FitState* state, FitStats first, bool hold_shading) {
      FitStats t = first;
      for (int k = 1; k < options_.settle_passes; ++k) {
        const FitState before = *state;
        const int iterations = t.iterations, syntheses = t.syntheses;
        t = fitter_.fit_gn(state, hold_shading);
        t.iterations += iterations, t.syntheses += syntheses;
        const double dr = Eigen::AngleAxisd(state->camera_from_head.linear() *
                                            before.camera_from_head.linear().transpose())
                              .angle();
        const double dt =
            (state->camera_from_head.translation() - before.camera_from_head.translation()).norm();
        const double dp = (state->params - before.params).cwiseAbs().maxCoeff();
        if (dr < 0.02 * M_PI / 180 && dt < 0.05 && dp < 0.01) {
          if (!hold_shading) break;
          hold_shading = false;
        }
      }
      return t;
    };
    st = settle(&state_, st, hold);
    for (size_t i = 1; i < starts_.size() && is_bad(st); ++i) {
      FitState c = starts_[i];
      const FitStats t = settle(&c, fitter_.fit_gn(&c, hold), hold);
      if (t.rms < st.rms || (!std::isfinite(st.rms) && std::isfinite(t.rms))) {
        const int iterations = st.iterations + t.iterations, syntheses = st.syntheses + t.syntheses;
        st = t, state_ = c;
        st.iterations = iterations, st.syntheses = syntheses;
      }
    }
  }
  const bool bad = is_bad(st);
  last_rms_ = bad ? 0 : st.rms;
  bad_run_ = bad ? bad_run_ + 1 : 0;
  TrackStatus status = TrackStatus::kTracking;
  if (was_lost) {
    if (!bad) {
      lost_ = false;
      status = first_ ? TrackStatus::kTracking : TrackStatus::kRecovered;
    } else {
      status = TrackStatus::kLost;
    }
  } else if (bad_run_ >= options_.lost_after) {
    lost_ = true;
    status = TrackStatus::kLost;
  }
  first_ = false;
  if (!bad) {
    last_good_ = state_;
    // Learn the detector's anchor once in a while on good frames (costs a detection): the
    // re-initialisation's of this frame if there was one, else on the worker (one at a time; a
    // detection that found no face is tried again on the good frame after it is applied).
    if (locator_.loaded() && (!anchor_known_ || ++frames_since_anchor_ > 250) && !job_pending_) {
      frames_since_anchor_ = 0;
      if (have_reinit_detection_) {
        ++anchor_counts_.reused;
        learn_anchor(reinit_detection_, state_.camera_from_head);
      } else if (use_worker_ && worker_.joinable() && job_bgr_.size() == bgr.size() &&
                 job_bgr_.type() == bgr.type()) {
        start_anchor_job(bgr);
      } else {
        ++anchor_counts_.inline_runs;
        learn_anchor(locator_.detect(bgr, rig_, width_times_depth_), state_.camera_from_head);
      }
    }
  } else if (state_.params.cwiseAbs().maxCoeff() > options_.max_abs_param ||
             !state_.camera_from_head.matrix().allFinite()) {
    state_ = last_good_;  // never carry an implausible posture into the next frame
    state_.params.setZero();
  }
  for (int v = 0; v < 2; ++v) {
    state_.gain[v] = std::clamp(state_.gain[v], 0.2, 5.0);
    // Shading changing the gain by more than itself is no illumination: start over at 0.
    for (double& c : state_.shade[v])
      if (!(std::abs(c) < 1)) c = 0;
  }

  r->params = state_.params;
  r->camera_from_head = state_.camera_from_head;
  if (options_.smooth) {
    const double a = options_.smooth_alpha;
    if (!have_smooth_ || status != TrackStatus::kTracking) {
      smooth_params_ = state_.params, smooth_pose_ = state_.camera_from_head;
      have_smooth_ = true;
    } else {
      smooth_params_ = a * state_.params + (1 - a) * smooth_params_;
      const Eigen::Quaterniond q0(smooth_pose_.linear()), q1(state_.camera_from_head.linear());
      smooth_pose_.linear() = q0.slerp(a, q1).toRotationMatrix();
      smooth_pose_.translation() =
          a * state_.camera_from_head.translation() + (1 - a) * smooth_pose_.translation();
    }
    r->params = smooth_params_;
    r->camera_from_head = smooth_pose_;
  }
  const model::LipMeasures lips =
      model::lip_measures(model_, r->params);  // of the published parameters
  r->lip_aperture_mm = lips.aperture_mm, r->lip_width_mm = lips.width_mm;
  r->rms_view = st.rms_view;
  r->rms = st.rms;
  r->samples = st.samples;
  r->gain = state_.gain;
  r->offset = state_.offset;
  r->iterations = st.iterations;
  r->status = status;
  r->fit_us = wall.elapsed_us();
  r->fit_cpu_us = thread_cpu_us() - cpu0;
}

}  // namespace mother::tracker
