#include "tracker/face_locator.hpp"

#include <opencv2/imgproc.hpp>
#include <vector>

namespace mother::tracker {

base::Status FaceLocator::load(const std::string& dir) {
  const std::string f = dir + "/haarcascade_frontalface_alt2.xml";
  const std::string p = dir + "/haarcascade_profileface.xml";
  if (!frontal_.load(f)) return base::Status::Error(ENOENT, f + ": cannot load the cascade");
  if (!profile_.load(p)) return base::Status::Error(ENOENT, p + ": cannot load the cascade");
  loaded_ = true;
  return base::Status::Ok();
}

namespace {
// Largest detection, or an empty rect.
cv::Rect largest(const std::vector<cv::Rect>& v) {
  cv::Rect best;
  for (const cv::Rect& r : v)
    if (r.area() > best.area()) best = r;
  return best;
}
cv::Rect clip(const capture::PixelRect& p, const cv::Size& s) {
  return cv::Rect(p.x, p.y, p.w, p.h) & cv::Rect(0, 0, s.width, s.height);
}
}  // namespace

FaceLocator::Detection FaceLocator::detect(const cv::Mat& bgr, const calib::Rig& rig,
                                           double width_times_depth) {
  Detection d;
  if (!loaded_ || bgr.empty()) return d;
  if (bgr.channels() == 3)
    cv::cvtColor(bgr, grey_, cv::COLOR_BGR2GRAY);
  else
    grey_ = bgr;
  std::vector<cv::Rect> found;
  // Direct view, frontal.
  const cv::Rect dr = clip(rig.split.direct, grey_.size());
  if (dr.area() > 0) {
    cv::equalizeHist(grey_(dr), view_);
    frontal_.detectMultiScale(view_, found, 1.1, 3, 0, cv::Size(40, 40));
    const cv::Rect b = largest(found);
    if (b.area() > 0) {
      d.direct = true;
      d.direct_box = cv::Rect2d(b.x + dr.x, b.y + dr.y, b.width, b.height);
    }
  }
  // Mirror view, profile: unflipped as recorded and flipped, the larger wins. A monocular rig
  // has none (its split.mirror is the empty rectangle): depth from the direct box below.
  const cv::Rect mr = rig.has_mirror() ? clip(rig.split.mirror, grey_.size()) : cv::Rect();
  if (mr.area() > 0) {
    cv::equalizeHist(grey_(mr), view_);
    cv::flip(view_, flipped_, 1);
    profile_.detectMultiScale(view_, found, 1.1, 3, 0, cv::Size(40, 40));
    cv::Rect a = largest(found);
    profile_.detectMultiScale(flipped_, found, 1.1, 3, 0, cv::Size(40, 40));
    cv::Rect b = largest(found);
    if (b.area() > a.area()) {  // map the flipped box back
      b.x = mr.width - b.x - b.width;
      a = b;
    }
    if (a.area() > 0) {
      d.mirror = true;
      d.mirror_box = cv::Rect2d(a.x + mr.x, a.y + mr.y, a.width, a.height);
    }
  }
  auto centre = [](const cv::Rect2d& r) {
    return cv::Point2d(r.x + 0.5 * r.width - 0.5, r.y + 0.5 * r.height - 0.5);
  };
  if (d.direct && d.mirror) {
    const calib::Rig::Triangulation t = rig.triangulate(centre(d.direct_box), centre(d.mirror_box));
    if (t.ok && t.residual_px < 0.1 * d.direct_box.width) {
      d.has_point = true;
      d.point_in_camera = t.x_in_camera;
      return d;
    }
  }
  if (d.direct) {
    const double fx = rig.K(0, 0);
    const double wd = width_times_depth > 0 ? width_times_depth : 140.0 * fx;
    const double z = wd / d.direct_box.width;
    const cv::Point2d n = rig.undistort(centre(d.direct_box));
    d.has_point = true;
    d.point_in_camera = Eigen::Vector3d(n.x * z, n.y * z, z);
  }
  return d;
}

}  // namespace mother::tracker
