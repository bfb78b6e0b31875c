// `mother learn-coartic TRACKS… --labels LABELS… --out coartic.yaml [--plot DIR]`: learns
// Öhman's coarticulation model (speech/coartic.hpp) from tracked VCV sequences.
// TRACKS are `mother track` CSVs; --write-tracks DIR saves them again as tracker CSVs. Labels
// pair with tracks
// in order (one labels file may serve every track). Missing vowel targets are filled from the
// model's postures when --model is given. --plot DIR writes Figure 8 per consonant
// (DIR/fig8-<c>.png; S is written as "sh").
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <opencv2/imgcodecs.hpp>

#include "apps/command.hpp"
#include "apps/out_path.hpp"
#include "speech/coartic.hpp"
#include "speech/plot.hpp"

namespace {

using namespace mother;

struct Args {
  std::vector<std::string> tracks, labels;
  std::string out, plot, model, write_tracks;
  double window_s = 0.4;
};

std::string stem(const std::string& path) { return std::filesystem::path(path).stem().string(); }

int run(const Args& a) {
  const std::string cmd = "learn-coartic";
  if (const ::mother::base::Status out_ok =
          ::mother::apps::check_out_paths({{"--out", a.out}, {"--plot", a.plot}});
      !out_ok.ok())
    return ::mother::apps::fail(out_ok.exit_code(), cmd, out_ok.message);
  if (a.labels.size() != 1 && a.labels.size() != a.tracks.size())
    return apps::fail(2, cmd,
                      "give one --labels per track (" + std::to_string(a.tracks.size()) +
                          " tracks, " + std::to_string(a.labels.size()) + " labels)");
  model::FaceModel m;
  const bool have_model = !a.model.empty();
  if (have_model) {
    base::Status s = model::FaceModel::load(a.model, &m);
    if (!s.ok()) return apps::fail(s.exit_code(), cmd, s.message);
  }
  std::vector<speech::LabelledTrack> in;
  for (size_t i = 0; i < a.tracks.size(); ++i) {
    speech::LabelledTrack lt;
    lt.name = a.tracks[i];
    base::Status s =
        speech::load_speech_labels(a.labels.size() == 1 ? a.labels[0] : a.labels[i], &lt.labels);
    if (!s.ok()) return apps::fail(s.exit_code(), cmd, s.message);
    s = speech::load_track_csv(a.tracks[i], &lt.track);
    if (!s.ok()) return apps::fail(s.exit_code(), cmd, s.message);
    std::printf("%s: %zu frames, %zu segments\n", a.tracks[i].c_str(), lt.track.rows.size(),
                lt.labels.segments.size());
    if (!a.write_tracks.empty()) {
      std::filesystem::create_directories(a.write_tracks);
      const std::string p = a.write_tracks + "/" + stem(stem(a.tracks[i])) + ".track.csv";
      s = speech::save_track_csv(p, lt.track);
      if (!s.ok()) return apps::fail(s.exit_code(), cmd, s.message);
      std::printf("  wrote %s\n", p.c_str());
    }
    in.push_back(std::move(lt));
  }
  speech::LearnOptions opt;
  opt.window_s = a.window_s;
  speech::Coartic co;
  speech::LearnReport rep;
  std::string why;
  if (!speech::learn_coartic(in, opt, &co, &rep, &why)) return apps::fail(2, cmd, why);
  for (const std::string& n : rep.notes) std::printf("note: %s\n", n.c_str());
  if (have_model) speech::fill_vowels_from_model(m, &co);
  std::printf("%zu VCV tokens; vowel targets:", rep.tokens.size());
  for (const auto& [v, t] : co.vowels) std::printf(" %s(%d)", v.c_str(), t.count);
  std::printf("\n%-3s %-10s %9s  w per parameter (", "c", "tokens", "offset_ms");
  for (const std::string& n : model::parameter_names()) std::printf(" %s", n.c_str());
  std::printf(")\n");
  for (const auto& [c, cm] : co.consonants) {
    std::string toks;
    for (const std::string& t : cm.tokens) toks += (toks.empty() ? "" : ",") + t;
    std::printf("%-3s %-10s %9.0f ", c.c_str(), toks.c_str(), cm.offset_s * 1e3);
    for (int x = 0; x < model::kParams; ++x) std::printf(" %5.2f", cm.w[x]);
    std::printf("   c:");
    for (int x = 0; x < model::kParams; ++x) std::printf(" %5.2f", cm.c[x]);
    std::printf("\n");
  }
  base::Status s = speech::save_coartic(a.out, co);
  if (!s.ok()) return apps::fail(s.exit_code(), cmd, s.message);
  std::printf("wrote %s\n", a.out.c_str());
  if (!a.plot.empty()) {
    std::filesystem::create_directories(a.plot);
    for (const auto& [c, cm] : co.consonants) {
      const std::string p = a.plot + "/fig8-" + (c == "S" ? std::string("sh") : c) + ".png";
      if (!cv::imwrite(p, speech::figure8(co, rep.tokens, c)))
        return apps::fail(1, cmd, p + ": cannot write the PNG");
      std::printf("wrote %s\n", p.c_str());
    }
  }
  return 0;
}

void setup(CLI::App& root, apps::Runner* run_fn) {
  auto a = std::make_shared<Args>();
  auto* c = root.add_subcommand("learn-coartic",
                                "Learn Öhman's coarticulation model from tracked VCV sequences");
  c->add_option("tracks", a->tracks, "Tracks: `mother track` CSVs")->required();
  c->add_option("--labels", a->labels, "Labels YAML per track (phoneme segments), or one for all")
      ->required();
  c->add_option("--out", a->out, "coartic.yaml to write")->required();
  c->add_option("--plot", a->plot, "Directory for Figure 8 per consonant (fig8-<c>.png)");
  c->add_option("--model", a->model, "model.yaml: to fill missing vowel targets");
  c->add_option("--write-tracks", a->write_tracks, "Save the (oracle) tracks as CSVs in this dir");
  c->add_option("--window", a->window_s, "Emergence window around the maximum, s")
      ->check(CLI::Range(0.05, 2.0));
  *run_fn = [a] { return run(*a); };
}

MOTHER_COMMAND(80, setup);

}  // namespace
