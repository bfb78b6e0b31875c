// apps/demo_pipeline.cpp — see demo_pipeline.hpp.
#include "apps/demo_pipeline.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "base/clock.hpp"

namespace mother::apps {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Step {
  std::string name;               // shown in progress and in the summary
  std::vector<std::string> args;  // after the program name
};

// Runs this program with `args`; returns its exit status (or 1 when it could not run).
int run_child(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  std::string self = "/proc/self/exe";
  argv.push_back(self.data());
  std::vector<std::string> copy = args;
  for (auto& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::cout.flush();
  std::cerr.flush();
  pid_t pid = fork();
  if (pid < 0) return 1;
  if (pid == 0) {
    execv(self.c_str(), argv.data());
    _exit(127);
  }
  int st = 0;
  while (waitpid(pid, &st, 0) < 0) {
    if (errno != EINTR) return 1;
  }
  if (WIFEXITED(st)) return WEXITSTATUS(st);
  return 1;
}

std::string quoted(const std::vector<std::string>& args) {
  std::string s = "mother";
  for (const auto& a : args) s += " " + (a.find(' ') == std::string::npos ? a : "'" + a + "'");
  return s;
}

// The value at `pointer` in the JSON file, formatted; "—" when absent.
std::string figure(const fs::path& file, const std::string& pointer, int digits, double scale = 1) {
  std::ifstream in(file);
  if (!in) return "—";
  json j = json::parse(in, nullptr, false);
  if (j.is_discarded()) return "—";
  json::json_pointer p(pointer);
  if (!j.contains(p)) return "—";
  const json& v = j[p];
  std::ostringstream os;
  if (v.is_number()) {
    os << std::fixed << std::setprecision(digits) << v.get<double>() * scale;
  } else if (v.is_array()) {
    os << v.size();
  } else {
    os << v.dump();
  }
  return os.str();
}

}  // namespace

int run_pipeline(const PipelineOptions& o, std::string* table) {
  fs::path fx(o.fixtures), out(o.out_dir);
  auto F = [&](const std::string& n) { return (fx / n).string(); };
  auto O = [&](const std::string& n) { return (out / n).string(); };
  const fs::path speech_data = fs::path(MOTHER_SOURCE_DIR) / "tests" / "speech" / "data";
  auto T = [&](const std::string& n) { return (speech_data / n).string(); };
  std::vector<Step> steps = {
      {"calibrate",
       {"calibrate", F("calib.mkv"), "--layout", F("target.yaml"), "--out", O("rig.yaml"),
        "--report", O("calib.json"), "--plot", O("calib.png")}},
      // The model from the camera alone: the corpus measured with the calibration session's
      // bead reference (names, rigid beads, lip and jaw charts from the data), its points and
      // textures written beside it. The truth only adds figures to model.json.
      {"build model",
       {"build-model", F("corpus.mkv"), "--rig", O("rig.yaml"), "--labels", F("corpus.labels.yaml"),
        "--calib-rec", F("calib.mkv"), "--layout", F("target.yaml"), "--out", O("model.yaml"),
        "--report", O("model.json")}},
      {"resynthesis",
       {"resynth", F("corpus.mkv"), "--model", O("model.yaml"), "--rig", O("rig.yaml"), "--labels",
        F("corpus.labels.yaml"), "--points", O("model.points.json"), "--textures", "5", "--report",
        O("resynth.json"), "--out", O("resynth")}},
      // Held-out postures (the 8 consonants in [e_e] and [o_o], not in the corpus): their
      // points measured by resynth itself with the model's bead reference, synthesised with
      // the 5 blended textures and with the neutral one alone (the paper's Table 1 comparison).
      {"held-out resynthesis",
       {"resynth", F("heldout.mkv"), "--model", O("model.yaml"), "--rig", O("rig.yaml"), "--labels",
        F("heldout.labels.yaml"), "--textures", "5", "--report", O("resynth-heldout.json")}},
      {"held-out, 1 texture",
       {"resynth", F("heldout.mkv"), "--model", O("model.yaml"), "--rig", O("rig.yaml"), "--labels",
        F("heldout.labels.yaml"), "--textures", "1", "--report", O("resynth-heldout-1.json")}},
      {"model show", {"model", "show", O("model.yaml"), "--out", O("model")}},
      {"track",
       {"track", "--source", F("apa-ipi-upu.mkv"), "--rig", O("rig.yaml"), "--model",
        O("model.yaml"), "--out", O("track.csv"), "--plot", O("track.png"), "--report",
        O("track.json")}},
      // Coarticulation from the 24 VCVs of fixtures/scenes/vcv.yaml as `mother track` tracked
      // them (tests/speech/data: the rendered VCV recording itself is too big to bundle).
      {"learn coarticulation",
       {"learn-coartic", T("vcv.track.csv"), "--labels", T("vcv.labels.yaml"), "--out",
        O("coartic.yaml"), "--plot", O("fig8")}},
      {"say",
       {"say", "apa, ipi, oupou", "--model", O("model.yaml"), "--coartic", O("coartic.yaml"),
        "--out", O("say.mp4"), "--wav", O("say.wav"), "--params", O("say.csv"), "--plot",
        O("say.png"), "--compare", O("track.csv"), "--compare-labels",
        F("apa-ipi-upu.labels.yaml")}},
  };
  // Evaluation only: where the simulator's truth of a recording lies beside it, the step's
  // report gains figures against it. Nothing a step writes but its report depends on it.
  const std::pair<const char*, const char*> truths[] = {{"calibrate", "calib.truth.json"},
                                                        {"build-model", "corpus.truth.json"},
                                                        {"track", "apa-ipi-upu.truth.json"}};
  for (Step& st : steps)
    for (const auto& [command, truth] : truths)
      if (st.args[0] == command && fs::exists(F(truth)) && o.truth)
        st.args.push_back("--truth"), st.args.push_back(F(truth));
  int rc = 0;
  std::ostringstream log;
  for (size_t i = 0; i < steps.size(); ++i) {
    const Step& s = steps[i];
    std::cerr << "\ndemo [" << i + 1 << "/" << steps.size() << "] " << s.name << ": "
              << quoted(s.args) << "\n";
    const base::Stopwatch wall;
    int r = run_child(s.args);
    const double sec = wall.elapsed_s();
    log << std::left << std::setw(22) << s.name << std::right << std::setw(8) << std::fixed
        << std::setprecision(1) << sec << " s  "
        << (r == 0 ? "ok" : "FAILED (exit " + std::to_string(r) + ")") << "\n";
    if (r != 0) {
      std::cerr << "demo: step '" << s.name << "' failed (exit " << r
                << "); the later steps need its output, stopping the chain here\n";
      rc = 1;
      break;
    }
  }

  std::ostringstream t;
  t << "steps\n" << log.str() << "\nfigures (measured in this run)\n";
  auto row = [&](const std::string& what, const std::string& value, const std::string& ref) {
    t << "  " << std::left << std::setw(44) << what << std::right << std::setw(10) << value << "   "
      << ref << "\n";
  };
  fs::path calib = out / "calib.json", model = out / "model.json", track = out / "track.json";
  row("calibration RMS, all corners (px)", figure(calib, "/rms_px/all", 3), "target <= 0.3");
  row("mirror normal error vs truth (deg)", figure(calib, "/vs_truth/ours/mirror_normal_deg", 3),
      "<= 0.1");
  row("mirror distance error vs truth (mm)", figure(calib, "/vs_truth/ours/mirror_distance_mm", 3),
      "<= 0.5");
  row("triangulated truth points, RMS (mm)", figure(calib, "/vs_truth/ours/points_rms_mm", 3),
      "<= 0.3");
  row("measured beads vs truth, RMS (mm)", figure(model, "/errors_mm/beads", 3), "<= 0.3");
  row("measured lips vs truth, RMS (mm)", figure(model, "/errors_mm/lips", 3), "<= 0.6");
  row("measured incisors vs truth, RMS (mm)", figure(model, "/errors_mm/incisors", 3), "<= 0.5");
  row("misnamed beads (all postures)", figure(model, "/misnamed", 0), "0");
  row("variance explained by 6 parameters (%)", figure(model, "/variance/total", 1, 100),
      "paper 97.7");
  row("resynthesis RMS, 34 training frames (grey)", figure(out / "resynth.json", "/mean", 2),
      "paper 10");
  {
    const fs::path h5 = out / "resynth-heldout.json", h1 = out / "resynth-heldout-1.json";
    row("resynthesis RMS, held-out, 5 textures", figure(h5, "/mean", 2), "");
    row("resynthesis RMS, held-out, 1 texture", figure(h1, "/mean", 2), "");
    const std::string a = figure(h5, "/mean", 6), b = figure(h1, "/mean", 6);
    std::string ratio = "—";
    if (a != "—" && b != "—" && std::stod(b) > 0) {
      std::ostringstream os;
      os << std::fixed << std::setprecision(3) << std::stod(a) / std::stod(b);
      ratio = os.str();
    }
    row("  5 textures / 1 texture", ratio, "< 0.9");
  }
  row("leave-one-out reconstruction (mm)", figure(model, "/loo_rmse_mm", 3), "<= 1");
  row("tracking RMS, mean (grey levels)", figure(track, "/rms/mean", 2), "paper 12.8");
  row("tracking RMS at the oracle posture", figure(track, "/rms_oracle", 2), "paper 10");
  row("tracking RMS at neutral posture", figure(track, "/rms_neutral", 2), "paper 19.4");
  row("tracked points vs truth, RMS (mm)", figure(track, "/points_rmse_mm", 3), "<= 0.8");
  row("frames lost", figure(track, "/lost", 0), "0");
  *table = t.str();
  std::ofstream(out / "summary.txt") << *table;
  return rc;
}

}  // namespace mother::apps
