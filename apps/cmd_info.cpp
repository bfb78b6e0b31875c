// `mother info FILE [--json]`: what a recording holds — frames, format, duration, frame rate,
// sequence gaps, corrupt frames, tags. On a damaged file it prints what was readable, then the
// damage (file and frame), and exits 2.
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include "apps/command.hpp"
#include "capture/recording.hpp"

namespace mother::apps {
namespace {

using namespace mother::capture;

struct InfoOptions {
  std::string path;   // the recording (or any video file FFmpeg reads)
  bool json = false;  // machine-readable output on stdout
};

int run_info(const InfoOptions& o) {
  RecordingSummary sum;
  Status s = summarize_recording(o.path, &sum);
  if (!s.ok() && sum.fourcc == 0) return fail(s.exit_code(), "info", s.message);  // unopenable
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
                        {"complete", s.ok()}};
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
