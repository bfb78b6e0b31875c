// calib/baseline.hpp — the comparison every mirror calibration should beat: OpenCV's
// stereoCalibrate treating the direct view and the (flipped) mirror view as two free cameras.
//
//   std::vector<calib::BaselineFrame> frames = ...;   // same detections as the main calibration
//   calib::BaselineResult b = calib::run_baseline(frames, {640, 480}, split, start_rig);
//   if (b.ok) { Eigen::Vector3d x; b.triangulate(direct_px, mirror_px, &x); }
//
// Camera 1 is the direct view in full-frame pixels. Camera 2 is the mirror view flipped
// horizontally (u₂ = roi.x + roi.w − 1 − u, v₂ = v − roi.y): reflection + flip is a proper
// camera that sees the real (unmirrored) target, with its own K₂ and distortion (p2 flips sign).
// It ignores that both views share one lens and that the mirror leaves 3 DOF, not 6: 12 more
// parameters to fit from the same corners. The fit is stereoCalibrate's model and objective
// (plain least squares over both cameras' intrinsics, camera2_from_camera1 and every frame's
// pose) over *all* corners of both views: cv::stereoCalibrate itself takes only points seen by
// both cameras, i.e. the few tags seen in both views — on 7 of 10 re-rendered sessions, 3–10
// frames' worth, and 0.8–19 mm of triangulation error. The objective has local minima, so it is
// minimised from up to three starts and the lowest end is kept: calibrateCamera per view
// (started from the main calibration's closed-form start) with the median relative pose;
// cv::stereoCalibrate on the common tags when 3 frames have some; and `also_from`. Its model
// contains ours, so (with `also_from`) its RMS is never above our unweighted RMS on the same
// corners.
//
// Outputs: K₂ and the mirror camera's distortion in flipped-view pixels; R, T (x_view2 = R x_cam1
// + T) in mm; poses camera_from_target of camera 1. run_baseline keeps no state and owns nothing
// after it returns.
//
// Pitfalls: camera 2's pixels are the flipped view's (BaselineResult::to_view2 maps a full-frame
// mirror pixel there) and its p2 has the opposite sign to the lens's; its lower RMS is expected
// (12 more parameters) and does not say which rig triangulates better.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "calib/calibrate.hpp"

namespace mother::calib {

struct BaselineFrame {
  int index = 0;
  std::vector<cv::Point3d> obj[2];  // [direct, mirror] target corners, 4 per tag
  std::vector<cv::Point2d> px[2];   // full-frame pixels
  std::vector<int> ids[2];          // one id per tag
};

// fix_intrinsics: `start` holds known intrinsics (calibrate --intrinsics): both cameras keep them
// (the mirror camera's flipped copy) and only the poses and camera2_from_camera1 are fitted, so
// the comparison is on equal terms. Frames seen in one view only are left out (each camera's
// poses are paired frame by frame). With no frame in both views (an intrinsics-only grid
// session) the baseline is cv::calibrateCamera on the direct view.
// also_from (optional; calibrate() passes our final rig): one more start, written as two
// cameras (camera 2 the flipped reflection); the lowest end came from it on 9 of 17 rendered
// sessions. The objective stays the baseline's; only a start is ours.
BaselineResult run_baseline(const std::vector<BaselineFrame>& frames, cv::Size image_size,
                            const capture::SplitGeometry& split, const Rig& start,
                            bool fix_intrinsics = false, const Rig* also_from = nullptr);

}  // namespace mother::calib
