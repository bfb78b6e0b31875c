// tracker/image_pyramid.hpp — the fitter's image pyramid and its gradients, written into
// preallocated images: OpenCV's pyrDown and Sobel build filter engines and buffers on every call
// (13 heap allocations per Sobel, measured), these reuse what they were given.
//
//   cv::Mat gx, gy, half;                       // CV_32F, allocated on the first call only
//   tracker::sobel_3x3(grey, &gx, &gy);         // d/dx, d/dy (Sobel / 8: grey levels per pixel)
//   tracker::pyr_down(grey, &half);             // 5×5 Gaussian, every other pixel
//
// They compute what cv::Sobel(…, CV_32F, 1/0, 0/1, 3, 1/8) and cv::pyrDown compute, with the
// same reflect-101 borders (tests/tracker/alloc_test.cpp checks).
// Pitfall: single-channel CV_32F in and out (rows are read through their step: ROIs are fine).
// Threads: any thread (scratch buffers are thread_local); the output buffers are the caller's.
#pragma once

#include <opencv2/core.hpp>

namespace mother::tracker {

void sobel_3x3(const cv::Mat& grey, cv::Mat* gx, cv::Mat* gy);
void pyr_down(const cv::Mat& src, cv::Mat* dst);

}  // namespace mother::tracker
