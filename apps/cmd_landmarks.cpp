// `mother landmarks --source SPEC | --image PHOTO [--out landmarks.csv] [--model PATH]
//  [--pts TRUTH.pts] [--draw FACE.png] [--track] [--redetect-every N] [--redetect-whole-frame]
//  [--upsample N] [--detect-width PX] [--threshold T] [--max-frames N]`:
// dlib's 68 landmarks (landmarks/detector.hpp) on every frame of a source (a camera, a
// recording, any video file libavformat reads) or on one photo.
//
// Output: with --out, a CSV, one row per frame:
//   frame,timestamp_us,found,box_x,box_y,box_w,box_h,score,detected,x1,y1,...,x68,y68,
//   inter_ocular_px,lip_gap_norm,mouth_width_px
// Points are named by their 1-based iBUG number, their values are 0-based full-image pixels
// (centres at integers); found=0 rows leave the face columns empty. `detected` = 1 when the HOG
// detector placed this frame's box (always in the default mode; with --track only at the start,
// after a loss and every --redetect-every frames). lip_gap_norm = the inner-lip gap (iBUG 62–64
// against 68–66) ÷ the outer-eye-corner distance (37–46).
// stdout: frames, faces found (%), mean CPU ms per frame of the landmark step (decode excluded, its
// read + decode mean beside it), the detector's work; with --pts (an iBUG .pts of the first frame,
// 1-based) also the NME: mean point error ÷ the truth's outer-eye-corner distance.
// stderr: progress every 2 s on long sources. A live source runs until --max-frames or
// SIGINT/SIGTERM (Ctrl-C: the CSV is completed and the summary printed). Exit 2 for bad arguments,
// an unreadable input or model; finding no face is not an error.
#include <signal.h>

#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "apps/command.hpp"
#include "apps/out_path.hpp"
#include "base/clock.hpp"
#include "capture/decode.hpp"
#include "capture/source.hpp"
#include "landmarks/detector.hpp"
#include "landmarks/shape.hpp"

namespace mother::apps {
namespace {

using landmarks::Face;
using landmarks::LandmarkDetector;

volatile std::sig_atomic_t g_landmarks_stop = 0;
extern "C" void on_landmarks_stop(int sig) { g_landmarks_stop = sig; }

// SIGINT/SIGTERM end a live source's loop cleanly (the CSV complete, the summary printed);
// the previous handlers come back afterwards. No SA_RESTART: a blocked read returns promptly.
class StopOnSignals {
 public:
  StopOnSignals() {
    g_landmarks_stop = 0;
    struct sigaction sa {};
    sa.sa_handler = on_landmarks_stop;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
  }
  ~StopOnSignals() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  StopOnSignals(const StopOnSignals&) = delete;
  StopOnSignals& operator=(const StopOnSignals&) = delete;

 private:
  struct sigaction old_int_ {};
  struct sigaction old_term_ {};
};

struct LandmarksCmd {
  std::string source;   // --source SPEC
  std::string image;    // --image PHOTO
  std::string out;      // CSV
  std::string pts;      // ground truth of the first frame
  std::string draw;     // PNG of the first frame with a face: box, points (truth with --pts)
  bool track = false;   // shape predictor from the previous frame, HOG only when needed
  long max_frames = 0;  // 0 = all
  landmarks::LandmarkOptions options;
};

void write_header(std::ostream& os) {
  os << "frame,timestamp_us,found,box_x,box_y,box_w,box_h,score,detected";
  for (int i = 1; i <= landmarks::kNumPoints; ++i) os << ",x" << i << ",y" << i;
  os << ",inter_ocular_px,lip_gap_norm,mouth_width_px\n";
}

void write_row(std::ostream& os, long frame, int64_t ts, const Face* f) {
  os << frame << ',' << ts << ',' << (f ? 1 : 0);
  if (!f) {
    for (int i = 0; i < 6 + 2 * landmarks::kNumPoints + 3; ++i) os << ',';
    os << '\n';
    return;
  }
  os << std::fixed << std::setprecision(2) << ',' << f->box.x << ',' << f->box.y << ','
     << f->box.width << ',' << f->box.height << ',' << std::setprecision(4) << f->score << ','
     << (f->detected ? 1 : 0) << std::setprecision(1);
  for (const cv::Point2d& p : f->points) os << ',' << p.x << ',' << p.y;
  os << std::setprecision(3) << ',' << landmarks::inter_ocular(f->points) << ','
     << std::setprecision(5) << landmarks::normalized_lip_gap(f->points) << ','
     << std::setprecision(3) << landmarks::mouth_width(f->points) << '\n';
  os.unsetf(std::ios::floatfield);
}

// The face's box (green), its 68 points (red; lips yellow) and the truth's (blue crosses).
bool draw_face(const cv::Mat& bgr, const Face& f, const landmarks::Shape* truth,
               const std::string& path) {
  cv::Mat img = bgr.clone();
  const int r = std::max(1, int(std::lround(landmarks::inter_ocular(f.points) / 40)));
  cv::rectangle(img, cv::Rect(f.box), cv::Scalar(0, 200, 0), 1);
  if (truth)
    for (const cv::Point2d& p : *truth)
      cv::drawMarker(img, cv::Point(p), cv::Scalar(255, 80, 0), cv::MARKER_CROSS, 4 * r, 1);
  for (int i = 0; i < landmarks::kNumPoints; ++i)
    cv::circle(img, cv::Point(f.points[size_t(i)]), r,
               i >= 48 ? cv::Scalar(0, 230, 255) : cv::Scalar(0, 0, 255), cv::FILLED);
  try {
    return cv::imwrite(path, img);
  } catch (const cv::Exception&) {
    return false;
  }
}

int run_landmarks(const LandmarksCmd& o) {
  const char* cmd = "landmarks";
  if (o.source.empty() == o.image.empty()) return fail(2, cmd, "give one of --source or --image");
  std::string why;
  if (!o.options.check(&why)) return fail(2, cmd, why);
  if (base::Status s = check_out_paths({{"--out", o.out}, {"--draw", o.draw}}); !s.ok())
    return fail(s.exit_code(), cmd, s.message);
  landmarks::Shape truth{};
  if (!o.pts.empty()) {
    if (base::Status s = landmarks::read_pts(o.pts, &truth); !s.ok())
      return fail(s.exit_code(), cmd, s.message);
  }

  // Open the input before the model: a typo in the path should not cost a 0.5 s load.
  std::unique_ptr<capture::FrameSource> src;
  cv::Mat photo;
  if (!o.image.empty()) {
    if (!std::filesystem::is_regular_file(o.image)) return fail(2, cmd, o.image + ": no such file");
    photo = cv::imread(o.image, cv::IMREAD_COLOR);
    if (photo.empty()) return fail(2, cmd, o.image + ": cannot read the image");
  } else {
    base::Status s = capture::open_source(o.source, capture::SourceOptions{}, &src);
    if (s.ok()) s = src->start();
    if (!s.ok()) return fail(s.exit_code(), cmd, s.message);
  }
  std::unique_ptr<LandmarkDetector> det;
  if (base::Status s = LandmarkDetector::open(o.options, &det); !s.ok())
    return fail(s.exit_code(), cmd, s.message);

  std::ofstream csv;
  if (!o.out.empty()) {
    csv.open(o.out);
    if (!csv) return fail(1, cmd, o.out + ": cannot create");
    write_header(csv);
  }

  capture::Decoder decoder;
  cv::Mat bgr;
  Face face;
  bool have = false, first = true, drawn = false;
  long frames = 0, found_count = 0, undecodable = 0;
  double land_us = 0, decode_us = 0, nme = std::nan("");
  base::Stopwatch progress;
  StopOnSignals signals;
  for (;;) {
    if (o.max_frames > 0 && frames >= o.max_frames) break;
    if (g_landmarks_stop) break;
    int64_t ts = 0;
    if (src) {
      capture::Frame f;
      const double d0 = base::thread_cpu_us();  // reading + decoding: next() decodes videos
      base::Status s = src->next(&f, 1000);
      if (s.is_timeout()) continue;
      if (s.is_end()) break;
      if (!s.ok()) return fail(s.exit_code(), cmd, s.message);
      ts = f.timestamp_us;
      s = decoder.to_bgr(f, &bgr);
      decode_us += base::thread_cpu_us() - d0;
      if (!s.ok()) {  // a damaged frame: no face, and the track starts over
        ++undecodable;
        have = false;
        if (csv.is_open()) write_row(csv, frames, ts, nullptr);
        ++frames;
        continue;
      }
    } else {
      if (!first) break;
      bgr = photo;
    }
    const double l0 = base::thread_cpu_us();  // CPU time: the machine may be shared
    bool found = false;
    base::Status s;
    if (o.track) {
      s = det->track(bgr, have ? &face : nullptr, &face, &found);
    } else {
      std::vector<Face> faces;
      s = det->detect(bgr, &faces);
      found = !faces.empty();
      if (found) face = faces[0];
    }
    land_us += base::thread_cpu_us() - l0;
    if (!s.ok()) return fail(s.exit_code(), cmd, s.message);
    have = found;
    if (first && !o.pts.empty() && found)
      nme = landmarks::normalized_mean_error(face.points, truth);
    if (found && !o.draw.empty() && !drawn) {
      drawn = true;
      if (!draw_face(bgr, face, o.pts.empty() ? nullptr : &truth, o.draw))
        return fail(1, cmd, o.draw + ": cannot write");
    }
    first = false;
    found_count += found ? 1 : 0;
    if (csv.is_open()) write_row(csv, frames, ts, found ? &face : nullptr);
    ++frames;
    if (progress.elapsed_s() >= 2.0) {
      std::cerr << "mother landmarks: " << frames << " frames, " << found_count << " with a face\n";
      progress.restart();
    }
  }
  if (csv.is_open()) {
    csv.close();
    if (!csv) return fail(1, cmd, o.out + ": write failed");
  }

  const LandmarkDetector::Counters c = det->counters();
  const long decoded = frames - undecodable;
  std::cout << std::fixed << std::setprecision(1) << "frames " << frames << ", faces found "
            << found_count << " (" << (frames ? 100.0 * found_count / frames : 0.0) << " %)\n"
            << std::setprecision(2) << "landmarks " << (decoded ? land_us / 1e3 / decoded : 0.0)
            << " CPU ms per frame (" << (o.track ? "track" : "detect every frame") << ")";
  if (src)
    std::cout << ", read + decode " << (frames ? decode_us / 1e3 / frames : 0.0)
              << " CPU ms per frame";
  std::cout << "\nHOG searches " << c.hog_runs << ", shape predictions " << c.predictor_runs
            << ", losses " << c.losses;
  if (undecodable) std::cout << ", undecodable frames " << undecodable;
  std::cout << "\n";
  if (!o.pts.empty()) {
    if (std::isnan(nme))
      std::cout << "NME: no face found in the first frame\n";
    else
      std::cout << std::setprecision(4) << "NME " << nme
                << " (mean point error / outer-eye-corner distance of " << o.pts << ")\n";
  }
  return 0;
}

void setup(CLI::App& root, Runner* run) {
  auto* cmd = root.add_subcommand(
      "landmarks", "dlib's 68 face landmarks on every frame of a source or on a photo (CSV)");
  auto o = std::make_shared<LandmarksCmd>();
  auto* source = cmd->add_option("--source", o->source,
                                 "Frames: /dev/videoN, file:VIDEO (mkv, mp4, avi, gif, ...), ...");
  auto* image = cmd->add_option("--image", o->image, "One photo (PNG, JPEG, ...)");
  source->excludes(image);
  cmd->add_option("--out", o->out, "CSV: one row per frame (the face columns empty when none)");
  cmd->add_option("--model", o->options.model_path, "dlib 68-point shape predictor")
      ->capture_default_str();
  cmd->add_option("--pts", o->pts, "iBUG .pts ground truth of the first frame: prints the NME");
  cmd->add_option("--draw", o->draw, "PNG of the first frame with a face, its box and points");
  cmd->add_flag("--track", o->track,
                "Shape predictor from the previous frame's landmarks; HOG detector only at the "
                "start, after a loss and every --redetect-every frames");
  cmd->add_option("--redetect-every", o->options.redetect_every,
                  "--track: local HOG re-detection every N frames (0 = only after a loss)")
      ->capture_default_str();
  cmd->add_flag("!--redetect-whole-frame", o->options.search_near_previous,
                "--track: periodic re-detection on the whole frame, not only around the face");
  cmd->add_option("--upsample", o->options.upsample,
                  "Pyramid-up steps before the HOG search (0..3): smaller faces, 4x time each")
      ->capture_default_str();
  cmd->add_option("--detect-width", o->options.detect_width,
                  "Shrink wider images to this width for the HOG search (0 = never)")
      ->capture_default_str();
  cmd->add_option("--threshold", o->options.threshold,
                  "HOG threshold adjustment (-1..1; negative finds more faces)")
      ->capture_default_str();
  cmd->add_option("--max-frames", o->max_frames, "Stop after N frames (0 = all)");
  *run = [o] { return run_landmarks(*o); };
}
MOTHER_COMMAND(66, setup);

}  // namespace
}  // namespace mother::apps
