// tests/sim/rig_opencv.hpp — OpenCV's own cv::projectPoints for the sim tests, as an
// independent reference for the simulator's camera model (tests link opencv_calib3d; the
// simulator itself does not use it).
#pragma once

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <vector>

namespace mother::sim::testing {

inline bool reference_project(const std::vector<cv::Point3d>& obj, const cv::Mat& rvec,
                              const cv::Mat& tvec, const cv::Mat& K, const cv::Mat& dist,
                              std::vector<cv::Point2d>* img) {
  cv::projectPoints(obj, rvec, tvec, K, dist, *img);
  return true;
}

}  // namespace mother::sim::testing
