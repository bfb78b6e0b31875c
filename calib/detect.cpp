#include "calib/detect.hpp"

#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "calib/camera_model.hpp"

namespace mother::calib {

const char* tag_view_name(TagView v) {
  switch (v) {
    case TagView::kDirect:
      return "direct";
    case TagView::kMirror:
      return "mirror";
    default:
      return "whole";
  }
}

bool DetectorOptions::check(std::string* why) const {
  auto bad = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (!(quad_decimate >= 1 && quad_decimate <= 4)) return bad("quad_decimate must be in 1..4");
  if (!(quad_sigma >= 0 && quad_sigma <= 2)) return bad("quad_sigma must be in 0..2");
  if (!(decode_sharpening >= 0 && decode_sharpening <= 1))
    return bad("decode_sharpening must be in 0..1");
  if (nthreads < 1 || nthreads > 64) return bad("nthreads must be in 1..64");
  if (max_hamming < 0 || max_hamming > 2) return bad("max_hamming must be in 0..2");
  if (!(min_decision_margin >= 0 && min_decision_margin <= 255))
    return bad("min_decision_margin must be in 0..255");
  if (!(second_pass_decimate == 0 || (second_pass_decimate >= 1 && second_pass_decimate <= 4)))
    return bad("second_pass_decimate must be 0 (off) or in 1..4");
  if (!(linearize_gamma >= 1 && linearize_gamma <= 3))
    return bad("linearize_gamma must be in 1..3");
  if (subpix_half_window < 0 || subpix_half_window > 10)
    return bad("subpix_half_window must be in 0..10");
  if (!(refine_gamma == 0 || (refine_gamma >= 1 && refine_gamma <= 3)))
    return bad("refine_gamma must be 0 (sRGB) or in 1..3");
  if (!refine.check(why)) return false;
  if (!grid.check(why)) return false;
  if (!ring.check(why)) return false;
  return true;
}

// RAII over the detector and its family (the family must outlive the detector).
struct TagDetector::Impl {
  cv::Mat lut;  // gamma mapping before quad detection (empty when off)
  cv::Mat linear;
  apriltag_family_t* family = nullptr;
  apriltag_detector_t* detector = nullptr;
  apriltag_detector_t* second = nullptr;  // the second quad search (second_pass_decimate)
  ~Impl() {
    if (detector) apriltag_detector_destroy(detector);
    if (second) apriltag_detector_destroy(second);
    if (family) tag36h11_destroy(family);
  }
};

namespace {

apriltag_detector_t* make_detector(apriltag_family_t* family, const DetectorOptions& o,
                                   double decimate) {
  apriltag_detector_t* d = apriltag_detector_create();
  apriltag_detector_add_family_bits(d, family, o.max_hamming);
  d->quad_decimate = float(decimate);
  d->quad_sigma = float(o.quad_sigma);
  d->refine_edges = o.refine_edges;
  d->decode_sharpening = o.decode_sharpening;
  d->nthreads = o.nthreads;
  return d;
}

}  // namespace

TagDetector::TagDetector(const DetectorOptions& options)
    : impl_(std::make_unique<Impl>()), options_(options) {
  impl_->family = tag36h11_create();
  impl_->detector = make_detector(impl_->family, options, options.quad_decimate);
  if (options.second_pass_decimate > 0 && options.second_pass_decimate != options.quad_decimate)
    impl_->second = make_detector(impl_->family, options, options.second_pass_decimate);
  if (options.linearize_gamma > 1) {
    impl_->lut.create(1, 256, CV_8U);
    for (int v = 0; v < 256; ++v)
      impl_->lut.at<uint8_t>(v) =
          cv::saturate_cast<uint8_t>(255 * std::pow(v / 255.0, options.linearize_gamma));
  }
}

TagDetector::~TagDetector() = default;

namespace {

cv::Mat to_gray8(const cv::Mat& in) {
  cv::Mat g;
  if (in.channels() == 3)
    cv::cvtColor(in, g, cv::COLOR_BGR2GRAY);
  else if (in.channels() == 4)
    cv::cvtColor(in, g, cv::COLOR_BGRA2GRAY);
  else
    g = in;
  if (g.depth() != CV_8U) g.convertTo(g, CV_8U);
  return g.isContinuous() ? g : g.clone();
}

// Mean squared Laplacian inside the tag's bounding box (view pixels): falls with blur.
double tag_sharpness(const cv::Mat& gray, const std::array<cv::Point2f, 4>& c) {
  cv::Rect box = cv::boundingRect(std::vector<cv::Point2f>(c.begin(), c.end()));
  box &= cv::Rect(0, 0, gray.cols, gray.rows);
  if (box.width < 3 || box.height < 3) return 0;
  cv::Mat lap;
  cv::Laplacian(gray(box), lap, CV_32F);
  return cv::mean(lap.mul(lap))[0];
}

}  // namespace

std::vector<TagDetection> TagDetector::detect_image(const cv::Mat& view_in, TagView view,
                                                    const capture::ViewMap& map) {
  cv::Mat gray = to_gray8(view_in);
  const cv::Mat raw = gray;
  cv::Mat linear;  // for the corner refinement, made on the first detection
  if (!impl_->lut.empty()) {
    cv::LUT(gray, impl_->lut, impl_->linear);
    gray = impl_->linear;
  }
  image_u8_t im{gray.cols, gray.rows, int32_t(gray.step[0]), gray.data};
  zarray_t* found = apriltag_detector_detect(impl_->detector, &im);
  // The second pass sees the raw grey levels, as apriltag alone would.
  image_u8_t im_raw{raw.cols, raw.rows, int32_t(raw.step[0]), raw.data};
  zarray_t* found2 = impl_->second ? apriltag_detector_detect(impl_->second, &im_raw) : nullptr;
  std::vector<apriltag_detection_t*> dets;
  auto accept = [&](apriltag_detection_t* d) {
    return d->hamming <= options_.max_hamming && d->decision_margin >= options_.min_decision_margin;
  };
  for (int i = 0; i < zarray_size(found); ++i) {
    apriltag_detection_t* d = nullptr;
    zarray_get(found, i, &d);
    if (accept(d)) dets.push_back(d);
  }
  // The second pass adds the tags the first did not find: same id within half a side of a tag
  // already found is the same tag (the first pass's corners are kept: finer quads).
  const size_t first = dets.size();
  for (int i = 0; found2 && i < zarray_size(found2); ++i) {
    apriltag_detection_t* d = nullptr;
    zarray_get(found2, i, &d);
    if (!accept(d)) continue;
    bool seen = false;
    for (size_t j = 0; j < first && !seen; ++j) {
      const apriltag_detection_t* e = dets[j];
      const double side = std::hypot(e->p[0][0] - e->p[1][0], e->p[0][1] - e->p[1][1]);
      seen = e->id == d->id && std::hypot(e->c[0] - d->c[0], e->c[1] - d->c[1]) < 0.5 * side;
    }
    if (!seen) dets.push_back(d);
  }
  std::vector<TagDetection> out;
  GridRefineOptions gopt = options_.grid;  // the border test is the grid fit's occlusion check
  gopt.check_border = options_.check_occlusion;
  EdgeLens lens;
  if (!dets.empty() && (options_.refine_corners || options_.check_occlusion)) {
    linear = linearize(raw, options_.refine_gamma);
    if (has_lens_) {
      // View pixels → full frame → undistorted (same K), and back.
      lens.to_ideal = [&](const cv::Point2d& v) {
        const cv::Point2d f = map.to_full(v);
        const double xd = (f.x - intr_[2]) / intr_[0], yd = (f.y - intr_[3]) / intr_[1];
        double x = xd, y = yd;
        // Fixed-point inversion of the OpenCV model: converges for the mild lenses
        // calibrate accepts (|Δ| < 1e-9 after ~10 steps at the frame's corners).
        for (int it = 0; it < 30; ++it) {
          const double r2 = x * x + y * y;
          const double rad = 1 + r2 * (dist_[0] + r2 * (dist_[1] + r2 * dist_[4]));
          const double dx = 2 * dist_[2] * x * y + dist_[3] * (r2 + 2 * x * x);
          const double dy = dist_[2] * (r2 + 2 * y * y) + 2 * dist_[3] * x * y;
          const double nx = (xd - dx) / rad, ny = (yd - dy) / rad;
          const bool done = std::abs(nx - x) + std::abs(ny - y) < 1e-12;
          x = nx, y = ny;
          if (done) break;
        }
        return cv::Point2d(intr_[0] * x + intr_[2], intr_[1] * y + intr_[3]);
      };
      lens.to_image = [&](const cv::Point2d& i) {
        const double X[3] = {(i.x - intr_[2]) / intr_[0], (i.y - intr_[3]) / intr_[1], 1};
        double uv[2];
        project_pinhole(intr_, dist_, X, uv);
        return map.to_view({uv[0], uv[1]});
      };
    }
  }
  const EdgeLens* lp = has_lens_ ? &lens : nullptr;
  // First pass: every tag's corners from its edges, the grid fit with its own edge bias δ where
  // it has the interior boundaries to fit one (grid_refine.hpp, "Edge bias").
  struct Refined {
    std::array<cv::Point2f, 4> edge, c;  // after the border fit; final
    bool refined = false, grid_refined = false;
    GridRefineStats gst;
    double width = 0;  // widest side's step width
  };
  std::vector<Refined> rs(dets.size());
  std::vector<double> biases;
  for (size_t i = 0; i < dets.size(); ++i) {
    const apriltag_detection_t* det = dets[i];
    Refined& t = rs[i];
    // AprilTag 3.3 reports pixel-edge coordinates (the top-left pixel's centre is (0.5, 0.5));
    // ours put pixel centres at integers. Measured on area-sampled renders: exactly +½ px.
    for (int k = 0; k < 4; ++k) t.c[k] = {float(det->p[k][0] - 0.5), float(det->p[k][1] - 0.5)};
    const bool grid = options_.refine_grid && !det->family->reversed_border;
    if (!options_.refine_corners) continue;
    EdgeRefineStats est;
    t.refined = refine_tag_corners(linear, options_.refine, &t.c, &est, lp);
    for (double w : est.edge_width_px) t.width = std::max(t.width, w);
    t.edge = t.c;
    if (t.refined && grid)
      t.grid_refined =
          refine_tag_grid(linear, gopt, det->family->width_at_border, &t.c, &t.gst, lp);
    if (t.grid_refined && t.gst.edge_bias_fitted) biases.push_back(t.gst.edge_bias_px);
  }
  // Second pass: the other tags take the median δ of this view's tags that fitted one (the blur
  // and the response are the camera's, not the tag's); none fitted one: δ = 0.
  if (!biases.empty()) {
    std::nth_element(biases.begin(), biases.begin() + biases.size() / 2, biases.end());
    const double bias = biases[biases.size() / 2];
    for (size_t i = 0; i < dets.size(); ++i) {
      Refined& t = rs[i];
      if (!t.refined || (t.grid_refined && t.gst.edge_bias_fitted)) continue;
      if (t.grid_refined) {
        std::array<cv::Point2f, 4> c = t.edge;
        GridRefineStats g;
        if (refine_tag_grid(linear, gopt, dets[i]->family->width_at_border, &c, &g, lp, bias))
          t.c = c, t.gst = g;
      } else {
        shift_quad_sides(&t.c, -bias);
      }
    }
  }
  for (size_t i = 0; i < dets.size(); ++i) {
    apriltag_detection_t* det = dets[i];
    std::array<cv::Point2f, 4>& c = rs[i].c;
    const bool refined = rs[i].refined, grid_refined = rs[i].grid_refined;
    const GridRefineStats& gst = rs[i].gst;
    std::string occluded_why;
    if (options_.check_occlusion && !det->family->reversed_border) {
      RingCheckStats ring;
      char buf[96];
      if (grid_refined && gst.border_checked &&
          gst.border_offset_px > options_.grid.max_border_offset_px) {
        std::snprintf(buf, sizeof buf,
                      "black border on the side of corners %s is %.2f px off the rest",
                      gst.border_side.c_str(), gst.border_offset_px);
        occluded_why = buf;
      } else if (!white_ring_clear(linear, options_.ring, det->family->width_at_border, c, &ring,
                                   lp)) {
        occluded_why = ring.why;
      }
    }
    if (options_.subpix_half_window > 0) {
      double side = 0;
      for (int k = 0; k < 4; ++k) side += cv::norm(c[k] - c[(k + 1) % 4]) / 4;
      int half = std::min(options_.subpix_half_window, int(side / 10));
      if (half >= 1) {
        std::vector<cv::Point2f> v(c.begin(), c.end());
        cv::cornerSubPix(
            gray, v, cv::Size(half, half), cv::Size(-1, -1),
            cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.005));
        // Keep apriltag's corner when the refinement wandered (not a clean corner there).
        for (int k = 0; k < 4; ++k)
          if (cv::norm(v[k] - c[k]) < 1.5) c[k] = v[k];
      }
    }
    TagDetection t;
    t.view = view;
    t.id = det->id;
    t.hamming = det->hamming;
    t.decision_margin = det->decision_margin;
    t.sharpness = tag_sharpness(gray, c);
    t.refined = refined;
    t.grid_refined = grid_refined;
    t.edge_width_px = rs[i].width;
    t.occluded = !occluded_why.empty();
    t.occluded_why = occluded_why;
    for (int k = 0; k < 4; ++k) t.corners[k] = map.to_full({c[k].x, c[k].y});
    t.center = map.to_full({det->c[0] - 0.5, det->c[1] - 0.5});
    out.push_back(t);
  }
  apriltag_detections_destroy(found);
  if (found2) apriltag_detections_destroy(found2);
  std::sort(out.begin(), out.end(),
            [](const TagDetection& a, const TagDetection& b) { return a.id < b.id; });
  return out;
}

void TagDetector::set_lens(const cv::Matx33d& K, const cv::Vec<double, 5>& dist) {
  intr_[0] = K(0, 0), intr_[1] = K(1, 1), intr_[2] = K(0, 2), intr_[3] = K(1, 2);
  for (int i = 0; i < 5; ++i) dist_[i] = dist[i];
  has_lens_ = true;
}

void TagDetector::clear_lens() { has_lens_ = false; }

bool TagDetector::lens(cv::Matx33d* K, cv::Vec<double, 5>* dist) const {
  if (!has_lens_) return false;
  *K = cv::Matx33d(intr_[0], 0, intr_[2], 0, intr_[1], intr_[3], 0, 0, 1);
  for (int i = 0; i < 5; ++i) (*dist)[i] = dist_[i];
  return true;
}

std::vector<TagDetection> TagDetector::detect_views(const cv::Mat& gray,
                                                    const capture::MirrorSplit& split) {
  const capture::PixelRect& d = split.geometry().direct;
  cv::Mat direct = gray(cv::Rect(d.x, d.y, d.w, d.h)), mirror;
  split.mirror_view(gray, &mirror);
  std::vector<TagDetection> out =
      detect_image(direct, TagView::kDirect, split.map(capture::ViewKind::kDirect));
  std::vector<TagDetection> m =
      detect_image(mirror, TagView::kMirror, split.map(capture::ViewKind::kMirror));
  out.insert(out.end(), m.begin(), m.end());
  return out;
}

std::vector<TagDetection> TagDetector::detect_whole(const cv::Mat& gray) {
  capture::ViewMap identity{{0, 0, gray.cols, gray.rows}, false};
  return detect_image(gray, TagView::kWhole, identity);
}

}  // namespace mother::calib
