#include "capture/split.hpp"

#include <opencv2/core.hpp>

namespace mother::capture {

const char* view_name(ViewKind v) { return v == ViewKind::kDirect ? "direct" : "mirror"; }

SplitGeometry SplitGeometry::halves(int width, int height) {
  SplitGeometry g;
  g.direct = {0, 0, width / 2, height};
  g.mirror = {width / 2, 0, width - width / 2, height};
  return g;
}

SplitGeometry SplitGeometry::whole(int width, int height) {
  SplitGeometry g;
  g.direct = {0, 0, width, height};
  g.mirror = {};
  return g;
}

bool SplitGeometry::check(int width, int height, std::string* why) const {
  auto inside = [&](const PixelRect& r, const char* name) {
    if (r.w > 0 && r.h > 0 && r.x >= 0 && r.y >= 0 && r.x + r.w <= width && r.y + r.h <= height)
      return true;
    if (why)
      *why = std::string("split: the ") + name + " rectangle [" + std::to_string(r.x) + ", " +
             std::to_string(r.y) + ", " + std::to_string(r.w) + ", " + std::to_string(r.h) +
             "] is empty or outside the " + std::to_string(width) + "x" + std::to_string(height) +
             " frame";
    return false;
  };
  return inside(direct, "direct") && (!has_mirror() || inside(mirror, "mirror"));
}

MirrorSplit::MirrorSplit(const SplitGeometry& g)
    : geometry_(g), direct_{g.direct, false}, mirror_{g.mirror, g.flip_mirror} {}

void MirrorSplit::split(const cv::Mat& full, cv::Mat* direct, cv::Mat* mirror) const {
  const PixelRect& d = geometry_.direct;
  *direct = full(cv::Rect(d.x, d.y, d.w, d.h));
  mirror_view(full, mirror);
}

void MirrorSplit::mirror_view(const cv::Mat& full, cv::Mat* mirror) const {
  if (!geometry_.has_mirror()) {
    mirror->release();
    return;
  }
  const PixelRect& m = geometry_.mirror;
  cv::Mat roi = full(cv::Rect(m.x, m.y, m.w, m.h));
  if (geometry_.flip_mirror)
    cv::flip(roi, *mirror, 1);  // writes into *mirror's buffer when size/type already match
  else
    roi.copyTo(*mirror);
}

}  // namespace mother::capture
