// `mother tags IMAGE_OR_RECORDING [--frame N] [--whole] [--json] [--draw OUT.png]`: the AprilTags
// (tag36h11) of one picture — direct view and flipped mirror view, corners in full-frame pixels
// (calib/detect.hpp) — or, with --whole, of the unsplit image (a phone photo of a printed target).
// Exit 2 when the input cannot be read; finding no tags is not an error (it prints none).
// Defaults (--help shows them; calib/detect.hpp explains them): quads searched at full
// resolution and again at apriltag's decimation 2 on the plain grey levels (--gamma 1), decodes
// accepted as apriltag accepts them (--hamming 2, --min-margin 0) — every tag apriltag's own
// defaults find is found — and corners refined in linear light (--refine-gamma 0: sRGB).
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "apps/command.hpp"
#include "apps/detector_flags.hpp"
#include "calib/detect.hpp"
#include "calib/frames.hpp"

namespace mother::apps {
namespace {

using namespace mother::calib;

struct TagsCmd {
  std::string input;
  int frame = 0;
  bool whole = false;
  bool json = false;
  std::string draw;
  std::string split;  // x,y,w,h:x,y,w,h
  DetectorOptions detector;
  CornerRefinementFlags refinement;  // --no-refine, --no-occlusion-check, --no-grid
};

int run_tags(const TagsCmd& o) {
  const char* cmd = "tags";
  std::string why;
  DetectorOptions dopt = o.refinement.apply(o.detector);
  if (!dopt.check(&why)) return fail(2, cmd, why);
  cv::Mat gray;
  base::Status s = load_gray(o.input, o.frame, &gray);
  if (!s.ok()) return fail(2, cmd, s.message);
  capture::SplitGeometry g = capture::SplitGeometry::halves(gray.cols, gray.rows);
  if (!o.split.empty()) {
    int v[8];
    if (std::sscanf(o.split.c_str(), "%d,%d,%d,%d:%d,%d,%d,%d", &v[0], &v[1], &v[2], &v[3], &v[4],
                    &v[5], &v[6], &v[7]) != 8)
      return fail(2, cmd, "--split must be x,y,w,h:x,y,w,h");
    g.direct = {v[0], v[1], v[2], v[3]};
    g.mirror = {v[4], v[5], v[6], v[7]};
    if (!g.check(gray.cols, gray.rows, &why)) return fail(2, cmd, why);
  }
  TagDetector det(dopt);
  std::vector<TagDetection> tags =
      o.whole ? det.detect_whole(gray) : det.detect_views(gray, capture::MirrorSplit(g));

  if (o.json) {
    nlohmann::json j = {{"input", o.input},
                        {"frame", o.frame},
                        {"width", gray.cols},
                        {"height", gray.rows},
                        {"whole", o.whole}};
    nlohmann::json arr = nlohmann::json::array();
    for (const TagDetection& t : tags) {
      nlohmann::json c = nlohmann::json::array();
      for (const cv::Point2d& p : t.corners) c.push_back({p.x, p.y});
      arr.push_back({{"view", tag_view_name(t.view)},
                     {"id", t.id},
                     {"corners", c},
                     {"center", {t.center.x, t.center.y}},
                     {"decision_margin", t.decision_margin},
                     {"hamming", t.hamming},
                     {"refined", t.refined},
                     {"grid_refined", t.grid_refined},
                     {"occluded", t.occluded}});
      if (t.occluded) arr.back()["occluded_why"] = t.occluded_why;
    }
    j["tags"] = arr;
    std::cout << j.dump(2) << "\n";
  } else {
    int n[3] = {0, 0, 0};
    for (const TagDetection& t : tags) n[int(t.view)]++;
    std::cout << o.input << " frame " << o.frame << " (" << gray.cols << "x" << gray.rows << "): ";
    if (o.whole)
      std::cout << n[2] << " tags\n";
    else
      std::cout << n[0] << " tags in the direct view, " << n[1] << " in the mirror view\n";
    std::cout << std::fixed << std::setprecision(2);
    for (const TagDetection& t : tags) {
      std::cout << "  " << std::left << std::setw(7) << tag_view_name(t.view) << std::right
                << " id " << std::setw(3) << t.id << "  margin " << std::setw(6)
                << t.decision_margin << "  corners";
      for (const cv::Point2d& p : t.corners) std::cout << " (" << p.x << ", " << p.y << ")";
      if (t.occluded) std::cout << "  PARTLY HIDDEN: " << t.occluded_why;
      std::cout << "\n";
    }
  }
  if (!o.draw.empty()) {
    cv::Mat img;
    cv::cvtColor(gray, img, cv::COLOR_GRAY2BGR);
    if (!o.whole) {
      cv::rectangle(img, cv::Rect(g.direct.x, g.direct.y, g.direct.w, g.direct.h), {200, 120, 40});
      cv::rectangle(img, cv::Rect(g.mirror.x, g.mirror.y, g.mirror.w, g.mirror.h), {40, 140, 230});
    }
    for (const TagDetection& t : tags) {
      const cv::Scalar col = t.occluded                   ? cv::Scalar(200, 40, 200)  // magenta
                             : t.view == TagView::kMirror ? cv::Scalar(40, 140, 230)
                                                          : cv::Scalar(40, 200, 40);
      for (int k = 0; k < 4; ++k)
        cv::line(img, t.corners[k], t.corners[(k + 1) % 4], col, 1, cv::LINE_AA);
      cv::circle(img, t.corners[0], 3, {0, 0, 255}, 1, cv::LINE_AA);  // corner 0 (bottom-left)
      cv::putText(img, std::to_string(t.id), t.center + cv::Point2d(-6, 4),
                  cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 255}, 1, cv::LINE_AA);
    }
    try {
      if (!cv::imwrite(o.draw, img)) return fail(1, cmd, o.draw + ": cannot write");
    } catch (const cv::Exception& e) {
      return fail(2, cmd, o.draw + ": " + e.what());
    }
  }
  return 0;
}

void setup(CLI::App& root, Runner* run) {
  auto* cmd = root.add_subcommand("tags", "Detect the AprilTags of an image or a recording frame");
  auto o = std::make_shared<TagsCmd>();
  cmd->add_option("input", o->input, "Image (PNG, JPEG, ...) or recording (.mkv)")->required();
  cmd->add_option("--frame", o->frame, "Frame of a recording (0-based)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--whole", o->whole, "Detect on the unsplit image (photos of printed tags)");
  cmd->add_flag("--json", o->json, "Machine-readable output");
  cmd->add_option("--draw", o->draw, "Write an overlay picture (PNG)");
  cmd->add_option("--split", o->split, "Views as x,y,w,h:x,y,w,h (direct:mirror); default halves");
  // The detector's defaults (calib/detect.hpp), shown by --help: apriltag's own quad search at
  // full resolution plus a second one at its default decimation 2 (together they find every
  // tag apriltag's defaults find), on the plain grey levels (γ 1), corners then refined in
  // linear light.
  cmd->add_option("--decimate", o->detector.quad_decimate,
                  "AprilTag quad_decimate of the first quad search (1..4)")
      ->capture_default_str();
  cmd->add_option("--second-decimate", o->detector.second_pass_decimate,
                  "quad_decimate of the second quad search, whose extra tags are added "
                  "(0 = off, else 1..4)")
      ->capture_default_str();
  cmd->add_option("--hamming", o->detector.max_hamming, "Accepted bit errors (0..2)")
      ->capture_default_str();
  cmd->add_option("--min-margin", o->detector.min_decision_margin,
                  "Minimum decision margin (0..255; apriltag applies none)")
      ->capture_default_str();
  add_corner_refinement_flags(cmd, &o->refinement,
                              "Do not flag partly hidden tags (for comparison)");
  cmd->add_option("--gamma", o->detector.linearize_gamma,
                  "Map grey levels v -> 255 (v/255)^gamma before the first quad search and "
                  "decoding (1 = off; above 1 loses small and shadowed tags on photos)")
      ->capture_default_str();
  cmd->add_option("--refine-gamma", o->detector.refine_gamma,
                  "Response curve undone for the corner refinement: 0 = sRGB, else a power law")
      ->capture_default_str();
  *run = [o] { return run_tags(*o); };
}
MOTHER_COMMAND(38, setup);

}  // namespace
}  // namespace mother::apps
