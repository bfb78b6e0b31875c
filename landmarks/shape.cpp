// The 68-point measures and the .pts reader (see shape.hpp).
#include "landmarks/shape.hpp"

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

namespace mother::landmarks {

namespace {

double dist(const cv::Point2d& a, const cv::Point2d& b) { return std::hypot(a.x - b.x, a.y - b.y); }

std::string trim(const std::string& s) {
  size_t a = s.find_first_not_of(" \t\r\n");
  if (a == std::string::npos) return "";
  size_t b = s.find_last_not_of(" \t\r\n");
  return s.substr(a, b - a + 1);
}

}  // namespace

double inter_ocular(const Shape& s) { return dist(s[kPEyeOuterRight], s[kPEyeOuterLeft]); }

double inner_lip_gap(const Shape& s) {
  // iBUG 62↔68, 63↔67, 64↔66: upper index kPInnerUpper + k faces lower index 67 − k (0-based).
  double sum = 0;
  for (int k = 0; k < 3; ++k) sum += dist(s[size_t(kPInnerUpper + k)], s[size_t(67 - k)]);
  return sum / 3.0;
}

double mouth_width(const Shape& s) { return dist(s[kPMouthRight], s[kPMouthLeft]); }

double normalized_lip_gap(const Shape& s) {
  double iod = inter_ocular(s);
  return iod > 0 ? inner_lip_gap(s) / iod : 0.0;
}

double normalized_mean_error(const Shape& found, const Shape& truth) {
  double iod = inter_ocular(truth);
  if (!(iod > 0)) return std::numeric_limits<double>::quiet_NaN();
  double sum = 0;
  for (int i = 0; i < kNumPoints; ++i) sum += dist(found[size_t(i)], truth[size_t(i)]);
  return sum / kNumPoints / iod;
}

cv::Rect2d bounding_box(const Shape& s) {
  double x0 = s[0].x, x1 = s[0].x, y0 = s[0].y, y1 = s[0].y;
  for (const cv::Point2d& p : s) {
    x0 = std::min(x0, p.x);
    x1 = std::max(x1, p.x);
    y0 = std::min(y0, p.y);
    y1 = std::max(y1, p.y);
  }
  return {x0, y0, x1 - x0, y1 - y0};
}

Status read_pts(const std::string& path, Shape* shape) {
  std::ifstream in(path);
  if (!in) return Status::Errno(errno, path);
  auto bad = [&](int line, const std::string& why) {
    return Status::Error(Status::kBadInput, path + ":" + std::to_string(line) + ": " + why);
  };
  std::string line;
  int n = 0, count = -1;
  bool in_points = false, closed = false;
  int got = 0;
  Shape s{};
  while (std::getline(in, line)) {
    ++n;
    const std::string t = trim(line);
    if (t.empty()) continue;
    if (closed) return bad(n, "text after the closing '}'");
    if (!in_points) {
      if (t.rfind("version:", 0) == 0) continue;
      if (t.rfind("n_points:", 0) == 0) {
        std::istringstream ss(t.substr(9));
        if (!(ss >> count)) return bad(n, "unreadable n_points");
        if (count != kNumPoints)
          return bad(n, "n_points is " + std::to_string(count) + ", expected 68");
        continue;
      }
      if (t == "{") {
        if (count < 0) return bad(n, "'{' before n_points");
        in_points = true;
        continue;
      }
      return bad(n, "unexpected '" + t + "' in the header");
    }
    if (t == "}") {
      closed = true;
      continue;
    }
    if (got >= kNumPoints) return bad(n, "more than 68 points");
    std::istringstream ss(t);
    double x = 0, y = 0;
    std::string rest;
    if (!(ss >> x >> y) || (ss >> rest) || !std::isfinite(x) || !std::isfinite(y))
      return bad(n, "expected two numbers 'x y', got '" + t + "'");
    s[size_t(got++)] = {x - 1.0, y - 1.0};  // 1-based → 0-based pixel centres
  }
  if (!in_points) return bad(n, "no point list ('{' missing): not an iBUG .pts file");
  if (got != kNumPoints) return bad(n, "only " + std::to_string(got) + " of 68 points");
  if (!closed) return bad(n, "closing '}' missing (file truncated?)");
  *shape = s;
  return Status::Ok();
}

}  // namespace mother::landmarks
