// render/avatar_feed.hpp — how a live producer (the tracker) drives the avatar window.
//
// The tracker thread must never wait for the display, and the window always wants the newest
// state: the feed is a one-place mailbox where the newest update wins. push() only swaps the
// update into the slot under a mutex (no allocation, no waiting on the consumer's drawing);
// the window calls take() once per displayed frame and draws whatever is newest.
//
//   render::AvatarFeed feed;                      // shared by the tracker and the window
//   // tracker thread                             // window (render thread)
//   render::AvatarUpdate u;                       render::AvatarUpdate cur;
//   u.sequence = frame.sequence;                  while (!quit) {
//   u.timestamp_us = frame.timestamp_us;            if (feed.take(&cur)) { /* new state */ }
//   u.params = fit.params;                          draw(cur);
//   u.camera_from_head = fit.camera_from_head;      if (feed.closed() && !feed.pending()) ...
//   u.camera_bgr = frame_bgr;  // optional        }
//   u.overlay_px = fitted_points_px;  // optional (render::MeshOverlay fills the fitted mesh)
//   u.fps = tracker_fps;
//   feed.push(&u);    // u now holds a recycled update: refill every field you use
//   ...
//   feed.close();     // end of stream: the window may quit or keep showing the last state
//
// Pitfalls: after push(&u), u holds the slot's previous contents (recycled to avoid allocation
// in steady state): set every field again, and clear the optional ones you do not send. A
// cv::Mat is reference-counted: push a frame you will not write to afterwards (clone, or use a
// fresh Mat per frame), or the window may see it half-overwritten. take() is non-blocking.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <mutex>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "model/face_model.hpp"

namespace mother::render {

struct AvatarUpdate {
  uint64_t sequence = 0;                         // camera frame sequence
  int64_t timestamp_us = 0;                      // camera frame timestamp, µs
  model::Params params = model::Params::Zero();  // the six parameters (SDs)
  Eigen::Isometry3d camera_from_head = Eigen::Isometry3d::Identity();  // head pose, mm
  bool pose_valid = false;  // false: the window shows the head frontal, ignoring pose
  cv::Mat camera_bgr;       // optional CV_8UC3 camera frame (full mirror-split frame)
  std::vector<Eigen::Vector2f> overlay_px;        // optional fitted points, pixels of camera_bgr
  std::vector<std::array<int, 2>> overlay_edges;  // optional segments between overlay_px indices
  int overlay_dots = -1;  // a dot on the first N overlay_px only (-1: on all); NaN points and
                          // edges touching them are not drawn (a vertex not seen in a view)
  double fps = 0;         // producer's rate (tracker fps), 0 = unknown
  double rms = -1;        // the fit's RMS error, grey levels (-1: not shown)
  std::string status;     // short producer state shown on the panel ("tracking", "lost"), or ""
};

class AvatarFeed {
 public:
  // Publishes *u (swapped in, never blocks on the consumer); *u receives a recycled update.
  void push(AvatarUpdate* u);
  // Copying convenience for producers that keep their update (allocates for the copy).
  void push_copy(const AvatarUpdate& u);

  // Non-blocking: when an update arrived since the last take, swaps it into *out and returns
  // true; otherwise leaves *out untouched and returns false.
  bool take(AvatarUpdate* out);

  // The producer says no more updates will come (idempotent).
  void close();
  bool closed() const;
  bool pending() const;          // an update waits to be taken
  uint64_t pushed() const;       // updates published so far
  uint64_t taken() const;        // updates the consumer took
  uint64_t overwritten() const;  // updates replaced by a newer one before being taken

 private:
  mutable std::mutex mu_;
  AvatarUpdate slot_;
  bool full_ = false, closed_ = false;
  uint64_t pushed_ = 0, taken_ = 0, overwritten_ = 0;
};

}  // namespace mother::render
