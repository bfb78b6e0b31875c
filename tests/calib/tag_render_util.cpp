// Synthetic AprilTag renders for the corner refinement tests (tag_render_util.hpp).
#include "tests/calib/tag_render_util.hpp"

#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>

#include <cmath>
#include <cstdlib>
#include <opencv2/imgproc.hpp>

namespace mother::synth {

cv::Mat tag_cells(int id) {
  apriltag_family_t* fam = tag36h11_create();
  image_u8_t* im = apriltag_to_image(fam, id);
  cv::Mat m = cv::Mat(im->height, im->width, CV_8U, im->buf, im->stride).clone();
  free(im->buf);  // image_u8_destroy is not exported by Debian's libapriltag 3.3
  free(im);
  tag36h11_destroy(fam);
  return m;
}

cv::Mat render_tag(int id, const std::array<cv::Point2d, 4>& c, int w, int h, double gamma,
                   double dark, double light) {
  const int ss = 32;
  const cv::Mat cells = tag_cells(id);
  // The tag's neighbourhood (the white ring is 1/8 of the side beyond the black square).
  const cv::Rect box = cv::Rect(cv::boundingRect(std::vector<cv::Point2f>(c.begin(), c.end())) +
                                cv::Size(24, 24) - cv::Point(12, 12)) &
                       cv::Rect(0, 0, w, h);
  // Cell coordinates (pixel edges, 0..10) of the black square's corners p[0..3].
  std::vector<cv::Point2f> src{{1, 9}, {9, 9}, {9, 1}, {1, 1}}, dst;
  for (const cv::Point2d& p : c) dst.emplace_back(float(p.x - box.x), float(p.y - box.y));
  const cv::Matx33d H(cv::getPerspectiveTransform(src, dst));
  // Patch pixel centre s ↔ cell s + ½; output p ↔ big pixel centre ss(p + ½) − ½.
  const cv::Matx33d C(1, 0, 0.5, 0, 1, 0.5, 0, 0, 1);
  const cv::Matx33d B(ss, 0, ss * 0.5 - 0.5, 0, ss, ss * 0.5 - 0.5, 0, 0, 1);
  cv::Mat big(box.height * ss, box.width * ss, CV_8U, cv::Scalar(255)), lin;
  cv::warpPerspective(cells, big, cv::Mat(B * H * C), big.size(), cv::INTER_NEAREST,
                      cv::BORDER_TRANSPARENT);
  cv::resize(big, lin, {}, 1.0 / ss, 1.0 / ss, cv::INTER_AREA);
  cv::Mat full(h, w, CV_32F, cv::Scalar(255));
  lin.convertTo(full(box), CV_32F);
  cv::Mat out(h, w, CV_8U);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double l = (dark + (light - dark) * full.at<float>(y, x) / 255.0) / 255.0;
      out.at<uint8_t>(y, x) = cv::saturate_cast<uint8_t>(255 * std::pow(l, 1 / gamma));
    }
  return out;
}

std::array<cv::Point2d, 4> quad(cv::Point2d ctr, double side, double roll, double keystone) {
  const double hs = side / 2;
  // p[0..3] = bottom-left, bottom-right, top-right, top-left; the top edge shortened.
  const cv::Point2d q[4] = {
      {-hs, hs}, {hs, hs}, {hs * (1 - keystone), -hs}, {-hs * (1 - keystone), -hs}};
  std::array<cv::Point2d, 4> out;
  for (int k = 0; k < 4; ++k)
    out[k] = ctr + cv::Point2d(q[k].x * std::cos(roll) - q[k].y * std::sin(roll),
                               q[k].x * std::sin(roll) + q[k].y * std::cos(roll));
  return out;
}

Err corner_error(const std::array<cv::Point2d, 4>& got, const std::array<cv::Point2d, 4>& want) {
  Err e;
  for (int k = 0; k < 4; ++k) {
    const double d = cv::norm(got[k] - want[k]);
    e.rms += d * d / 4;
    e.worst = std::max(e.worst, d);
  }
  e.rms = std::sqrt(e.rms);
  return e;
}

}  // namespace mother::synth
