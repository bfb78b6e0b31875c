// `mother info FILE [--json]`: what a recording holds — frames, format, duration, frame rate,
// sequence gaps, corrupt frames, tags. On a damaged file it prints what was readable, then the
// damage (file and frame), and exits 2.
// Warnings (stderr, "mother info: warning: FILE: ...", exit status unchanged, also in the JSON
// as "warnings"): bytes after the end of the Matroska Segment (after the last complete frame),
// frames whose sequence does not increase, and frames whose timestamp does not increase or
// does not follow the sequence (a step outside [1/4, 4] × the median frame interval × the
// sequence step).
#include <sys/stat.h>

#include <algorithm>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <vector>

#include "apps/command.hpp"
#include "capture/recording.hpp"

namespace mother::apps {
namespace {

using namespace mother::capture;

struct InfoOptions {
  std::string path;   // the recording (or any video file FFmpeg reads)
  bool json = false;  // machine-readable output on stdout
};

// One EBML variable-length integer at buf[*at] (`keep_marker`: an element ID); false past `n`.
bool ebml_vint(const uint8_t* buf, size_t n, size_t* at, bool keep_marker, uint64_t* v,
               bool* unknown = nullptr) {
  if (*at >= n) return false;
  const uint8_t first = buf[*at];
  int len = 1;
  while (len <= 8 && !(first & (0x80 >> (len - 1)))) ++len;
  if (len > 8 || *at + size_t(len) > n) return false;
  uint64_t x = keep_marker ? first : (first & (0xFF >> len));
  bool all_ones = x == uint64_t(0xFF >> len);
  for (int i = 1; i < len; ++i) {
    x = (x << 8) | buf[*at + size_t(i)];
    all_ones &= buf[*at + size_t(i)] == 0xFF;
  }
  if (unknown) *unknown = !keep_marker && all_ones;
  *at += size_t(len);
  *v = x;
  return true;
}

// Bytes after the Matroska Segment's declared end (0 when none or when it cannot be told: a
// Segment of unknown size, a file that is not Matroska).
uint64_t trailing_bytes(const std::string& path, uint64_t* segment_end) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return 0;
  uint8_t buf[256];
  const size_t n = std::fread(buf, 1, sizeof buf, f);
  std::fclose(f);
  size_t at = 0;
  uint64_t id = 0, size = 0;
  bool unknown = false;
  if (!ebml_vint(buf, n, &at, true, &id) || id != 0x1A45DFA3) return 0;  // EBML header
  if (!ebml_vint(buf, n, &at, false, &size) || at + size > n) return 0;
  at += size_t(size);
  if (!ebml_vint(buf, n, &at, true, &id) || id != 0x18538067) return 0;  // Segment
  if (!ebml_vint(buf, n, &at, false, &size, &unknown) || unknown) return 0;
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return 0;
  *segment_end = at + size;
  return uint64_t(st.st_size) > *segment_end ? uint64_t(st.st_size) - *segment_end : 0;
}

// Frames whose sequence or timestamp do not follow (see the file comment), one line per kind.
std::vector<std::string> order_warnings(const std::string& path) {
  RecordingReader r;
  if (!r.open(path).ok()) return {};
  std::vector<std::pair<uint64_t, int64_t>> f;  // sequence, timestamp
  Frame fr;
  while (r.read(&fr).ok()) f.emplace_back(fr.sequence, fr.timestamp_us);
  std::vector<double> steps;
  for (size_t i = 1; i < f.size(); ++i)
    if (f[i].first > f[i - 1].first && f[i].second > f[i - 1].second)
      steps.push_back(double(f[i].second - f[i - 1].second) / double(f[i].first - f[i - 1].first));
  double interval = 0;
  if (!steps.empty()) {
    std::nth_element(steps.begin(), steps.begin() + steps.size() / 2, steps.end());
    interval = steps[steps.size() / 2];
  }
  size_t bad_seq = 0, bad_ts = 0, first_seq = 0, first_ts = 0;
  std::string seq_example, ts_example;
  // Each frame is compared with the last one whose sequence followed (one frame out of order
  // is one warning, not two).
  for (size_t i = 1, ref = 0; i < f.size(); ++i) {
    const auto [s0, t0] = f[ref];
    const auto [s1, t1] = f[i];
    if (s1 <= s0) {
      if (bad_seq++ == 0)
        first_seq = i,
        seq_example = "sequence " + std::to_string(s1) + " after " + std::to_string(s0);
      continue;
    }
    ref = i;
    const double want = interval * double(s1 - s0), got = double(t1 - t0);
    if (t1 <= t0 || (interval > 0 && (got < 0.25 * want || got > 4 * want))) {
      if (bad_ts++ == 0)
        first_ts = i, ts_example = "timestamp " + std::to_string(t1) + " µs after " +
                                   std::to_string(t0) + " µs (sequence step " +
                                   std::to_string(s1 - s0) + ", frame interval " +
                                   std::to_string(int64_t(interval)) + " µs)";
    }
  }
  std::vector<std::string> w;
  if (bad_seq)
    w.push_back(path + ": frame " + std::to_string(first_seq) + ": " + seq_example + " (" +
                std::to_string(bad_seq) + " frame(s) whose sequence does not follow)");
  if (bad_ts)
    w.push_back(path + ": frame " + std::to_string(first_ts) + ": " + ts_example + " (" +
                std::to_string(bad_ts) + " frame(s) whose timestamp does not follow)");
  return w;
}

int run_info(const InfoOptions& o) {
  RecordingSummary sum;
  Status s = summarize_recording(o.path, &sum);
  if (!s.ok() && sum.fourcc == 0) return fail(s.exit_code(), "info", s.message);  // unopenable
  std::vector<std::string> warnings = order_warnings(o.path);
  uint64_t segment_end = 0;
  if (const uint64_t extra = trailing_bytes(o.path, &segment_end); extra > 0)
    warnings.push_back(o.path + ": " + std::to_string(extra) +
                       " trailing byte(s) after the last complete frame (the recording ends at "
                       "byte " +
                       std::to_string(segment_end) + ")");
  for (const std::string& w : warnings) std::cerr << "mother info: warning: " << w << "\n";
  if (o.json) {
    nlohmann::json j = {{"file", o.path},
                        {"name", sum.name},
                        {"description", sum.description},
                        {"frames", sum.frames},
                        {"fourcc", fourcc_to_string(sum.fourcc)},
                        {"width", sum.width},
                        {"height", sum.height},
                        {"duration_s", sum.duration_s},
                        {"mean_fps", sum.mean_fps},
                        {"gaps", sum.gaps},
                        {"missing", sum.missing},
                        {"corrupt", sum.corrupt},
                        {"tags", sum.tags},
                        {"complete", s.ok()},
                        {"warnings", warnings}};
    if (!s.ok()) j["error"] = s.message;
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << std::fixed;
    std::cout << "file:      " << o.path << "\n"
              << "source:    " << sum.name
              << (sum.description.empty() ? "" : " (" + sum.description + ")") << "\n"
              << "format:    " << fourcc_to_string(sum.fourcc) << " " << sum.width << "x"
              << sum.height << "\n"
              << "frames:    " << sum.frames << "\n"
              << "duration:  " << std::setprecision(3) << sum.duration_s << " s\n"
              << "mean fps:  " << std::setprecision(2) << sum.mean_fps << "\n"
              << "gaps:      " << sum.gaps << " (" << sum.missing << " frames missing)\n"
              << "corrupt:   " << sum.corrupt << "\n";
    if (!sum.tags.empty()) {
      std::cout << "tags:\n";
      for (const auto& [k, v] : sum.tags) std::cout << "  " << k << " = " << v << "\n";
    }
  }
  if (!s.ok())
    return fail(s.exit_code() == 0 ? 2 : s.exit_code(), "info",
                s.message + " (the summary above covers the frames before the damage)");
  return 0;
}

void setup(CLI::App& root, Runner* run) {
  auto* cmd = root.add_subcommand("info", "Summarise a recording");
  auto o = std::make_shared<InfoOptions>();
  cmd->add_option("file", o->path, "Recording (.mkv) or any video file")->required();
  cmd->add_flag("--json", o->json, "Print JSON");
  *run = [o] { return run_info(*o); };
}
MOTHER_COMMAND(35, setup);

}  // namespace
}  // namespace mother::apps
