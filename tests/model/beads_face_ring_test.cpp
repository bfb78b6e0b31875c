// Two guards for real rooms and real jaws: a green blob in the room behind the speaker is not a
// bead (detect_beads' face ring, MeasureOptions::min_skin_share), and LT from lower-teeth rays
// that cross far from where the lips put it is refused for the lip shape's LT (corpus_lt).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

#include "model/corpus_chart.hpp"
#include "model/lip_shape.hpp"
#include "model/measure.hpp"

namespace mother::model {
namespace {

TEST(BeadsFaceRing, GreenBlobsOffTheFaceAreNotBeads) {
  // Left half skin (a face), right half a green-and-black bookshelf; beads on both.
  cv::Mat img(200, 320, CV_8UC3, cv::Scalar(60, 110, 190));  // BGR skin
  img(cv::Rect(160, 0, 160, 200)).setTo(cv::Scalar(40, 40, 40));
  cv::rectangle(img, cv::Rect(200, 0, 40, 200), cv::Scalar(60, 140, 60), cv::FILLED);
  const std::vector<cv::Point> face = {{40, 40}, {80, 100}, {120, 160}},
                               room = {{185, 50}, {270, 120}, {290, 40}};
  for (const auto& pts : {face, room})
    for (const cv::Point& p : pts) cv::circle(img, p, 4, cv::Scalar(60, 200, 40), cv::FILLED);
  cv::GaussianBlur(img, img, cv::Size(0, 0), 0.7);
  MeasureOptions o;
  o.min_skin_share = 0.4;  // what a cluttered room wants (off by default)
  const capture::PixelRect all{0, 0, img.cols, img.rows};
  auto near = [](const std::vector<Blob>& b, cv::Point p) {
    for (const Blob& x : b)
      if (cv::norm(x.px - cv::Point2d(p)) < 1.5) return true;
    return false;
  };
  const std::vector<Blob> every = detect_beads(img, all, o, false);
  const std::vector<Blob> on_face = detect_beads(img, all, o, true);
  for (const cv::Point& p : face) {
    EXPECT_TRUE(near(every, p)) << p;
    EXPECT_TRUE(near(on_face, p)) << "bead on the face lost at " << p;
  }
  for (const cv::Point& p : room) {
    EXPECT_TRUE(near(every, p)) << p;  // without the ring test the room's blobs are beads
    EXPECT_FALSE(near(on_face, p)) << "room blob kept at " << p;
  }
  o.min_skin_share = 0;  // off: everything again
  EXPECT_EQ(detect_beads(img, all, o, true).size(), every.size());
}

// Sightings of the lower teeth's edge: rays from a camera 450 mm in front of the face through
// the point X carried by the jaw's rotation (about the y axis through a condyle).
std::vector<TeethSighting> rays_through(const Eigen::Vector3d& X) {
  std::vector<TeethSighting> s;
  for (int k = 0; k < 6; ++k) {
    const double a = (-2 + 1.6 * k) * M_PI / 180;  // jaw 8° of rotation in all
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    const Eigen::Vector3d condyle(-85, 0, 25);
    const Eigen::Matrix3d R = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix();
    T.topLeftCorner<3, 3>() = R;
    T.topRightCorner<3, 1>() = condyle - R * condyle;
    const Eigen::Vector3d cam(450, 5 * k - 10, 20);
    const Eigen::Vector3d p = R * X + T.topRightCorner<3, 1>();
    s.push_back({T, cam, (p - cam).normalized()});
  }
  return s;
}

TEST(CorpusLt, TeethRaysFarFromTheLipsAreRefused) {
  const LipChart lips = LipShape::generic().place(10, 8, 50, -3);
  const Eigen::Vector3d from_lips = LipShape::generic().lt_from(lips);
  Eigen::Vector3d lt;
  std::string log;
  // Rays through a point 2 mm from the lips' LT: the teeth decide.
  const Eigen::Vector3d near = from_lips + Eigen::Vector3d(-2, 0, 0);
  ASSERT_TRUE(corpus_lt(rays_through(near), {}, &lips, &lt, &log)) << log;
  EXPECT_LT((lt - near).norm(), 0.2) << log;
  EXPECT_NE(log.find("lower teeth's edge"), std::string::npos) << log;
  // Rays that meet 40 mm deeper (a consistent but wrong crossing): the lips' LT instead.
  const Eigen::Vector3d far = from_lips + Eigen::Vector3d(-40, 0, 0);
  ASSERT_TRUE(corpus_lt(rays_through(far), {}, &lips, &lt, &log)) << log;
  EXPECT_LT((lt - from_lips).norm(), 1e-9) << log;
  EXPECT_NE(log.find("rays cross"), std::string::npos) << log;
}

}  // namespace
}  // namespace mother::model
