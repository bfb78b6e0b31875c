// Two guards for real rooms and real jaws: a green blob in the room behind the speaker is not a
// bead (detect_beads' face ring, MeasureOptions::min_skin_share), and the lower teeth's rays are
// weighed against where the lips put LT (corpus_lt; lt_from_teeth with a prior).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>
#include <random>

#include "model/corpus_chart.hpp"
#include "model/jaw_chart.hpp"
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
// `step_deg`: the jaw's turn between sightings; `jaw_noise_deg`: an error of the jaw's angle as
// the chin beads give it (the ray is drawn at the true angle, the sighting carries the noisy one).
std::vector<TeethSighting> rays_through(const Eigen::Vector3d& X, int n = 6, double step_deg = 1.6,
                                        double jaw_noise_deg = 0, unsigned seed = 1) {
  std::vector<TeethSighting> s;
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, jaw_noise_deg);
  for (int k = 0; k < n; ++k) {
    const double a = (-2 + step_deg * k) * M_PI / 180;  // default: jaw 8° of rotation in all
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    const Eigen::Vector3d condyle(-85, 0, 25);
    const Eigen::Matrix3d R = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix();
    T.topLeftCorner<3, 3>() = R;
    T.topRightCorner<3, 1>() = condyle - R * condyle;
    const Eigen::Vector3d cam(450, 5 * k - 10, 20);
    const Eigen::Vector3d p = R * X + T.topRightCorner<3, 1>();
    if (jaw_noise_deg > 0) {  // the sighting's jaw: the true one turned a little more or less
      const Eigen::Matrix3d Rn =
          Eigen::AngleAxisd(a + noise(rng) * M_PI / 180, Eigen::Vector3d::UnitY())
              .toRotationMatrix();
      T.topLeftCorner<3, 3>() = Rn;
      T.topRightCorner<3, 1>() = condyle - Rn * condyle;
    }
    s.push_back({T, cam, (p - cam).normalized()});
  }
  return s;
}

TEST(CorpusLt, TeethRaysAreWeighedAgainstTheLipsLt) {
  const LipChart lips = LipShape::generic().place(10, 8, 50, -3);
  const Eigen::Vector3d from_lips = LipShape::generic().lt_from(lips);
  Eigen::Vector3d lt;
  std::string log;
  // Rays through a point 2 mm deeper than the lips' LT, the jaw turning 8°: the teeth pull LT
  // most of the way (the rays' own SD floor, 0.3 mm, keeps some weight on the prior), and the
  // height is theirs.
  const Eigen::Vector3d near = from_lips + Eigen::Vector3d(-2, 0, 0.5);
  ASSERT_TRUE(corpus_lt(rays_through(near), {}, &lips, &lt, &log)) << log;
  EXPECT_LT((lt - near).norm(), 1.0) << "got " << lt.transpose() << ", rays through "
                                     << near.transpose() << ", prior " << from_lips.transpose();
  EXPECT_LT(std::abs(lt.z() - near.z()), 0.1) << lt.transpose();
  EXPECT_NE(log.find("lower teeth's edge"), std::string::npos) << log;
  // Rays that meet 40 mm deeper (a consistent but wrong crossing, rays that barely turn): the
  // depth stays with the lips' LT.
  const Eigen::Vector3d far = from_lips + Eigen::Vector3d(-40, 0, 0);
  ASSERT_TRUE(corpus_lt(rays_through(far), {}, &lips, &lt, &log)) << log;
  EXPECT_LT(std::abs(lt.x() - from_lips.x()), 3.0)
      << "got " << lt.transpose() << ", prior " << from_lips.transpose() << "\n"
      << log;
}

TEST(CorpusLt, TeethRaysOfASmallJawTurnFixTheHeightAndThePriorKeepsTheDepth) {
  // The corpus fixture's case: the teeth show in two or three postures, the jaw turning 4° across
  // them, and a run of the upper teeth 8 mm higher in another. The crossing alone is refused (or
  // 1–3 mm off along the rays); weighed against the lip shape's LT, the height comes from the
  // rays and the depth stays near the prior.
  const Eigen::Vector3d X(-3.2, 0, -8.5), prior = X + Eigen::Vector3d(-1.5, 0, -0.8);
  std::vector<TeethSighting> s = rays_through(X, 6, 0.8, 0.1, 3);
  for (const TeethSighting& t : rays_through(X + Eigen::Vector3d(0, 0, 8), 3, 0.5)) s.push_back(t);
  const LtFromTeeth alone = lt_from_teeth(s, {});
  EXPECT_FALSE(alone.ok && (alone.lt_in_chart - X).norm() < 0.5)
      << "the crossing alone should fail or be off: " << alone.lt_in_chart.transpose();
  const LtFromTeeth r = lt_from_teeth(s, {}, &prior);
  ASSERT_TRUE(r.ok) << r.why;
  EXPECT_EQ(r.used, 6) << "the upper teeth's rays must be dropped";
  EXPECT_LT(std::abs(r.lt_in_chart.z() - X.z()), 0.15) << r.lt_in_chart.transpose();
  EXPECT_LT((r.lt_in_chart - X).norm(), (prior - X).norm())
      << "got " << r.lt_in_chart.transpose() << ", prior " << prior.transpose();
  // Fewer agreeing sightings than min_frames: no answer (the caller keeps the prior).
  const std::vector<TeethSighting> few(s.begin(), s.begin() + 3);
  EXPECT_FALSE(lt_from_teeth(few, {}, &prior).ok);
}

}  // namespace
}  // namespace mother::model
