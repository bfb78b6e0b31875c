// tests/sim/rig_opencv.hpp — OpenCV's own cv::projectPoints for the sim tests, as an
// independent reference for the simulator's camera model.
//
// The sim test executable does not link opencv_calib3d (tests/CMakeLists.txt links core,
// imgproc, imgcodecs only), so the function is looked up at run time in the installed
// libopencv_calib3d. Pitfall: the symbol name is the C++ mangling of OpenCV 4.x's signature;
// if it ever changes, reference_project() returns false and the tests say so.
#pragma once

#include <dlfcn.h>

#include <opencv2/core.hpp>
#include <vector>

namespace mother::sim::testing {

inline bool reference_project(const std::vector<cv::Point3d>& obj, const cv::Mat& rvec, const cv::Mat& tvec,
                              const cv::Mat& K, const cv::Mat& dist, std::vector<cv::Point2d>* img) {
  using Fn = void (*)(cv::InputArray, cv::InputArray, cv::InputArray, cv::InputArray, cv::InputArray,
                      cv::OutputArray, cv::OutputArray, double);
  static Fn fn = [] {
    void* h = dlopen("libopencv_calib3d.so.406", RTLD_NOW | RTLD_GLOBAL);
    if (!h) h = dlopen("libopencv_calib3d.so", RTLD_NOW | RTLD_GLOBAL);
    return h ? reinterpret_cast<Fn>(dlsym(h, "_ZN2cv13projectPointsERKNS_11_InputArrayES2_S2_S2_S2_RKNS_12_OutputArrayES5_d"))
             : nullptr;
  }();
  if (!fn) return false;
  fn(obj, rvec, tvec, K, dist, *img, cv::noArray(), 0);
  return true;
}

}  // namespace mother::sim::testing
