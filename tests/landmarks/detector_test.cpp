// LandmarkDetector (landmarks/detector.hpp): the model file's errors, options, and the accuracy
// on the real annotated photos of ../shared/realdata/landmarks68 (skipped when absent, or when
// Debian's libdlib-data model is not installed).
//
// NME threshold: 0.06 of the outer-eye-corner distance. dlib's 68-point model is reported at
// roughly 0.03–0.06 on LFPW/300-W faces with this normaliser; these two LFPW photos are frontal
// and well lit (we measured 0.015 and 0.027, docs/notes/natural.md: they may be among the model's
// training images, so this is a check that the wrapper's coordinates are right, not a benchmark).
// A wrapper bug — a 1-based/0-based slip, a box or scale mapped wrongly, points in the wrong
// order — moves every point by several pixels and fails it: the check of mirrored order below
// shows a permuted shape lands far above 0.06.
#include "landmarks/detector.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace mother::landmarks {
namespace {

namespace fs = std::filesystem;

const std::string kRealData = "/work/shared/realdata/landmarks68";

bool have_model() { return fs::exists(kDefaultModelPath); }

// One detector for the whole suite: the model takes ~0.5 s to load.
LandmarkDetector* shared_detector() {
  static std::unique_ptr<LandmarkDetector> det = [] {
    std::unique_ptr<LandmarkDetector> d;
    Status s = LandmarkDetector::open(LandmarkOptions{}, &d);
    EXPECT_TRUE(s.ok()) << s.message;
    return d;
  }();
  return det.get();
}

fs::path temp_file(const std::string& name) {
  return fs::temp_directory_path() / ("mother_lm_" + std::to_string(::getpid()) + "_" + name);
}

TEST(LandmarkDetector, MissingModelNamesTheFile) {
  LandmarkOptions o;
  o.model_path = temp_file("absent.dat").string();
  std::unique_ptr<LandmarkDetector> d;
  Status s = LandmarkDetector::open(o, &d);
  EXPECT_EQ(s.code, ENOENT) << s.message;
  EXPECT_NE(s.message.find(o.model_path), std::string::npos) << s.message;
  EXPECT_EQ(d, nullptr);
  EXPECT_EQ(s.exit_code(), 2);
}

TEST(LandmarkDetector, GarbageModelNamesTheFile) {
  const fs::path p = temp_file("garbage.dat");
  for (const std::string& bytes :
       {std::string("this is not a shape predictor\n"), std::string(4096, '\xff'), std::string()}) {
    std::ofstream(p, std::ios::binary) << bytes;
    LandmarkOptions o;
    o.model_path = p.string();
    std::unique_ptr<LandmarkDetector> d;
    Status s = LandmarkDetector::open(o, &d);
    EXPECT_EQ(s.code, Status::kBadInput) << s.message;
    EXPECT_NE(s.message.find(p.string()), std::string::npos) << s.message;
    EXPECT_NE(s.message.find("not a dlib shape predictor"), std::string::npos) << s.message;
    EXPECT_EQ(d, nullptr);
  }
  fs::remove(p);
}

TEST(LandmarkDetector, DirectoryAsModelIsRefused) {
  LandmarkOptions o;
  o.model_path = fs::temp_directory_path().string();
  std::unique_ptr<LandmarkDetector> d;
  Status s = LandmarkDetector::open(o, &d);
  EXPECT_EQ(s.code, Status::kBadInput) << s.message;
  EXPECT_NE(s.message.find(o.model_path), std::string::npos) << s.message;
}

TEST(LandmarkOptions, CheckRejectsOutOfRangeValues) {
  std::string why;
  EXPECT_TRUE(LandmarkOptions{}.check(&why)) << why;
  LandmarkOptions o;
  o.upsample = 4;
  EXPECT_FALSE(o.check(&why));
  EXPECT_NE(why.find("upsample"), std::string::npos) << why;
  o = {};
  o.detect_width = 50;
  EXPECT_FALSE(o.check(&why));
  o = {};
  o.max_step = 0;
  EXPECT_FALSE(o.check(&why));
  o = {};
  o.model_path.clear();
  EXPECT_FALSE(o.check(&why));
  std::unique_ptr<LandmarkDetector> d;
  EXPECT_EQ(LandmarkDetector::open(o, &d).code, EINVAL);
}

TEST(LandmarkDetector, NoFaceInAFlatImage) {
  if (!have_model()) GTEST_SKIP() << kDefaultModelPath << " absent (apt-get install libdlib-data)";
  LandmarkDetector* det = shared_detector();
  ASSERT_NE(det, nullptr);
  std::vector<Face> faces;
  cv::Mat grey(240, 320, CV_8UC1, cv::Scalar(128));
  ASSERT_TRUE(det->detect(grey, &faces).ok());
  EXPECT_TRUE(faces.empty());
  bool found = true;
  Face f;
  ASSERT_TRUE(det->track(grey, nullptr, &f, &found).ok());
  EXPECT_FALSE(found);
  EXPECT_EQ(det->detect(cv::Mat(), &faces).code, Status::kBadInput);
  EXPECT_EQ(det->detect(cv::Mat(10, 10, CV_32FC1), &faces).code, Status::kBadInput);
}

struct Photo {
  std::string name;
  cv::Mat bgr;
  Shape truth;
};

std::vector<Photo> photos() {
  std::vector<Photo> out;
  for (const char* n : {"image_0001", "image_0010"}) {
    Photo p;
    p.name = n;
    p.bgr = cv::imread(kRealData + "/" + n + ".png", cv::IMREAD_COLOR);
    Status s = read_pts(kRealData + "/" + n + ".pts", &p.truth);
    EXPECT_TRUE(s.ok()) << s.message;
    EXPECT_FALSE(p.bgr.empty()) << n;
    out.push_back(p);
  }
  return out;
}

TEST(LandmarkDetector, RealPhotosNmeBelowSixPercent) {
  if (!fs::exists(kRealData)) GTEST_SKIP() << kRealData << " absent";
  if (!have_model()) GTEST_SKIP() << kDefaultModelPath << " absent";
  LandmarkDetector* det = shared_detector();
  ASSERT_NE(det, nullptr);
  for (const Photo& p : photos()) {
    std::vector<Face> faces;
    ASSERT_TRUE(det->detect(p.bgr, &faces).ok());
    ASSERT_GE(faces.size(), 1u) << p.name;
    const Face& f = faces[0];
    const double nme = normalized_mean_error(f.points, p.truth);
    EXPECT_LT(nme, 0.06) << p.name;
    // The box holds the face: the truth's eye corners and lip corners are inside it.
    for (int i : {kPEyeOuterLeft, kPEyeOuterRight, kPMouthLeft, kPMouthRight})
      EXPECT_TRUE(f.box.contains(p.truth[size_t(i)])) << p.name << " point " << i + 1;
    // Grey input gives the same points (both models read grey intensities).
    cv::Mat grey;
    cv::cvtColor(p.bgr, grey, cv::COLOR_BGR2GRAY);
    std::vector<Face> g;
    ASSERT_TRUE(det->detect(grey, &g).ok());
    ASSERT_GE(g.size(), 1u);
    EXPECT_LT(normalized_mean_error(g[0].points, f.points), 1e-9) << p.name;
    // The threshold can fail: the same points mirrored left↔right (a wrong point order) are far
    // off, as is a shape shifted by a 1-based slip of 3 px on a small face.
    Shape mirrored;
    for (int i = 0; i < kNumPoints; ++i) {
      mirrored[size_t(i)] = f.points[size_t(i)];
      mirrored[size_t(i)].x = 2 * f.box.x + f.box.width - f.points[size_t(i)].x;
    }
    std::swap(mirrored[size_t(kPEyeOuterLeft)], mirrored[size_t(kPEyeOuterRight)]);
    EXPECT_GT(normalized_mean_error(mirrored, p.truth), 0.06) << p.name;
  }
}

TEST(LandmarkDetector, TrackFollowsAShiftedPhoto) {
  if (!fs::exists(kRealData)) GTEST_SKIP() << kRealData << " absent";
  if (!have_model()) GTEST_SKIP() << kDefaultModelPath << " absent";
  LandmarkDetector* det = shared_detector();
  ASSERT_NE(det, nullptr);
  const Photo p = photos()[0];
  // A short "video": the photo translated by 3 px per frame; track() must follow with the shape
  // predictor alone between the periodic detections.
  const auto before = det->counters();
  Face face;
  bool have = false;
  const int n = 12;
  for (int k = 0; k < n; ++k) {
    cv::Mat shifted;
    cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, 3.0 * k, 0, 1, 0);
    cv::warpAffine(p.bgr, shifted, m, p.bgr.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    bool found = false;
    ASSERT_TRUE(det->track(shifted, have ? &face : nullptr, &face, &found).ok());
    ASSERT_TRUE(found) << "frame " << k;
    have = true;
    Shape truth = p.truth;
    for (cv::Point2d& q : truth) q.x += 3.0 * k;
    EXPECT_LT(normalized_mean_error(face.points, truth), 0.06) << "frame " << k;
    EXPECT_EQ(face.detected, k == 0 || k == 10) << "frame " << k;  // redetect_every = 10
  }
  const auto after = det->counters();
  EXPECT_EQ(after.hog_runs - before.hog_runs, 2);
  EXPECT_EQ(after.predictor_runs - before.predictor_runs, n);
  // Gone: a flat frame after the face makes track() report it lost (here at once: the
  // landmarks on a flat image jump or shrink, then no detection is found).
  bool found = true;
  cv::Mat flat(p.bgr.size(), CV_8UC3, cv::Scalar(90, 90, 90));
  Face lost = face;
  for (int k = 0; k < 12 && found; ++k) ASSERT_TRUE(det->track(flat, &lost, &lost, &found).ok());
  EXPECT_FALSE(found);
}

}  // namespace
}  // namespace mother::landmarks
