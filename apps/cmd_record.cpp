// `mother record`: every frame of a source into a Matroska recording, bit-exact.
//
//   mother record --source /dev/video0 --out take1.mkv --seconds 10 --format MJPG --size 640x480
//   mother record --source pattern:frames=50 --out pattern.mkv
//
// No latest-wins slot here: frames go from the source straight to the writer on one thread, so
// a recording never drops a frame the driver delivered (a slow disk shows up as driver drops).
// Ctrl-C / SIGTERM stop cleanly; a camera that vanishes mid-stream still leaves a finalised file
// and exit status 1.
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "apps/command.hpp"
#include "apps/out_path.hpp"
#include "capture/recording.hpp"
#include "capture/source.hpp"

namespace mother::apps {
namespace {

using namespace mother::capture;

struct RecordOptions {
  std::string source;                 // --source spec (see capture/source.hpp)
  std::string out;                    // --out FILE.mkv
  int64_t frames = 0;                 // stop after this many frames; 0 = no limit
  double seconds = 0;                 // stop after this many seconds; 0 = no limit
  std::string format;                 // MJPG, YUYV, NV12 (empty: device default)
  std::string size;                   // WxH (empty: device default)
  double fps = 0;                     // requested frame rate (0: device default)
  bool lock_exposure = false;         // switch auto exposure/white balance off
  int buffers = 3;                    // driver buffers, 2..32
  std::vector<std::string> controls;  // NAME=VALUE
  bool paced = false;                 // replays and the test pattern run in real time
  bool loop = false;                  // replays restart at the end (stop with --frames etc.)
  bool bitexact = false;              // deterministic bytes (fixtures)
};

volatile std::sig_atomic_t g_stop_signal = 0;
extern "C" void on_stop_signal(int sig) { g_stop_signal = sig; }

// Installs SIGINT/SIGTERM handlers for the recording, restores the previous ones afterwards.
// No SA_RESTART: a blocked poll() returns EINTR so the loop notices promptly.
class StopSignals {
 public:
  StopSignals() {
    g_stop_signal = 0;
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
  }
  ~StopSignals() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }

 private:
  struct sigaction old_int_ {
  }, old_term_{};
};

// Parses the arguments into SourceOptions; on error returns a message naming the argument.
bool to_source_options(const RecordOptions& o, SourceOptions* so, std::string* why) {
  if (!o.format.empty()) {
    so->fourcc = fourcc_from_string(o.format);
    if (so->fourcc == 0) {
      *why = "--format '" + o.format + "': use MJPG, YUYV or NV12";
      return false;
    }
  }
  if (!o.size.empty()) {
    int w = 0, h = 0;
    char x = 0, extra = 0;
    if (std::sscanf(o.size.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 ||
        (x != 'x' && x != 'X') || w <= 0 || h <= 0) {
      *why = "--size '" + o.size + "': expected WxH, e.g. 640x480";
      return false;
    }
    so->width = w;
    so->height = h;
  }
  if (o.fps < 0) {
    *why = "--fps must be positive";
    return false;
  }
  so->fps = o.fps;
  so->buffer_count = o.buffers;
  so->lock_exposure = o.lock_exposure;
  so->paced = o.paced;
  so->loop = o.loop;
  for (const std::string& c : o.controls) {
    size_t eq = c.find('=');
    long long v = 0;
    char extra = 0;
    if (eq == std::string::npos || eq == 0 ||
        std::sscanf(c.c_str() + eq + 1, "%lld%c", &v, &extra) != 1) {
      *why = "--control '" + c + "': expected NAME=INTEGER, e.g. exposure_time_absolute=156";
      return false;
    }
    so->controls[c.substr(0, eq)] = v;
  }
  std::string check;
  if (!so->check(&check)) {
    *why = (check.rfind("buffer", 0) == 0 ? "--buffers: " : "") + check;
    return false;
  }
  return true;
}

int run_record(const RecordOptions& o) {
  if (const ::mother::base::Status out_ok = ::mother::apps::check_out_paths({{"--out", o.out}});
      !out_ok.ok())
    return ::mother::apps::fail(out_ok.exit_code(), "record", out_ok.message);
  SourceOptions so;
  std::string why;
  if (o.frames < 0) return fail(2, "record", "--frames must be >= 0");
  if (o.seconds < 0) return fail(2, "record", "--seconds must be >= 0");
  if (o.out.empty()) return fail(2, "record", "--out: empty file name");
  if (!to_source_options(o, &so, &why)) return fail(2, "record", why);

  StopSignals signals;  // before anything is created: a signal never kills us half-way
  std::unique_ptr<FrameSource> src;
  Status s = open_source(o.source, so, &src);
  if (!s.ok()) return fail(s.exit_code(), "record", "--source: " + s.message);
  s = src->start();
  if (!s.ok()) return fail(s.exit_code(), "record", s.message);
  const SourceInfo& info = src->info();

  RecordingWriter writer;
  RecordingOptions ro;
  ro.bitexact = o.bitexact;
  s = writer.open(o.out, info, ro);
  if (!s.ok()) {
    src->stop();
    return fail(s.exit_code() == 2 ? 2 : 1, "record", "--out: " + s.message);
  }
  std::cerr << "recording " << info.name << " (" << fourcc_to_string(info.fourcc) << " "
            << info.width << "x" << info.height << " @ " << info.fps << " fps) to " << o.out
            << "\n";

  const bool tty = ::isatty(STDERR_FILENO);
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  auto last_progress = t0;
  uint64_t frames = 0, corrupt = 0;
  int rc = 0;
  std::string error;
  Frame f;
  auto progress = [&](bool final_line) {
    double secs = std::chrono::duration<double>(Clock::now() - t0).count();
    SourceStats st = src->stats();
    std::ostringstream line;
    line.setf(std::ios::fixed);
    line.precision(1);
    line << "frames " << frames << "  " << secs << " s  " << (secs > 0 ? frames / secs : 0.0)
         << " fps  drops " << st.driver_dropped << "  corrupt " << corrupt;
    if (tty)
      std::cerr << "\r" << line.str() << "   " << (final_line ? "\n" : "") << std::flush;
    else if (!final_line)
      std::cerr << line.str() << "\n";
  };
  while (!g_stop_signal) {
    if (o.frames > 0 && int64_t(frames) >= o.frames) break;
    double secs = std::chrono::duration<double>(Clock::now() - t0).count();
    if (o.seconds > 0 && secs >= o.seconds) break;
    s = src->next(&f, 200);
    if (s.is_timeout() || s.code == EINTR) continue;
    if (s.is_end()) break;
    if (!s.ok()) {
      rc = 1;
      error = s.message;
      break;
    }
    s = writer.write(f);
    if (!s.ok()) {
      rc = 1;
      error = s.message;
      break;
    }
    ++frames;
    if (f.corrupt) ++corrupt;
    auto now = Clock::now();
    if (now - last_progress >= (tty ? std::chrono::milliseconds(250) : std::chrono::seconds(1))) {
      last_progress = now;
      progress(false);
    }
  }
  if (tty) progress(true);
  SourceStats st = src->stats();
  src->stop();
  Status closed = writer.close();
  if (!closed.ok() && rc == 0) {
    rc = 1;
    error = closed.message;
  }
  double secs = std::chrono::duration<double>(Clock::now() - t0).count();
  std::cout << "recorded " << frames << " frames to " << o.out << " in " << secs << " s";
  if (g_stop_signal)
    std::cout << " (stopped by " << (g_stop_signal == SIGINT ? "SIGINT" : "SIGTERM") << ")";
  std::cout << ": " << st.driver_dropped << " dropped by the driver, " << corrupt << " corrupt";
  RecordingStats ws = writer.stats();
  if (ws.timestamps_adjusted)
    std::cout << ", " << ws.timestamps_adjusted << " non-increasing timestamps fixed";
  std::cout << "\n";
  if (rc != 0)
    return fail(rc, "record",
                error + " (the recording holds the " + std::to_string(frames) +
                    " frames before it and is finalised)");
  return 0;
}

void setup(CLI::App& root, Runner* run) {
  auto* cmd = root.add_subcommand("record", "Record every frame of a source to a .mkv file");
  auto o = std::make_shared<RecordOptions>();
  cmd->add_option("--source", o->source,
                  "Source: /dev/videoN, libcamera:ID, file:PATH, fake:PATH, pattern:ARGS")
      ->required();
  cmd->add_option("--out", o->out, "Output recording (.mkv)")->required();
  auto* frames = cmd->add_option("--frames", o->frames, "Stop after N frames");
  cmd->add_option("--seconds", o->seconds, "Stop after S seconds")->excludes(frames);
  cmd->add_option("--format", o->format, "Pixel format: MJPG, YUYV or NV12");
  cmd->add_option("--size", o->size, "Frame size WxH, e.g. 640x480");
  cmd->add_option("--fps", o->fps, "Frame rate");
  cmd->add_flag("--lock-exposure", o->lock_exposure,
                "Switch auto exposure / white balance off, keeping the current values");
  cmd->add_option("--buffers", o->buffers, "Driver buffers (2..32)")->capture_default_str();
  cmd->add_option("--control", o->controls, "Device control NAME=VALUE (repeatable)");
  cmd->add_flag("--paced", o->paced,
                "Replays and pattern: deliver frames in real time (else as fast as possible)");
  cmd->add_flag("--loop", o->loop, "Replays: start again at the end");
  cmd->add_flag("--bitexact", o->bitexact,
                "Deterministic file bytes (no random UIDs): for fixtures and tests");
  *run = [o] { return run_record(*o); };
}
MOTHER_COMMAND(30, setup);

}  // namespace
}  // namespace mother::apps
