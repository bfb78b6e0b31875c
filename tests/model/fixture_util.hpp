// tests/model/fixture_util.hpp — shared pieces of the model/ tests that read the committed
// fixtures or need a rig: a synthetic mirror rig and a walk over the corpus fixture's central
// (labelled) frames, decoded, beside their truth.
//
//   int n = for_each_central_corpus_frame(
//       [&](const cv::Mat& bgr, const TruthFrame& tf, const Truth& t) { ... });  // t.rig etc.
//   ASSERT_GT(n, 30);
//
// Pitfall: a fixture that cannot be read or decoded is a test failure (ADD_FAILURE) and ends the
// walk early: check the count it returns.
#pragma once

#include <functional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "base/status.hpp"
#include "calib/rig.hpp"
#include "model/eval_truth.hpp"
#include "model/measure.hpp"

namespace mother::model::test {

inline const std::string kFixtureDir = std::string(MOTHER_SOURCE_DIR) + "/fixtures/";

// 640×480, fx 650, fy 652, mild distortion, a 45° mirror at 450 mm (the fixtures' rig).
calib::Rig synthetic_rig();

// camera_from_head of a speaker facing the camera (head +x → camera −z, +y → +x, +z → −y),
// turned by yaw_deg about the head's vertical axis, the head frame's origin at t (camera, mm).
Eigen::Matrix4d facing_head_pose(double yaw_deg, const Eigen::Vector3d& t);

// Calls fn(frame, its truth, the whole truth) for every central frame of fixtures/corpus.mkv's
// labelled segments, decoded as `mother measure` decodes them (MeasureOptions' jpeg_restore);
// returns how many.
int for_each_central_corpus_frame(
    const std::function<void(const cv::Mat& bgr, const TruthFrame& frame, const Truth& truth)>& fn);

// Writes `frames` (640×480 BGR) as a BGR3 recording at `path`, 25 frames/s (frame i: sequence
// i, timestamp 40 ms × i).
base::Status write_bgr_recording(const std::string& path, const std::vector<cv::Mat>& frames);

}  // namespace mother::model::test
