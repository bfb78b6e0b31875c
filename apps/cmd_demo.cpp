// `mother demo`: the main job on the bundled fixtures (and a live camera when one is present).
// First the capture layer: replays the fixture recordings through the fake V4L2 device on a
// capture thread, as a live camera would run, decodes and mirror-splits the newest frame on a
// consumer thread, writes the views as pictures and prints the statistics. Then the processing
// chain (demo_pipeline.hpp): calibrate, measure, build the model and textures, track, summarise.
#include <sys/stat.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "apps/command.hpp"
#include "apps/demo_pipeline.hpp"
#include "apps/out_path.hpp"
#include "capture/capture_thread.hpp"
#include "capture/decode.hpp"
#include "capture/devices.hpp"
#include "capture/split.hpp"

namespace mother::apps {
namespace {

namespace fs = std::filesystem;
using namespace mother::capture;

struct DemoOptions {
  std::string out_dir = "demo-out";  // where pictures and summaries go
  std::string fixtures = std::string(MOTHER_SOURCE_DIR) + "/fixtures";
  double live_seconds = 3;  // how long to capture from a live camera, when one is present
  bool live = true;         // try a live camera
  bool pipeline = true;     // run the processing chain after the capture replays
  bool truth = true;        // evaluation: figures against the truth JSONs beside the fixtures
};

struct RunResult {
  CaptureStats stats;
  uint64_t consumed = 0;
  double consumer_ms = 0;  // decode + split time per consumed frame
  SourceInfo info;
  Status status;
};

// Runs `spec` on a capture thread; a consumer decodes + splits the newest frame and writes the
// last one as direct/mirror PNGs under out_dir/name-*.png.
RunResult run_stream(const std::string& spec, const SourceOptions& opt, double max_seconds,
                     const fs::path& out_dir, const std::string& name) {
  RunResult r;
  std::unique_ptr<FrameSource> src;
  r.status = open_source(spec, opt, &src);
  if (!r.status.ok()) return r;
  r.info = src->info();
  LatestSlot<Frame> slot;
  CaptureThread cap(std::move(src), &slot);
  r.status = cap.start();
  if (!r.status.ok()) return r;
  Decoder dec;
  cv::Mat bgr, direct, mirror;
  MirrorSplit split(SplitGeometry::halves(r.info.width, r.info.height));
  Frame f;
  auto t0 = std::chrono::steady_clock::now();
  double busy = 0;
  while (slot.take(&f, std::chrono::milliseconds(500))) {
    auto a = std::chrono::steady_clock::now();
    if (dec.to_bgr(f, &bgr).ok() && bgr.cols == r.info.width && bgr.rows == r.info.height) {
      split.split(bgr, &direct, &mirror);
      ++r.consumed;
    }
    busy += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count();
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > max_seconds)
      break;
  }
  cap.stop();
  r.stats = cap.stats();
  Status end = cap.status();
  r.status = end.is_end() ? Status::Ok() : end;
  r.consumer_ms = r.consumed ? busy / double(r.consumed) : 0;
  if (!direct.empty()) {
    cv::imwrite((out_dir / (name + "-frame.png")).string(), bgr);
    cv::imwrite((out_dir / (name + "-direct.png")).string(), direct);
    cv::imwrite((out_dir / (name + "-mirror.png")).string(), mirror);
  }
  return r;
}

void print_row(std::ostream& os, const std::string& name, const RunResult& r) {
  os << std::left << std::setw(22) << name << std::right << std::setw(5)
     << fourcc_to_string(r.info.fourcc) << std::setw(6) << r.info.width << "x" << std::left
     << std::setw(5) << r.info.height << std::right << std::setw(9) << r.stats.delivered
     << std::setw(10) << r.stats.driver_dropped << std::setw(10) << r.stats.consumer_dropped
     << std::setw(9) << r.stats.corrupt << std::setw(9) << std::fixed << std::setprecision(1)
     << r.stats.fps << std::setw(9) << std::setprecision(2) << r.consumer_ms << "\n";
}

int run_demo(const DemoOptions& o) {
  if (const ::mother::base::Status out_ok = ::mother::apps::check_out_paths({{"--out", o.out_dir}});
      !out_ok.ok())
    return ::mother::apps::fail(out_ok.exit_code(), "demo", out_ok.message);
  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  if (ec)
    return fail(2, "demo", "cannot create output directory '" + o.out_dir + "': " + ec.message());
  std::vector<std::pair<std::string, std::string>> streams;  // name, spec
  for (const char* name : {"apa-ipi-upu", "calib", "corpus", "pattern"}) {
    fs::path p = fs::path(o.fixtures) / (std::string(name) + ".mkv");
    if (fs::exists(p)) streams.emplace_back(name, "fake:" + p.string());
  }
  if (streams.empty())
    return fail(2, "demo", "no fixture recordings (*.mkv) in '" + o.fixtures + "'");
  // Also one replay with injected faults: the fake device's error paths, live.
  streams.emplace_back(streams.front().first + "+faults",
                       streams.front().second + "?faults=eagain@3x4,gap@5x2,error@8,corrupt@9");

  std::ostringstream table;
  table << std::left << std::setw(22) << "stream" << std::right << std::setw(5) << "fmt"
        << std::setw(12) << "size" << std::setw(9) << "frames" << std::setw(10) << "drv-drop"
        << std::setw(10) << "con-drop" << std::setw(9) << "corrupt" << std::setw(9) << "fps"
        << std::setw(9) << "ms/frame"
        << "\n";
  int rc = 0;
  for (const auto& [name, spec] : streams) {
    std::cerr << "demo: replaying " << spec << " through the fake V4L2 device...\n";
    SourceOptions replay;
    replay.paced = true;  // at the recorded timestamps, as the camera delivered them
    RunResult r = run_stream(spec, replay, 60, o.out_dir, name);
    if (!r.status.ok()) {
      std::cerr << "demo: " << name << ": " << r.status.message << "\n";
      rc = 1;
      continue;
    }
    print_row(table, name, r);
  }
  if (o.live) {
    std::vector<DeviceDescription> devs;
    list_v4l2_devices(&devs);
    list_libcamera_devices(&devs);
    bool any = false;
    for (const auto& d : devs) {
      if (!d.error.empty()) continue;
      any = true;
      std::cerr << "demo: live camera " << d.spec << " (" << d.name << ") for " << o.live_seconds
                << " s...\n";
      RunResult r = run_stream(d.spec, {}, o.live_seconds, o.out_dir, "live");
      if (r.status.ok())
        print_row(table, "live " + d.spec, r);
      else
        std::cerr << "demo: " << d.spec << ": " << r.status.message << "\n";
      break;
    }
    if (!any) std::cerr << "demo: no live camera found; fixtures only\n";
  }
  std::cout << table.str();
  std::ofstream(fs::path(o.out_dir) / "capture-summary.txt") << table.str();
  std::cout << "wrote " << o.out_dir << "/capture-summary.txt and *-direct.png / *-mirror.png\n";
  if (!o.pipeline) return rc;
  PipelineOptions p;
  p.fixtures = o.fixtures;
  p.out_dir = o.out_dir;
  p.truth = o.truth;
  std::string summary;
  int prc = run_pipeline(p, &summary);
  std::cout << "\n" << summary;
  std::cout << "wrote " << o.out_dir
            << "/summary.txt, rig.yaml, model.yaml, track.csv, track.png\n";
  return rc ? rc : prc;
}

void setup(CLI::App& root, Runner* run) {
  auto* cmd = root.add_subcommand("demo", "Run the main job on the bundled fixtures");
  auto o = std::make_shared<DemoOptions>();
  cmd->add_option("--out", o->out_dir, "Output directory")->capture_default_str();
  cmd->add_option("--fixtures", o->fixtures, "Directory holding the fixture recordings")
      ->capture_default_str();
  cmd->add_option("--live-seconds", o->live_seconds, "Seconds of live capture when a camera exists")
      ->check(CLI::Range(0.0, 600.0))
      ->capture_default_str();
  cmd->add_flag("!--no-live", o->live, "Do not try a live camera");
  cmd->add_flag("!--no-truth", o->truth,
                "Open no simulator truth file, not even for the figures (every output but the "
                "reports is the same either way)");
  cmd->add_flag("!--no-pipeline", o->pipeline,
                "Only the capture replays (skip calibrate, model, textures, track)");
  *run = [o] { return run_demo(*o); };
}
MOTHER_COMMAND(90, setup);

}  // namespace
}  // namespace mother::apps
