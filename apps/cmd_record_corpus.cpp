// `mother record-corpus --source SPEC --out DIR [--seconds 2] [--yes]`: the guided capture of
// the paper's 34 training stimuli (10 vowels, 8 consonants in [aCa] [iCi] [uCu]). Each stimulus
// is prompted on the terminal, recorded as a short clip (kept in memory until accepted: Enter
// keeps it, r records it again, q stops), appended to DIR/corpus.mkv, and DIR/corpus.labels.yaml
// gets one segment per stimulus (the clip's frames; center = its middle frame) in the layout of
// the simulator's corpus labels. --yes records everything without asking (tests, scripts).
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "apps/command.hpp"
#include "apps/out_path.hpp"
#include "capture/recording.hpp"
#include "capture/source.hpp"
#include "model/points.hpp"

namespace {

using namespace mother;

struct Args {
  std::string source, out;
  double seconds = 2;
  bool yes = false;
};

const std::vector<std::pair<std::string, std::string>>& stimuli() {
  static const std::vector<std::pair<std::string, std::string>> s = [] {
    std::vector<std::pair<std::string, std::string>> v;
    const char* vowels[][2] = {{"a", "[a] as in 'patte'"}, {"E", "[ɛ] as in 'père'"},
                               {"e", "[e] as in 'été'"},   {"i", "[i] as in 'si'"},
                               {"W", "[œ] as in 'peur'"},  {"Y", "[ø] as in 'peu'"},
                               {"y", "[y] as in 'pu'"},    {"O", "[ɔ] as in 'porte'"},
                               {"o", "[o] as in 'pot'"},   {"u", "[u] as in 'pou'"}};
    for (auto& p : vowels) v.push_back({p[0], std::string("hold the vowel ") + p[1]});
    for (const char* ctx : {"a", "i", "u"})
      for (const char* c : {"p", "t", "k", "f", "s", "S", "r", "l"}) {
        const std::string w = std::string(ctx) + c + ctx;
        v.push_back({w, "say [" + w + "] once, slowly"});
      }
    return v;
  }();
  return s;
}

int run(const Args& a) {
  const std::string cmd = "record-corpus";
  if (const ::mother::base::Status out_ok = ::mother::apps::check_out_paths({{"--out", a.out}});
      !out_ok.ok())
    return ::mother::apps::fail(out_ok.exit_code(), cmd, out_ok.message);
  if (!(a.seconds > 0.2 && a.seconds <= 30))
    return apps::fail(2, cmd, "--seconds must be in (0.2, 30]");
  std::unique_ptr<capture::FrameSource> src;
  capture::SourceOptions so;
  so.paced = false;  // replays and patterns as fast as they come (a camera paces itself)
  base::Status s = capture::open_source(a.source, so, &src);
  if (!s.ok()) return apps::fail(s.exit_code(), cmd, s.message);
  s = src->start();
  if (!s.ok()) return apps::fail(s.exit_code(), cmd, s.message);
  const double fps = src->info().fps > 0 ? src->info().fps : 25;
  const int clip_frames = std::max(3, int(a.seconds * fps + 0.5));
  capture::RecordingWriter w;
  const std::string rec = a.out + "/corpus.mkv";
  std::error_code ec;
  std::filesystem::create_directories(a.out, ec);
  s = w.open(rec, src->info());
  if (!s.ok()) return apps::fail(s.exit_code(), cmd, s.message);
  model::Labels labels;
  labels.scene = "corpus";
  labels.fps = fps;
  int written = 0;
  const auto& st = stimuli();
  for (size_t i = 0; i < st.size(); ++i) {
    for (;;) {
      std::cout << "[" << i + 1 << "/" << st.size() << "] " << st[i].first << ": " << st[i].second;
      if (!a.yes) {
        std::cout << " — press Enter to record (q quits) " << std::flush;
        std::string line;
        if (!std::getline(std::cin, line) || line == "q") goto finish;
      }
      std::cout << "\n  recording " << clip_frames << " frames..." << std::flush;
      std::vector<capture::Frame> clip;
      while (int(clip.size()) < clip_frames) {
        capture::Frame f;
        s = src->next(&f, 2000);
        if (s.is_timeout()) continue;
        if (!s.ok()) {
          w.close();
          return apps::fail(s.is_end() ? 2 : s.exit_code(), cmd,
                            a.source + ": the source ended before stimulus '" + st[i].first +
                                "' (" + s.message + ")");
        }
        clip.push_back(std::move(f));
      }
      std::cout << " done\n";
      if (!a.yes) {
        std::cout << "  Enter keeps it, r records it again, q stops: " << std::flush;
        std::string line;
        if (!std::getline(std::cin, line) || line == "q") goto finish;
        if (line == "r") continue;
      }
      for (const capture::Frame& f : clip) {
        s = w.write(f);
        if (!s.ok()) return apps::fail(1, cmd, s.message);
      }
      labels.segments.push_back(
          {st[i].first, written, written + clip_frames - 1, written + clip_frames / 2});
      written += clip_frames;
      break;
    }
  }
finish:
  src->stop();
  s = w.close();
  if (!s.ok()) return apps::fail(1, cmd, s.message);
  labels.frames = written;
  const std::string lp = a.out + "/corpus.labels.yaml";
  s = model::save_labels(lp, labels);
  if (!s.ok()) return apps::fail(1, cmd, s.message);
  std::cout << "wrote " << rec << " (" << written << " frames, " << labels.segments.size()
            << " stimuli) and " << lp << "\n";
  return labels.segments.size() == st.size() ? 0 : 2;
}

void setup(CLI::App& root, apps::Runner* run_out) {
  auto* c = root.add_subcommand("record-corpus", "Guided capture of the 34 training stimuli");
  auto a = std::make_shared<Args>();
  c->add_option("--source", a->source, "Camera or replay (see `mother record`)")->required();
  c->add_option("--out", a->out, "Output directory (corpus.mkv, corpus.labels.yaml)")->required();
  c->add_option("--seconds", a->seconds, "Clip length per stimulus (default 2)");
  c->add_flag("--yes", a->yes, "Record every stimulus without asking");
  *run_out = [a] { return run(*a); };
}
MOTHER_COMMAND(60, setup);

}  // namespace
