#include "tests/model/fixture_util.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <set>

#include "capture/decode.hpp"
#include "capture/recording.hpp"
#include "model/chroma_restore.hpp"
#include "model/eval_truth.hpp"

namespace mother::model::test {

base::Status write_bgr_recording(const std::string& path, const std::vector<cv::Mat>& frames) {
  capture::RecordingWriter w;
  capture::SourceInfo info;
  info.kind = "file";
  info.fourcc = capture::kFourccBGR3;
  info.width = 640, info.height = 480, info.stride = 640 * 3, info.fps = 25;
  base::Status s = w.open(path, info);
  for (size_t i = 0; s.ok() && i < frames.size(); ++i) {
    const cv::Mat& img = frames[i];
    CV_Assert(img.type() == CV_8UC3 && img.cols == 640 && img.rows == 480 && img.isContinuous());
    capture::Frame f;
    f.sequence = i, f.timestamp_us = 40000 * int64_t(i), f.fourcc = capture::kFourccBGR3;
    f.width = 640, f.height = 480, f.stride = 640 * 3;
    f.payload.assign(img.data, img.data + img.total() * 3);
    s = w.write(f);
  }
  if (!s.ok()) return s;
  return w.close();
}

Eigen::Matrix4d facing_head_pose(double yaw_deg, const Eigen::Vector3d& t) {
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d(0, 0, -1);
  R.col(1) = Eigen::Vector3d(1, 0, 0);
  R.col(2) = Eigen::Vector3d(0, -1, 0);
  R = R * Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = R;
  T.topRightCorner<3, 1>() = t;
  return T;
}

calib::Rig synthetic_rig() {
  calib::Rig r;
  r.image_size = {640, 480};
  r.K = cv::Matx33d(650, 0, 321.3, 0, 652, 238.2, 0, 0, 1);
  r.dist = cv::Vec<double, 5>(-0.06, 0.04, 0.0008, -0.0005, 0);
  r.split = capture::SplitGeometry::halves(640, 480);
  r.mirror_normal = Eigen::Vector3d(std::cos(M_PI / 4), 0, std::sin(M_PI / 4));
  r.mirror_distance_mm = 450;
  return r;
}

int for_each_central_corpus_frame(
    const std::function<void(const cv::Mat& bgr, const TruthFrame& frame, const Truth& truth)>&
        fn) {
  Truth t;
  Labels labels;
  capture::RecordingReader reader;
  if (!load_truth(kFixtureDir + "corpus.truth.json", &t).ok() ||
      !load_labels(kFixtureDir + "corpus.labels.yaml", &labels).ok() ||
      !reader.open(kFixtureDir + "corpus.mkv").ok()) {
    ADD_FAILURE() << "cannot read the corpus fixture in " << kFixtureDir;
    return 0;
  }
  std::set<int> central;
  for (const Segment& g : labels.segments) central.insert(g.central_frame());
  capture::Decoder dec;
  capture::Frame f;
  cv::Mat bgr;
  int index = -1, n = 0;
  while (reader.read(&f).ok()) {
    if (!central.count(++index)) continue;
    const TruthFrame* tf = t.frame(index);
    if (!decode_restored(dec, f, MeasureOptions{}.jpeg_restore, &bgr).ok() || !tf) {
      ADD_FAILURE() << "corpus frame " << index << ": cannot decode it or no truth for it";
      return n;
    }
    fn(bgr, *tf, t);
    ++n;
  }
  return n;
}

}  // namespace mother::model::test
