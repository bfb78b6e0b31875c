// `mother calibrate REC.mkv [REC2.mkv …] --layout LAYOUT.yaml --out rig.yaml [--report calib.json]
// [--intrinsics FILE] [--plot calib.png] [--truth TRUTH.json]`: mirror-rig calibration from the
// AprilTags of the bite-plane target (calib/calibrate.hpp). Progress goes to stderr; the summary
// (and, with --truth, the figures against a simulator truth, ours beside the baseline) to stdout.
// Two passes: the first calibration's lens lets the second re-measure every corner from edges
// straightened in the undistorted image (--single-pass: one).
// A grid session (`--intrinsics-only` on a recording of `mother target --grid`, held close and
// tilted widely) calibrates the lens alone: pass its file to the rig calibration with
// --intrinsics (e.g. a lens calibrated once, a rig re-calibrated whenever the mirror moves).
// Bad input (no tags, one view empty, one pose only, unknown ids, unreadable files): exit 2.
#include <algorithm>
#include <chrono>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <thread>

#include "apps/command.hpp"
#include "apps/detector_flags.hpp"
#include "apps/out_path.hpp"
#include "calib/calibrate.hpp"
#include "calib/eval_corners.hpp"
#include "calib/frames.hpp"
#include "calib/layout.hpp"
#include "calib/report.hpp"

namespace mother::apps {
namespace {

using namespace mother::calib;

struct CalibrateCmd {
  std::vector<std::string> recordings;
  std::string layout, out, report, intrinsics, plot, truth, split;
  bool quiet = false;
  bool baseline = false;  // --baseline: cv::stereoCalibrate beside ours (≈ the rest's time again)
  int threads = 0;        // --threads: frames detected at once (0 = every core)
  bool no_edge_bias = false;         // --no-edge-bias: CalibOptions::fit_edge_bias off
  CornerRefinementFlags refinement;  // --no-refine, --no-occlusion-check, --no-grid
  bool single_pass = false;          // no second detection pass with the first pass's lens
  bool fix_tangential = false;
  double truth_corners_sigma = -1;  // ≥ 0: calibrate on the truth's corners plus this noise
  int truth_corners_seed = 1;       // ... drawn from this seed
  std::string truth_corners_views = "both";  // ... in these views: direct, mirror, both
  DetectorOptions detector;
  CalibOptions calib;
};

// "x,y,w,h:x,y,w,h" (direct:mirror), full-frame pixels.
bool parse_split(const std::string& s, capture::SplitGeometry* g) {
  int v[8];
  char c[7];
  std::istringstream in(s);
  in >> v[0] >> c[0] >> v[1] >> c[1] >> v[2] >> c[2] >> v[3] >> c[3] >> v[4] >> c[4] >> v[5] >>
      c[5] >> v[6] >> c[6] >> v[7];
  if (!in || c[3] != ':') return false;
  g->direct = {v[0], v[1], v[2], v[3]};
  g->mirror = {v[4], v[5], v[6], v[7]};
  return true;
}

int run_calibrate(const CalibrateCmd& o) {
  const char* cmd = "calibrate";
  if (const ::mother::base::Status out_ok = ::mother::apps::check_out_paths(
          {{"--out", o.out}, {"--report", o.report}, {"--plot", o.plot}});
      !out_ok.ok())
    return ::mother::apps::fail(out_ok.exit_code(), cmd, out_ok.message);
  auto say = [&](const std::string& m) {
    if (!o.quiet) std::cerr << "calibrate: " << m << "\n";
  };
  std::string why;
  DetectorOptions dopt = o.refinement.apply(o.detector);
  dopt.grid.fit_edge_bias = !o.no_edge_bias;
  if (!dopt.check(&why)) return fail(2, cmd, "detector options: " + why);
  CalibOptions copt = o.calib;
  copt.baseline = o.baseline;
  if (o.fix_tangential) copt.estimate_tangential = false;
  copt.fit_edge_bias = !o.no_edge_bias;
  if (!copt.check(&why)) return fail(2, cmd, why);
  TargetLayout layout;
  base::Status s = TargetLayout::load(o.layout, &layout);
  if (!s.ok()) return fail(2, cmd, s.message);
  Rig fixed;
  if (!o.intrinsics.empty()) {
    s = Rig::load(o.intrinsics, &fixed, /*allow_intrinsics_only=*/true);
    if (!s.ok()) return fail(2, cmd, s.message);
  }
  capture::SplitGeometry split_arg;
  if (!o.split.empty() && !parse_split(o.split, &split_arg))
    return fail(2, cmd, "--split must be x,y,w,h:x,y,w,h (direct:mirror), got '" + o.split + "'");

  TagDetector detector(dopt);
  std::vector<FrameTags> frames;
  cv::Size size;
  const int threads =
      o.threads > 0 ? o.threads : int(std::max(1u, std::thread::hardware_concurrency()));
  std::vector<std::pair<std::string, double>> time_s;  // where the time goes, stage by stage
  using Clock = std::chrono::steady_clock;
  auto seconds_since = [](Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
  };
  auto detect_all = [&]() -> base::Status {
    frames.clear();
    for (const std::string& rec : o.recordings) {
      cv::Size this_size;
      int skipped = 0;
      base::Status st =
          detect_recording(rec, &detector, o.split.empty() ? nullptr : &split_arg,
                           int(frames.size()), &frames, &this_size, say, &skipped, threads);
      if (!st.ok()) return st;
      if (size.area() && this_size != size)
        return base::Status::Error(base::Status::kBadInput,
                                   rec + ": frame size differs from the first recording's");
      size = this_size;
      size_t tags = 0;
      for (const FrameTags& f : frames) tags += f.source == rec ? f.tags.size() : 0;
      say(rec + ": " + std::to_string(tags) + " tag detections" +
          (skipped ? ", " + std::to_string(skipped) + " undecodable frames skipped" : ""));
    }
    if (o.truth_corners_sigma >= 0) {
      if (o.truth.empty())
        return base::Status::Error(base::Status::kBadInput, "--truth-corners needs --truth");
      const int views = o.truth_corners_views == "direct"   ? 1
                        : o.truth_corners_views == "mirror" ? 2
                                                            : 3;
      base::Status st = replace_corners_with_truth(o.truth, layout, o.truth_corners_sigma,
                                                   o.truth_corners_seed, &frames, views);
      if (!st.ok()) return st;
      say("corners replaced by the truth's, noise sigma " + std::to_string(o.truth_corners_sigma) +
          " px");
    }
    return base::Status::Ok();
  };
  // Known intrinsics: the refinement fits edges in undistorted coordinates from the start.
  if (!o.intrinsics.empty()) detector.set_lens(fixed.K, fixed.dist);
  Clock::time_point t = Clock::now();
  s = detect_all();
  if (!s.ok()) return fail(2, cmd, s.message);
  const capture::SplitGeometry split =
      o.split.empty() ? capture::SplitGeometry::halves(size.width, size.height) : split_arg;
  if (!o.intrinsics.empty() && fixed.image_size != size)
    return fail(2, cmd,
                o.intrinsics + ": intrinsics are for " + std::to_string(fixed.image_size.width) +
                    "x" + std::to_string(fixed.image_size.height) + " frames, the recordings are " +
                    std::to_string(size.width) + "x" + std::to_string(size.height));

  CalibResult res;
  const bool two_pass = o.intrinsics.empty() && dopt.refine_corners && !o.single_pass;
  if (two_pass) {
    // Pass 1 gives the lens; pass 2 re-measures every corner with edges straightened by it
    // (corner_refine.hpp) and calibrates again. The baseline runs on pass 2's detections.
    CalibOptions first = copt;
    first.baseline = false;
    first.precision = false;
    time_s.emplace_back("detect_pass1", seconds_since(t));
    say("pass 1 of 2: corners from edges straight in the image");
    t = Clock::now();
    s = calibrate(frames, layout, size, split, first, &res, nullptr, say);
    if (!s.ok()) return fail(s.exit_code(), cmd, s.message);
    time_s.emplace_back("solve_pass1", seconds_since(t));
    say("pass 2 of 2: corners from edges straight in the undistorted image");
    detector.set_lens(res.rig.K, res.rig.dist);
    t = Clock::now();
    s = detect_all();
    if (!s.ok()) return fail(2, cmd, s.message);
    time_s.emplace_back("detect_pass2", seconds_since(t));
    res = CalibResult{};
  } else {
    time_s.emplace_back("detect", seconds_since(t));
  }
  s = calibrate(frames, layout, size, split, copt, &res, o.intrinsics.empty() ? nullptr : &fixed,
                say);
  if (!s.ok()) return fail(s.exit_code(), cmd, s.message);
  res.time_s.insert(res.time_s.begin(), time_s.begin(), time_s.end());
  s = res.rig.save(o.out);
  if (!s.ok()) return fail(1, cmd, s.message);

  TruthFigures ours, base;
  CornerErrors corner_err;
  bool have_truth = false;
  if (!o.truth.empty()) {
    s = compare_with_truth(o.truth, res, layout, &ours, &base);
    if (!s.ok()) return fail(2, cmd, s.message);
    s = corner_errors_vs_truth(o.truth, frames, layout, &corner_err);
    if (!s.ok()) return fail(2, cmd, s.message);
    have_truth = true;
  }
  if (!o.report.empty()) {
    ReportInputs in{o.recordings, o.layout, o.intrinsics};
    s = write_text(
        o.report, report_json(res, in, have_truth ? &ours : nullptr, have_truth ? &base : nullptr));
    if (!s.ok()) return fail(1, cmd, s.message);
  }
  if (!o.plot.empty()) {
    s = write_plot(o.plot, res);
    if (!s.ok()) return fail(1, cmd, s.message);
  }

  const Rig& g = res.rig;
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(3);
  out << "rig: " << o.out << "\n"
      << "  frames used " << g.frames_used << " of " << frames.size() << ", rejected "
      << res.rejected.size() << "\n"
      << "  RMS px: direct " << g.rms_direct_px << ", mirror " << g.rms_mirror_px << ", all "
      << g.rms_all_px << "\n"
      << "  fx " << g.K(0, 0) << " fy " << g.K(1, 1) << " cx " << g.K(0, 2) << " cy " << g.K(1, 2)
      << "\n  dist " << std::setprecision(6) << g.dist[0] << " " << g.dist[1] << " " << g.dist[2]
      << " " << g.dist[3] << " " << g.dist[4] << "\n";
  out.precision(5);
  if (g.intrinsics_only)
    out << "  mirror: not calibrated (intrinsics only: pass this file as --intrinsics)\n";
  else
    out << "  mirror n (" << g.mirror_normal.x() << ", " << g.mirror_normal.y() << ", "
        << g.mirror_normal.z() << "), d " << g.mirror_distance_mm << " mm\n";
  out.precision(3);
  out << "  coverage: direct " << 100 * res.coverage_direct << " %, mirror "
      << 100 * res.coverage_mirror << " %\n";
  {
    double total = 0;
    out << "  time (s):";
    for (const auto& [stage, sec] : res.time_s) out << " " << stage << " " << sec, total += sec;
    out << ", total " << total << " on " << threads << " threads\n";
  }
  if (res.baseline.ok)
    out << "  baseline (" << res.baseline.method << "): RMS px direct "
        << res.baseline.rms_direct_px << ", mirror " << res.baseline.rms_mirror_px << ", all "
        << res.baseline.rms_px << "\n";
  else if (copt.baseline)
    out << "  baseline: not run (" << res.baseline.why << ")\n";
  if (res.tags_at_border || res.tags_occluded || res.tags_rejected || res.tags_oblique)
    out << "  tag sightings left out: " << res.tags_at_border << " near a view's edge, "
        << res.tags_occluded << " partly hidden, " << res.tags_oblique << " oblique, "
        << res.tags_rejected << " outliers\n";
  for (const std::string& w : res.warnings) out << "  warning: " << w << "\n";
  for (const Rejection& j : res.rejected)
    out << "  rejected frame " << j.index << ": " << j.why << "\n";
  if (have_truth)
    out << "vs truth " << o.truth << ":\n"
        << figures_table(ours, base) << corner_errors_table(corner_err);
  std::cout << out.str();
  return 0;
}

void setup(CLI::App& root, Runner* run) {
  auto* cmd = root.add_subcommand("calibrate", "Calibrate the mirror rig from AprilTag recordings");
  auto o = std::make_shared<CalibrateCmd>();
  cmd->add_option("recordings", o->recordings, "Calibration recordings (.mkv)")->required();
  cmd->add_option("--layout", o->layout, "Target layout YAML (e.g. fixtures/target.yaml)")
      ->required();
  cmd->add_option("--out", o->out, "Rig file to write (OpenCV YAML)")->required();
  cmd->add_option("--report", o->report, "Report JSON to write");
  cmd->add_option("--intrinsics", o->intrinsics,
                  "Rig file whose K and dist are kept fixed (e.g. from --intrinsics-only)");
  cmd->add_flag("--intrinsics-only", o->calib.intrinsics_only,
                "A grid session (mother target --grid): K and dist only, no mirror; the file it "
                "writes serves as --intrinsics");
  cmd->add_option("--plot", o->plot, "PNG of per-frame errors and coverage");
  cmd->add_option("--truth", o->truth, "Simulator truth JSON: print the errors against it");
  cmd->add_option("--split", o->split, "Views as x,y,w,h:x,y,w,h (direct:mirror); default halves");
  cmd->add_option("--decimate", o->detector.quad_decimate, "AprilTag quad_decimate (1..4)");
  cmd->add_option("--min-margin", o->detector.min_decision_margin, "Minimum decision margin");
  cmd->add_option("--gamma", o->detector.linearize_gamma,
                  "Linearise grey levels with this gamma before detection (1 = off)");
  add_corner_refinement_flags(cmd, &o->refinement,
                              "Keep tags the detector flags as partly hidden (for comparison)");
  cmd->add_option("--refine-gamma", o->detector.refine_gamma,
                  "Grey-level response undone by the corner refinement: 0 = sRGB (default), "
                  "else a power law (1 = linear images)");
  cmd->add_flag("--single-pass", o->single_pass,
                "One detection pass: edges taken as straight in the distorted image (no second "
                "pass in undistorted coordinates), for comparison");
  cmd->add_option("--min-tags", o->calib.min_tags_direct, "Minimum tags in the direct view");
  cmd->add_option("--min-tags-mirror", o->calib.min_tags_mirror,
                  "Minimum tags in the mirror view (0 keeps frames seen only directly: a grid "
                  "session for --intrinsics)");
  cmd->add_option("--full-weight-side", o->calib.full_weight_side_px,
                  "Tags whose shortest side is below this (px) weigh less, as side^2 (0 = off)");
  cmd->add_option("--max-incidence", o->calib.max_incidence_deg,
                  "Leave out tags seen more obliquely than this (deg, 30..90; 90 keeps all)");
  cmd->add_flag("--estimate-k3", o->calib.estimate_k3, "Estimate k3 too (wide lenses)");
  cmd->add_flag("--fix-tangential", o->fix_tangential,
                "Keep the tangential terms p1, p2 at 0 (narrow sessions)");
  cmd->add_flag("--square-pixels", o->calib.square_pixels, "Estimate one focal length (fy = fx)");
  cmd->add_flag("--fix-principal-point", o->calib.fix_principal_point,
                "Keep the principal point at the image centre");
  cmd->add_option("--truth-corners", o->truth_corners_sigma,
                  "Diagnosis: calibrate on the --truth corners plus Gaussian noise of this sigma "
                  "(px), same sightings as detected")
      ->check(CLI::Range(0.0, 5.0));
  cmd->add_option("--truth-corners-views", o->truth_corners_views,
                  "Views whose corners --truth-corners replaces")
      ->check(CLI::IsMember({"direct", "mirror", "both"}));
  cmd->add_option("--truth-corners-seed", o->truth_corners_seed,
                  "Seed of the --truth-corners noise");
  cmd->add_flag("--baseline", o->baseline,
                "Also calibrate with cv::stereoCalibrate (two free cameras) on the same "
                "detections, for comparison: about doubles the time");
  cmd->add_option("--threads", o->threads, "Frames detected at once (0 = one per core)")
      ->check(CLI::Range(0, 64));
  cmd->add_option("--blur-weight", o->calib.blur_weight_px,
                  "Sightings whose widest side's step is wider than the view's sharpest by e px "
                  "weigh 1/(1+(e/this)^2): motion blur biases corners (0 = every sighting at full "
                  "weight; default 0.25)");
  cmd->add_flag("--no-edge-bias", o->no_edge_bias,
                "Do not fit edge biases (tag squares seen a fraction of a px too small or big: "
                "the camera's sharpening, clipping or gamma under a blur), neither per tag nor "
                "per view, for comparison");
  cmd->add_flag("-q,--quiet", o->quiet, "No progress on stderr");
  *run = [o] { return run_calibrate(*o); };
}
MOTHER_COMMAND(40, setup);

}  // namespace
}  // namespace mother::apps
