// tracker/face_locator.hpp — where the head is when the track is lost: OpenCV Haar cascades
// (Debian's opencv-data) find the face frontally in the direct view and in profile in the
// mirror view; the two box centres are triangulated through the rig into a 3D point.
//
//   tracker::FaceLocator loc;
//   base::Status s = loc.load();            // /usr/share/opencv4/haarcascades
//   tracker::FaceLocator::Detection d = loc.detect(bgr, rig);
//   if (d.has_point) pose.translation() = d.point_in_camera - pose.linear() * anchor_in_head;
//
// The box centres are not one physical point (frontal: between the eyes and the mouth; profile:
// the cheek), so the triangulated point is a rough "face centre": the tracker learns where it
// lies in the head frame on well-tracked frames (FaceAnchor) and uses that to place the head.
// With the direct view only, depth comes from the box width (learned too, else a 140 mm face):
// always so with a monocular rig (calib::Rig::has_mirror() false), whose mirror is not searched.
//
// Pitfalls: the profile cascade detects faces turned one way: the mirror view is tried as is and
// flipped. Detection costs tens of milliseconds: run it when the track is lost, and off the
// per-frame path otherwise (FrameTracker re-learns its anchor on a worker thread).
// Threads: a FaceLocator (its cascades) is used by one thread at a time (the tracker's).
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <opencv2/objdetect.hpp>
#include <string>

#include "base/status.hpp"
#include "calib/rig.hpp"

namespace mother::tracker {

class FaceLocator {
 public:
  struct Detection {
    bool direct = false, mirror = false;  // a face was found in that view
    cv::Rect2d direct_box, mirror_box;    // full-frame pixels (mirror box unflipped)
    bool has_point = false;               // a 3D face centre could be estimated
    Eigen::Vector3d point_in_camera = Eigen::Vector3d::Zero();  // mm
  };

  base::Status load(const std::string& dir = "/usr/share/opencv4/haarcascades");
  bool loaded() const { return loaded_; }
  // face_width_px_mm: learned product box width (px) × depth (mm) of the direct view's box,
  // ≤ 0 when unknown (then a 140 mm wide face is assumed).
  Detection detect(const cv::Mat& bgr, const calib::Rig& rig, double width_times_depth = 0);

 private:
  cv::CascadeClassifier frontal_, profile_;
  bool loaded_ = false;
  cv::Mat grey_, view_, flipped_;
};

}  // namespace mother::tracker
