// Differential test of tag detection: apriltag 3.3 on its own, with its defaults (tag36h11,
// apriltag_detector_create(): quad_decimate 2, sigma 0, refine_edges 1, decode_sharpening 0.25,
// up to 2 corrected bits), against our TagDetector with its defaults, on the same pixels:
//   (a) frames of the committed fixture recording (renders; both views, the mirror view flipped),
//   (b) photo-like pictures made here (tag_scene_util.hpp): many tags of 12–60 px on cluttered
//       tables with decoys, perspective, blur, uneven light, noise, JPEG — in two condition sets,
//       A (mild) and B (held out: harder blur, shadows, noise, JPEG; smaller tags),
//   (c) the real photos in /work/shared/realdata/apriltag_photos (skipped when absent).
// On every picture ours finds at least the library's tags (ids ⊇) and, where the truth is known,
// no id that is not there. The tables printed also compare the detector's former defaults
// (decode on grey levels mapped with γ 1.5, hamming ≤ 1, margin ≥ 25, one pass) and γ 1.5 alone:
// the measurement behind the defaults (docs/notes/calib.md).
#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>

#include "calib/detect.hpp"
#include "calib/layout.hpp"
#include "capture/decode.hpp"
#include "capture/source.hpp"
#include "tests/calib/tag_scene_util.hpp"

namespace mother::calib {
namespace {

// apriltag with its own defaults, straight through the C API.
class LibDetector {
 public:
  LibDetector() : family_(tag36h11_create()), td_(apriltag_detector_create()) {
    apriltag_detector_add_family(td_, family_);
  }
  ~LibDetector() {
    apriltag_detector_destroy(td_);
    tag36h11_destroy(family_);
  }
  LibDetector(const LibDetector&) = delete;
  LibDetector& operator=(const LibDetector&) = delete;
  std::vector<int> ids(const cv::Mat& gray8) {
    cv::Mat g = gray8.isContinuous() ? gray8 : gray8.clone();
    image_u8_t im{g.cols, g.rows, int32_t(g.step[0]), g.data};
    zarray_t* found = apriltag_detector_detect(td_, &im);
    std::vector<int> out;
    for (int i = 0; i < zarray_size(found); ++i) {
      apriltag_detection_t* d = nullptr;
      zarray_get(found, i, &d);
      out.push_back(d->id);
    }
    apriltag_detections_destroy(found);
    std::sort(out.begin(), out.end());
    return out;
  }

 private:
  apriltag_family_t* family_;
  apriltag_detector_t* td_;
};

std::vector<int> ids_of(const std::vector<TagDetection>& tags, TagView v) {
  std::vector<int> out;
  for (const TagDetection& t : tags)
    if (t.view == v) out.push_back(t.id);
  std::sort(out.begin(), out.end());
  return out;
}

// a ⊇ b as multisets (both sorted).
bool includes(const std::vector<int>& a, const std::vector<int>& b) {
  return std::includes(a.begin(), a.end(), b.begin(), b.end());
}
std::vector<int> minus(const std::vector<int>& a, const std::vector<int>& b) {
  std::vector<int> out;
  std::set_difference(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(out));
  return out;
}
std::vector<int> intersect(const std::vector<int>& a, const std::vector<int>& b) {
  std::vector<int> out;
  std::set_intersection(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(out));
  return out;
}
std::string list(const std::vector<int>& v) {
  std::string s;
  for (int i : v) s += (s.empty() ? "" : " ") + std::to_string(i);
  return s.empty() ? "-" : s;
}

// The detector's defaults before the differential measurement (for the printed comparison).
DetectorOptions former_defaults() {
  DetectorOptions o;
  o.linearize_gamma = 1.5;
  o.max_hamming = 1;
  o.min_decision_margin = 25;
  o.second_pass_decimate = 0;
  return o;
}
DetectorOptions gamma_15() {
  DetectorOptions o;
  o.linearize_gamma = 1.5;
  return o;
}

const std::string kFix = std::string(MOTHER_SOURCE_DIR) + "/fixtures/";

TEST(TagDifferential, FixtureFramesBothViews) {
  if (!std::filesystem::exists(kFix + "calib.mkv")) GTEST_SKIP() << "fixtures/calib.mkv absent";
  TargetLayout layout;
  ASSERT_TRUE(TargetLayout::load(kFix + "target.yaml", &layout).ok());
  std::vector<int> layout_ids;
  for (const TagGeometry& g : layout.tags) layout_ids.push_back(g.id);
  std::sort(layout_ids.begin(), layout_ids.end());
  LibDetector lib;
  TagDetector ours, former(former_defaults());
  int n_lib = 0, n_ours = 0, n_former = 0, frames = 0;
  std::unique_ptr<capture::FrameSource> src;
  ASSERT_TRUE(capture::open_source("file:" + kFix + "calib.mkv", {}, &src).ok());
  ASSERT_TRUE(src->start().ok());
  capture::Frame frame;
  capture::Decoder dec;
  for (int fi = 0; src->next(&frame, 1000).ok(); ++fi) {
    cv::Mat gray;
    if (fi % 6 != 0 || !dec.to_gray(frame, &gray).ok()) continue;  // 20 poses over the session
    ++frames;
    const capture::MirrorSplit split(capture::SplitGeometry::halves(gray.cols, gray.rows));
    const capture::PixelRect& d = split.geometry().direct;
    cv::Mat mirror;
    split.mirror_view(gray, &mirror);
    const std::vector<int> lib_ids[2] = {lib.ids(gray(cv::Rect(d.x, d.y, d.w, d.h)).clone()),
                                         lib.ids(mirror)};
    const auto got = ours.detect_views(gray, split), old = former.detect_views(gray, split);
    for (int v = 0; v < 2; ++v) {
      const std::vector<int> o = ids_of(got, TagView(v)), f = ids_of(old, TagView(v));
      n_lib += int(lib_ids[v].size()), n_ours += int(o.size()), n_former += int(f.size());
      EXPECT_TRUE(includes(o, lib_ids[v])) << "frame " << fi << " view " << v << ": library "
                                           << list(lib_ids[v]) << ", ours " << list(o);
      EXPECT_TRUE(minus(o, layout_ids).empty())
          << "frame " << fi << " view " << v
          << ": not on the target: " << list(minus(o, layout_ids));
    }
  }
  std::printf("fixture, %d frames, both views: library %d tags, ours %d, former defaults %d\n",
              frames, n_lib, n_ours, n_former);
  EXPECT_GE(frames, 15);
  EXPECT_GE(n_ours, n_lib);
}

// Condition sets for the photo-like pictures: A mild (bright, little blur), and two held out
// from it — B harder in every respect (blur to σ 2, shadows, noise, JPEG q 50–70, smaller tags,
// steeper tilt), C underexposed (dark tags, strong gradient, shadow).
std::vector<synth::PhotoConditions> condition_set(char set) {
  std::vector<synth::PhotoConditions> out;
  for (int i = 0; i < 6; ++i) {
    synth::PhotoConditions c;
    if (set == 'C') {
      c.exposure = 0.18 + 0.04 * i;
      c.blur_px = 0.8;
      c.gradient = 0.7;
      c.noise = 2;
      c.jpeg_quality = 80;
      c.shadow = 0.5;
    } else if (set == 'A') {
      c.blur_px = 0.5 + 0.1 * i;  // 0.5..1.0
      c.gradient = 0.3 + 0.1 * i;
      c.noise = 1.5;
      c.jpeg_quality = 90 - 2 * i;
      c.min_side_px = 16;
      c.max_tilt_deg = 40;
    } else {
      c.blur_px = 1.2 + 0.16 * i;  // 1.2..2.0
      c.gradient = 0.6;
      c.shadow = 0.25 + 0.05 * i;
      c.noise = 3 + 0.5 * i;
      c.jpeg_quality = 50 + 4 * i;
      c.min_side_px = 12;
      c.max_side_px = 45;
      c.max_tilt_deg = 60;
      c.tags = 30;
    }
    out.push_back(c);
  }
  return out;
}

struct Tally {
  int truth = 0, lib = 0, lib_false = 0, ours = 0, ours_false = 0, former = 0, former_false = 0,
      g15 = 0, g15_false = 0;
};

void photo_set(char set, unsigned seed0) {
  LibDetector lib;
  TagDetector ours, former(former_defaults()), g15(gamma_15());
  Tally t;
  int img = 0;
  for (const synth::PhotoConditions& c : condition_set(set)) {
    const synth::PhotoScene s = synth::render_photo(c, seed0 + img++);
    const std::vector<int> l = lib.ids(s.image);
    const std::vector<int> o = ids_of(ours.detect_whole(s.image), TagView::kWhole);
    const std::vector<int> f = ids_of(former.detect_whole(s.image), TagView::kWhole);
    const std::vector<int> g = ids_of(g15.detect_whole(s.image), TagView::kWhole);
    const std::vector<int> lt = intersect(l, s.ids);
    t.truth += int(s.ids.size());
    t.lib += int(lt.size()), t.lib_false += int(l.size() - lt.size());
    t.ours += int(intersect(o, s.ids).size()), t.ours_false += int(minus(o, s.ids).size());
    t.former += int(intersect(f, s.ids).size()), t.former_false += int(minus(f, s.ids).size());
    t.g15 += int(intersect(g, s.ids).size()), t.g15_false += int(minus(g, s.ids).size());
    std::printf(
        "  set %c #%d (blur %.2f, noise %.1f, q %d, shadow %.2f): %zu tags; library %zu, "
        "ours %zu, former %zu, gamma 1.5 %zu\n",
        set, img, c.blur_px, c.noise, c.jpeg_quality, c.shadow, s.ids.size(), lt.size(), o.size(),
        f.size(), g.size());
    EXPECT_TRUE(includes(o, lt)) << "set " << set << " #" << img << ": missed "
                                 << list(minus(lt, o));
    EXPECT_TRUE(minus(o, s.ids).empty())
        << "set " << set << " #" << img << ": false ids " << list(minus(o, s.ids));
    if (l.size() > lt.size())
      std::printf("    (library false ids: %s)\n", list(minus(l, s.ids)).c_str());
  }
  std::printf(
      "set %c: %d tags; found (false): library %d (%d), ours %d (%d), former defaults %d (%d), "
      "ours at gamma 1.5 %d (%d)\n",
      set, t.truth, t.lib, t.lib_false, t.ours, t.ours_false, t.former, t.former_false, t.g15,
      t.g15_false);
  EXPECT_GE(t.ours, t.lib);
}

TEST(TagDifferential, PhotoLikeSetA) { photo_set('A', 100); }
TEST(TagDifferential, PhotoLikeSetBHeldOut) { photo_set('B', 200); }
TEST(TagDifferential, PhotoLikeSetCHeldOut) { photo_set('C', 300); }

TEST(TagDifferential, RealPhotos) {
  const std::string dir = "/work/shared/realdata/apriltag_photos";
  if (!std::filesystem::is_directory(dir)) GTEST_SKIP() << dir << " absent";
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".png" || e.path().extension() == ".jpg")
      files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  LibDetector lib;
  TagDetector ours, former(former_defaults()), g15(gamma_15());
  int n_lib = 0, n_ours = 0, n_former = 0, n_g15 = 0;
  std::printf("  %-32s library  former  gamma1.5  ours\n", "photo");
  for (const std::string& f : files) {
    const cv::Mat gray = cv::imread(f, cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(gray.empty()) << f;
    const std::vector<int> l = lib.ids(gray);
    const std::vector<int> o = ids_of(ours.detect_whole(gray), TagView::kWhole);
    const std::vector<int> p = ids_of(former.detect_whole(gray), TagView::kWhole);
    const std::vector<int> g = ids_of(g15.detect_whole(gray), TagView::kWhole);
    n_lib += int(l.size()), n_ours += int(o.size()), n_former += int(p.size()),
        n_g15 += int(g.size());
    std::printf("  %-32s %7zu %7zu %9zu %5zu%s\n", std::filesystem::path(f).filename().c_str(),
                l.size(), p.size(), g.size(), o.size(),
                minus(o, l).empty() ? "" : ("  (+ " + list(minus(o, l)) + ")").c_str());
    EXPECT_TRUE(includes(o, l)) << f << ": library " << list(l) << ", ours " << list(o);
  }
  std::printf("real photos (%zu): library %d tags, former defaults %d, gamma 1.5 %d, ours %d\n",
              files.size(), n_lib, n_former, n_g15, n_ours);
}

}  // namespace
}  // namespace mother::calib
