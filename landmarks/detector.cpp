// LandmarkDetector: dlib's HOG face detector and 68-point shape predictor (see detector.hpp).
// The only file that includes dlib: its headers are heavy and its exceptions stop here.
#include "landmarks/detector.hpp"

#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/image_processing/shape_predictor.h>
#include <dlib/opencv/cv_image.h>
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <opencv2/imgproc.hpp>

namespace mother::landmarks {

bool LandmarkOptions::check(std::string* why) const {
  auto bad = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (model_path.empty()) return bad("model path is empty");
  if (upsample < 0 || upsample > 3) return bad("upsample must be in 0..3");
  if (detect_width != 0 && (detect_width < 80 || detect_width > 16384))
    return bad("detect width must be 0 (never shrink) or 80..16384 px");
  if (!(threshold >= -1 && threshold <= 1)) return bad("threshold must be in -1..1");
  if (!(min_face >= 0 && min_face <= 10000)) return bad("minimum face size must be in 0..10000 px");
  if (redetect_every < 0 || redetect_every > 100000)
    return bad("redetect_every must be in 0..100000 frames");
  if (!(search_margin >= 0 && search_margin <= 4)) return bad("search margin must be in 0..4");
  if (!(max_step >= 0.05 && max_step <= 2)) return bad("max step must be in 0.05..2");
  return true;
}

struct LandmarkDetector::Impl {
  LandmarkOptions options;
  dlib::frontal_face_detector hog = dlib::get_frontal_face_detector();
  dlib::shape_predictor predictor;
  Counters counters;
  cv::Mat gray, small;  // scratch, reused between calls

  // The grey image both models read (a view when the input already is grey).
  Status to_gray(const cv::Mat& image, const cv::Mat** out) {
    if (image.empty()) return Status::Error(Status::kBadInput, "landmarks: empty image");
    if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3))
      return Status::Error(Status::kBadInput, "landmarks: image must be 8-bit BGR or grey");
    if (image.channels() == 1) {
      *out = &image;
    } else {
      cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
      *out = &gray;
    }
    return Status::Ok();
  }

  // HOG search in `roi` of the grey image; boxes in full-image px, best score first.
  std::vector<std::pair<cv::Rect2d, double>> hog_search(const cv::Mat& g, cv::Rect roi) {
    roi &= cv::Rect(0, 0, g.cols, g.rows);
    std::vector<std::pair<cv::Rect2d, double>> out;
    if (roi.width < 8 || roi.height < 8) return out;
    const cv::Mat view = g(roi);
    // One resize for both the shrink (detect_width, always relative to the full frame) and the
    // pyramid-up steps.
    double f = std::ldexp(1.0, options.upsample);
    if (options.detect_width > 0 && g.cols > options.detect_width)
      f *= double(options.detect_width) / g.cols;
    const cv::Mat* img = &view;
    if (std::abs(f - 1.0) > 1e-9) {
      cv::resize(view, small, cv::Size(), f, f, f < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
      img = &small;
    }
    std::vector<dlib::rect_detection> dets;
    hog(dlib::cv_image<unsigned char>(*img), dets, options.threshold);
    ++counters.hog_runs;
    for (const dlib::rect_detection& d : dets) {
      const dlib::rectangle& r = d.rect;
      // dlib rectangles are inclusive: width = right − left + 1 pixels.
      cv::Rect2d b(roi.x + r.left() / f, roi.y + r.top() / f, double(r.width()) / f,
                   double(r.height()) / f);
      if (b.width < options.min_face) continue;
      out.emplace_back(b, d.detection_confidence);
    }
    std::sort(out.begin(), out.end(),
              [](const auto& a, const auto& b) { return a.second > b.second; });
    return out;
  }

  // The shape predictor in `box` (full-image px).
  void predict(const cv::Mat& g, const cv::Rect2d& box, Shape* shape) {
    const dlib::rectangle r(std::lround(box.x), std::lround(box.y),
                            std::lround(box.x + box.width) - 1,
                            std::lround(box.y + box.height) - 1);
    const dlib::full_object_detection d = predictor(dlib::cv_image<unsigned char>(g), r);
    ++counters.predictor_runs;
    for (int i = 0; i < kNumPoints; ++i) {
      const dlib::point& p = d.part(unsigned(i));
      (*shape)[size_t(i)] = {double(p.x()), double(p.y())};
    }
  }

  // Centre and RMS spread of the points that move with the head, not the jaw: brows, nose and
  // eyes (iBUG 18–48). With all 68 the box would grow as the mouth opens.
  static void centroid_spread(const Shape& s, cv::Point2d* c, double* sigma) {
    constexpr int kFirst = 17, kLast = 47, kN = kLast - kFirst + 1;
    cv::Point2d m(0, 0);
    for (int i = kFirst; i <= kLast; ++i) m += s[size_t(i)];
    m *= 1.0 / kN;
    double ss = 0;
    for (int i = kFirst; i <= kLast; ++i) ss += (s[size_t(i)] - m).dot(s[size_t(i)] - m);
    *c = m;
    *sigma = std::sqrt(ss / kN);
  }

  // A face from a detection: landmarks in the box, and the box's place relative to them.
  void from_detection(const cv::Mat& g, const cv::Rect2d& box, double score, Face* face) {
    face->box = box;
    face->score = score;
    face->detected = true;
    face->frames_since_detection = 0;
    predict(g, box, &face->points);
    cv::Point2d c;
    double sigma = 0;
    centroid_spread(face->points, &c, &sigma);
    if (sigma <= 0) sigma = 1;
    const cv::Point2d bc(box.x + box.width / 2, box.y + box.height / 2);
    face->box_in_shape = {(bc.x - c.x) / sigma, (bc.y - c.y) / sigma, box.width / sigma,
                          box.height / sigma};
  }

  // The box the last detection would have given for these landmarks.
  static cv::Rect2d box_from_shape(const Face& f) {
    cv::Point2d c;
    double sigma = 0;
    centroid_spread(f.points, &c, &sigma);
    const cv::Vec4d& b = f.box_in_shape;
    const double w = b[2] * sigma, h = b[3] * sigma;
    return {c.x + b[0] * sigma - w / 2, c.y + b[1] * sigma - h / 2, w, h};
  }
};

LandmarkDetector::LandmarkDetector(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
LandmarkDetector::~LandmarkDetector() = default;

const LandmarkOptions& LandmarkDetector::options() const { return impl_->options; }
LandmarkDetector::Counters LandmarkDetector::counters() const { return impl_->counters; }

Status LandmarkDetector::open(const LandmarkOptions& options,
                              std::unique_ptr<LandmarkDetector>* out) {
  std::string why;
  if (!options.check(&why)) return Status::Error(EINVAL, "landmark options: " + why);
  const std::string& path = options.model_path;
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    return Status::Errno(errno, path +
                                    " (dlib 68-point shape predictor; Debian: apt-get "
                                    "install libdlib-data)");
  if (S_ISDIR(st.st_mode))
    return Status::Error(Status::kBadInput, path + ": is a directory, not a shape predictor");
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::Errno(errno ? errno : EACCES, path + ": cannot open the shape predictor");
  // The predictor first: a wrong file fails before the HOG detector is built (~0.2 s).
  dlib::shape_predictor predictor;
  try {
    dlib::deserialize(predictor, in);
  } catch (const std::bad_alloc&) {
    return Status::Error(Status::kBadInput,
                         path + ": not a dlib shape predictor (its sizes are implausible)");
  } catch (const std::exception& e) {
    std::string what = e.what();
    while (!what.empty() && (what.back() == '\n' || what.back() == ' ')) what.pop_back();
    return Status::Error(Status::kBadInput, path + ": not a dlib shape predictor (" + what + ")");
  }
  if (predictor.num_parts() != unsigned(kNumPoints))
    return Status::Error(Status::kBadInput, path + ": a shape predictor of " +
                                                std::to_string(predictor.num_parts()) +
                                                " points, expected the 68 of iBUG 300-W");
  auto impl = std::make_unique<Impl>();
  impl->options = options;
  impl->predictor = std::move(predictor);
  out->reset(new LandmarkDetector(std::move(impl)));
  return Status::Ok();
}

Status LandmarkDetector::detect(const cv::Mat& image, std::vector<Face>* faces) {
  faces->clear();
  const cv::Mat* g = nullptr;
  Status s = impl_->to_gray(image, &g);
  if (!s.ok()) return s;
  try {
    for (const auto& [box, score] : impl_->hog_search(*g, cv::Rect(0, 0, g->cols, g->rows))) {
      Face f;
      impl_->from_detection(*g, box, score, &f);
      faces->push_back(f);
    }
  } catch (const std::exception& e) {
    return Status::Error(Status::kBadInput, std::string("landmarks: dlib failed: ") + e.what());
  }
  return Status::Ok();
}

Status LandmarkDetector::fit_in_box(const cv::Mat& image, const cv::Rect2d& box, Face* face) {
  const cv::Mat* g = nullptr;
  Status s = impl_->to_gray(image, &g);
  if (!s.ok()) return s;
  if (!(box.width > 0 && box.height > 0))
    return Status::Error(Status::kBadInput, "landmarks: empty face box");
  try {
    impl_->from_detection(*g, box, 0.0, face);
  } catch (const std::exception& e) {
    return Status::Error(Status::kBadInput, std::string("landmarks: dlib failed: ") + e.what());
  }
  face->detected = false;
  return Status::Ok();
}

Status LandmarkDetector::track(const cv::Mat& image, const Face* previous, Face* face,
                               bool* found) {
  *found = false;
  const cv::Mat* g = nullptr;
  Status s = impl_->to_gray(image, &g);
  if (!s.ok()) return s;
  Impl& m = *impl_;
  const LandmarkOptions& o = m.options;
  const cv::Rect frame(0, 0, g->cols, g->rows);
  try {
    // Whole-frame detection: the start, a loss, or a failed local re-detection.
    auto detect_whole = [&](Face* out) {
      auto dets = m.hog_search(*g, frame);
      if (dets.empty()) return false;
      m.from_detection(*g, dets[0].first, dets[0].second, out);
      return true;
    };
    if (!previous) {
      Face f;
      if (!detect_whole(&f)) return Status::Ok();
      *face = f;
      *found = true;
      return Status::Ok();
    }
    const Face prev = *previous;  // `previous` may alias `face`
    const cv::Rect2d box = Impl::box_from_shape(prev);
    Face f;
    bool ok = false;
    if (o.redetect_every > 0 && prev.frames_since_detection + 1 >= o.redetect_every) {
      // Periodic check around the previous box; the detection nearest to it wins.
      const double mx = o.search_margin * box.width, my = o.search_margin * box.height;
      cv::Rect roi(int(std::floor(box.x - mx)), int(std::floor(box.y - my)),
                   int(std::ceil(box.width + 2 * mx)), int(std::ceil(box.height + 2 * my)));
      auto dets = m.hog_search(*g, o.search_near_previous ? roi : frame);
      if (!dets.empty()) {
        const cv::Point2d pc(box.x + box.width / 2, box.y + box.height / 2);
        auto near = std::min_element(dets.begin(), dets.end(), [&](const auto& a, const auto& b) {
          auto d = [&](const cv::Rect2d& r) {
            return cv::norm(cv::Point2d(r.x + r.width / 2, r.y + r.height / 2) - pc);
          };
          return d(a.first) < d(b.first);
        });
        m.from_detection(*g, near->first, near->second, &f);
        ok = true;
      } else if (o.search_near_previous) {
        ok = detect_whole(&f);
      }
    } else {
      f = prev;
      f.box = box;
      f.detected = false;
      f.frames_since_detection = prev.frames_since_detection + 1;
      m.predict(*g, box, &f.points);
      // Plausibility: the landmarks may not jump or change size much in one frame, and the
      // face's centre must stay inside the image.
      cv::Point2d c0, c1;
      double s0 = 0, s1 = 0;
      Impl::centroid_spread(prev.points, &c0, &s0);
      Impl::centroid_spread(f.points, &c1, &s1);
      const double size = std::max(s0, 1e-6);
      ok = cv::norm(c1 - c0) <= o.max_step * size * 2 && std::abs(s1 / size - 1) <= o.max_step &&
           frame.contains(cv::Point(int(c1.x), int(c1.y)));
      if (!ok) ok = detect_whole(&f);
    }
    if (!ok) {
      ++m.counters.losses;
      return Status::Ok();
    }
    *face = f;
    *found = true;
  } catch (const std::exception& e) {
    return Status::Error(Status::kBadInput, std::string("landmarks: dlib failed: ") + e.what());
  }
  return Status::Ok();
}

}  // namespace mother::landmarks
