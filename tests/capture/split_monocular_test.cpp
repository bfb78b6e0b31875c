// A camera without a mirror: SplitGeometry::whole (the mirror rectangle {0, 0, 0, 0}) checks,
// MirrorSplit gives the whole frame as the direct view and no mirror view; any other empty
// mirror rectangle is still refused.
#include <gtest/gtest.h>

#include "capture/split.hpp"

namespace mother::capture {
namespace {

TEST(SplitMonocular, WholeFrameIsTheDirectViewAndChecks) {
  const SplitGeometry g = SplitGeometry::whole(641, 480);
  EXPECT_EQ(g.direct, (PixelRect{0, 0, 641, 480}));
  EXPECT_EQ(g.mirror, PixelRect{});
  EXPECT_FALSE(g.has_mirror());
  EXPECT_TRUE(SplitGeometry::halves(641, 480).has_mirror());
  std::string why;
  EXPECT_TRUE(g.check(641, 480, &why)) << why;
  // The direct rectangle is still checked.
  EXPECT_FALSE(g.check(640, 480, &why));
  EXPECT_NE(why.find("direct"), std::string::npos) << why;
}

TEST(SplitMonocular, OtherEmptyMirrorRectanglesAreStillRefused) {
  SplitGeometry g = SplitGeometry::halves(640, 480);
  std::string why;
  for (const PixelRect& r :
       {PixelRect{320, 0, 0, 480}, PixelRect{0, 0, 0, 480}, PixelRect{0, 0, 320, 0}}) {
    g.mirror = r;
    EXPECT_FALSE(g.check(640, 480, &why)) << r.x << "," << r.y << "," << r.w << "," << r.h;
    EXPECT_NE(why.find("mirror"), std::string::npos) << why;
  }
}

TEST(SplitMonocular, SplitGivesTheWholeFrameAndNoMirrorView) {
  cv::Mat full(480, 640, CV_8UC3);
  cv::randu(full, 0, 255);
  const MirrorSplit split(SplitGeometry::whole(640, 480));
  cv::Mat direct, mirror(10, 10, CV_8UC3);  // a stale buffer: released
  split.split(full, &direct, &mirror);
  EXPECT_EQ(direct.size(), full.size());
  EXPECT_EQ(direct.data, full.data);  // no copy
  EXPECT_TRUE(mirror.empty());
  cv::Mat only(5, 5, CV_8UC3);
  split.mirror_view(full, &only);
  EXPECT_TRUE(only.empty());
  // Direct pixels map to themselves.
  const ViewMap& m = split.map(ViewKind::kDirect);
  EXPECT_EQ(m.to_full({12.5, 7.25}), cv::Point2d(12.5, 7.25));
}

}  // namespace
}  // namespace mother::capture
