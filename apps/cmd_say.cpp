// `mother say "TEXT" --model model.yaml --coartic coartic.yaml --out say.mp4 [--wav say.wav]
//  [--params say.csv] [--plot say.png] [--compare track.csv --compare-labels L.yaml]
//  [--report say.json] [--view [--view-frames N --view-screenshot PNG]]`:
// text → espeak-ng (audio + phoneme events) → Öhman trajectories (speech/generate.hpp) → a 25-fps
// video with the voice muxed in, the parameters as a tracker CSV, the paper's Figure 9, and with
// --compare the figures against a track (a `mother track` CSV)
// aligned on the phoneme events (speech/evaluate.hpp).
// The video is the textured talking head (render/offscreen.hpp: OpenGL with a display, e.g.
// `xvfb-run -a`, else the CPU synthesis) when the model has textures (`mother textures`), else
// the model's mesh drawn front and profile (model/draw.hpp) with the current phone and parameter
// bars. --view plays it in the avatar window (render/avatar_window.hpp; needs textures and a
// display; silent: the audio is in the video and the WAV), in real time until the user quits
// (q, Esc); --view-frames N renders N frames as fast as possible and returns (tests), and
// --view-screenshot saves the last one.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "apps/command.hpp"
#include "apps/out_path.hpp"
#include "model/draw.hpp"
#include "speech/evaluate.hpp"
#include "speech/plot.hpp"
#if HAVE_MOTHER_RENDER
#include "render/avatar_params.hpp"
#include "render/avatar_window.hpp"
#include "render/offscreen.hpp"
#include "render/texture.hpp"
#include "render/video_writer.hpp"
#endif

namespace {

using namespace mother;

struct Args {
  std::string text, model, coartic, out, wav, params, plot, compare, compare_labels, report;
  std::string voice = "fr";
  int rate = 150;
  double fps = 25;
  bool view = false, no_textures = false;
  int view_frames = 0;          // > 0: the window quits after this many frames (tests, demos)
  std::string view_screenshot;  // PNG of the window's last frame (with view_frames > 0)
};

// One video frame: front and profile mesh (640×320) over a caption band with parameter bars.
cv::Mat draw_frame(const model::FaceModel& m, const model::Params& p, const std::string& phone,
                   double t, double px_per_mm, const Eigen::Vector3d& centre) {
  cv::Mat img(480, 640, CV_8UC3, cv::Scalar(255, 255, 255));
  const model::PointSet pts = m.points(p);
  cv::Mat front =
      model::draw_mesh(m.topology, pts, model::OrthoView::kFront, 320, px_per_mm, centre);
  cv::Mat prof =
      model::draw_mesh(m.topology, pts, model::OrthoView::kProfile, 320, px_per_mm, centre);
  if (front.type() == CV_8UC3 && front.rows == 320 && front.cols == 320)
    front.copyTo(img(cv::Rect(0, 0, 320, 320)));
  if (prof.type() == CV_8UC3 && prof.rows == 320 && prof.cols == 320)
    prof.copyTo(img(cv::Rect(320, 0, 320, 320)));
  char buf[64];
  std::snprintf(buf, sizeof buf, "t = %.2f s   [%s]", t, phone.c_str());
  cv::putText(img, buf, {12, 345}, cv::FONT_HERSHEY_SIMPLEX, 0.6, {0, 0, 0}, 1, cv::LINE_AA);
  for (int x = 0; x < model::kParams; ++x) {
    const int y = 362 + x * 19, mid = 420;
    cv::putText(img, model::parameter_names()[x], {12, y + 12}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
                {0, 0, 0}, 1, cv::LINE_AA);
    const int len = int(std::clamp(p[x], -3.0, 3.0) / 3.0 * 190);
    cv::rectangle(img, {std::min(mid, mid + len), y}, {std::max(mid, mid + len), y + 13},
                  {160, 90, 20}, cv::FILLED);
    cv::line(img, {mid, y - 2}, {mid, y + 15}, {0, 0, 0});
  }
  return img;
}

std::string phone_at(const std::vector<speech::Phone>& ph, double t) {
  for (const speech::Phone& p : ph)
    if (t >= p.start_s && t < p.end_s) return p.espeak;
  return "_";
}

int run(const Args& a) {
  const std::string cmd = "say";
  if (const ::mother::base::Status out_ok =
          ::mother::apps::check_out_paths({{"--out", a.out},
                                           {"--wav", a.wav},
                                           {"--params", a.params},
                                           {"--plot", a.plot},
                                           {"--report", a.report}});
      !out_ok.ok())
    return ::mother::apps::fail(out_ok.exit_code(), cmd, out_ok.message);
  model::FaceModel m;
  base::Status s = model::FaceModel::load(a.model, &m);
  if (!s.ok()) return apps::fail(s.exit_code(), cmd, s.message);
  speech::Coartic co;
  s = speech::load_coartic(a.coartic, &co);
  if (!s.ok()) return apps::fail(s.exit_code(), cmd, s.message);
  speech::fill_vowels_from_model(m, &co);

  speech::FrontEndOptions fo;
  fo.voice = a.voice, fo.rate_wpm = a.rate;
  speech::Utterance u;
  const bool long_text = a.text.size() > 120;
  int last_pct = -1;
  s = speech::synthesize(a.text, fo, &u, [&](double f) {
    const int pct = int(f * 100);
    if (long_text && pct / 10 != last_pct / 10) std::fprintf(stderr, "say: speech %d %%\n", pct);
    last_pct = pct;
  });
  if (!s.ok()) return apps::fail(s.exit_code(), cmd, s.message);
  for (const std::string& w : u.warnings) std::fprintf(stderr, "say: warning: %s\n", w.c_str());
  // Silence up to a whole number of video frames: the video's last frame lasts 1/fps, so the
  // audio then ends with it (ffprobe: same duration) instead of up to one frame earlier.
  {
    const double frames = std::ceil(u.duration_s() * a.fps - 1e-9);
    u.samples.resize(size_t(std::llround(frames / a.fps * u.sample_rate)), 0);
  }
  std::printf("phones:");
  for (const speech::Phone& p : u.phones) std::printf(" %s", p.category.c_str());
  std::printf("\n%.2f s of speech at %d Hz\n", u.duration_s(), u.sample_rate);

  speech::GenerateOptions go;
  go.aperture = speech::lip_aperture_model(m);
  speech::Synthesis syn;
  std::string why;
  if (!speech::generate(co, u.phones, speech::frame_times(u.duration_s(), a.fps), go, &syn, &why))
    return apps::fail(2, cmd, why);
  for (const std::string& w : syn.warnings) std::fprintf(stderr, "say: warning: %s\n", w.c_str());

  nlohmann::json rep;
  rep["text"] = a.text, rep["duration_s"] = u.duration_s(), rep["frames"] = syn.t.size();
  std::vector<speech::ClosureCheck> cl;
  std::vector<speech::LabiodentalCheck> lab;
  speech::articulation_checks(m, co, u.phones, go, &cl, &lab);
  for (const auto& c : cl) {
    std::printf("[p] at %.3f s: aperture %.2f mm (vocalic %.2f mm): %.1f %% of full closure\n", c.t,
                c.aperture_mm, c.vocalic_aperture_mm, 100 * c.fraction);
    rep["closures"].push_back({{"t", c.t},
                               {"aperture_mm", c.aperture_mm},
                               {"vocalic_aperture_mm", c.vocalic_aperture_mm},
                               {"fraction", c.fraction}});
  }
  for (const auto& l : lab) {
    std::printf(
        "[f] at %.3f s: lower lip raised %.2f mm above the vocalic gesture, %.2f mm from "
        "the upper incisors\n",
        l.t, l.raise_mm, l.lip_to_teeth_mm);
    rep["labiodentals"].push_back(
        {{"t", l.t}, {"raise_mm", l.raise_mm}, {"lip_to_teeth_mm", l.lip_to_teeth_mm}});
  }

  std::vector<std::string> wrote;
  if (!a.wav.empty()) {
    s = speech::write_wav(a.wav, u.samples, u.sample_rate);
    if (!s.ok()) return apps::fail(s.exit_code(), cmd, s.message);
    wrote.push_back(a.wav);
  }
  if (!a.params.empty()) {
    speech::Track t;
    t.fps = a.fps;
    for (size_t i = 0; i < syn.t.size(); ++i) {
      speech::TrackRow r;
      r.frame = r.sequence = int64_t(i);
      r.timestamp_us = int64_t(std::llround(syn.t[i] * 1e6));
      r.params = syn.final[i];
      t.rows.push_back(r);
    }
    s = speech::save_track_csv(a.params, t, &m);
    if (!s.ok()) return apps::fail(s.exit_code(), cmd, s.message);
    wrote.push_back(a.params);
  }

  std::vector<double> ref_t;
  std::vector<model::Params> ref_p;
  if (!a.compare.empty()) {
    model::Labels labels;
    if (!a.compare_labels.empty()) {
      s = speech::load_speech_labels(a.compare_labels, &labels);
      if (!s.ok()) return apps::fail(s.exit_code(), cmd, s.message);
    }
    speech::Track ref;
    s = speech::load_track_csv(a.compare, &ref);
    if (!s.ok()) return apps::fail(s.exit_code(), cmd, s.message);
    if (a.compare_labels.empty()) {
      std::fprintf(stderr, "say: no --compare-labels: plotting %s unaligned\n", a.compare.c_str());
      for (const auto& r : ref.rows)
        ref_t.push_back(r.sequence / ref.fps), ref_p.push_back(r.params);
    } else {
      speech::Comparison c;
      if (!speech::compare(m, co, u.phones, ref, labels, go, {}, &c, &why))
        return apps::fail(2, cmd, a.compare + ": " + why);
      ref_t = c.t_syn, ref_p = c.reference;
      std::printf("against %s: %d frames, %d of %d/%d phoneme events matched\n", a.compare.c_str(),
                  c.frames, c.matched, c.ref_landmarks, c.syn_landmarks);
      std::printf("%-16s %10s %10s %12s %12s\n", "parameter", "rms_final", "corr_final",
                  "rms_vocalic", "corr_vocalic");
      for (int x = 0; x < model::kParams; ++x) {
        std::printf("%-16s %10.3f %10.3f %12.3f %12.3f\n", model::parameter_names()[x].c_str(),
                    c.final[x].rms, c.final[x].corr, c.vocalic[x].rms, c.vocalic[x].corr);
        rep["compare"][model::parameter_names()[x]] = {{"rms_final", c.final[x].rms},
                                                       {"corr_final", c.final[x].corr},
                                                       {"rms_vocalic", c.vocalic[x].rms},
                                                       {"corr_vocalic", c.vocalic[x].corr}};
      }
      rep["compare_frames"] = c.frames, rep["compare_matched"] = c.matched;
    }
  }
  if (!a.plot.empty()) {
    const bool have_ref = !ref_t.empty();
    if (!cv::imwrite(
            a.plot, speech::figure9(syn, have_ref ? &ref_t : nullptr, have_ref ? &ref_p : nullptr)))
      return apps::fail(1, cmd, a.plot + ": cannot write the PNG");
    wrote.push_back(a.plot);
  }
#if HAVE_MOTHER_RENDER
  std::vector<render::ParamSample> seq;
  for (size_t i = 0; i < syn.t.size(); ++i) {
    render::ParamSample p;
    p.frame = int64_t(i), p.sequence = i, p.timestamp_us = int64_t(std::llround(syn.t[i] * 1e6));
    p.params = syn.final[i];
    seq.push_back(p);
  }
  render::TextureSet textures;
  const bool textured = !a.no_textures && render::TextureSet::load(a.model, &textures).ok() &&
                        !textures.textures.empty();
  if (!a.out.empty() && textured) {
    std::unique_ptr<render::OffscreenRenderer> r;
    s = render::OffscreenRenderer::create(m, textures, {}, &r);
    if (!s.ok()) return apps::fail(s.exit_code(), cmd, s.message);
    std::fprintf(stderr, "say: rendering %zu frames with %s\n", seq.size(), r->backend().c_str());
    s = render::render_video(*r, seq, a.fps, u.samples, u.sample_rate, a.out);
    if (!s.ok()) return apps::fail(s.exit_code(), cmd, s.message);
    wrote.push_back(a.out);
  } else if (!a.out.empty()) {
    std::fprintf(stderr, "say: %s has no textures (`mother textures`): drawing the mesh\n",
                 a.model.c_str());
    render::VideoOptions vo;
    vo.fps = a.fps, vo.audio_sample_rate = u.sample_rate;
    render::VideoWriter vw;
    s = vw.open(a.out, 640, 480, vo);
    if (s.ok()) s = vw.write_audio(u.samples.data(), u.samples.size());
    const model::PointSet mean = m.points(model::Params::Zero());
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (int i = model::kFirstLip; i < model::kFirstLip + model::kLipPoints; ++i)
      centre += mean.x[i] / model::kLipPoints;
    for (size_t i = 0; i < syn.t.size() && s.ok(); ++i) {
      s = vw.write(
          draw_frame(m, syn.final[i], phone_at(u.phones, syn.t[i]), syn.t[i], 2.4, centre));
      if (syn.t.size() > 250 && i % 125 == 0)
        std::fprintf(stderr, "say: video frame %zu/%zu\n", i, syn.t.size());
    }
    if (s.ok()) s = vw.close();
    if (!s.ok()) return apps::fail(s.exit_code(), cmd, s.message);
    wrote.push_back(a.out);
  }
  if (a.view) {
    if (!textured)
      return apps::fail(2, cmd,
                        a.model +
                            " has no textures: the avatar window needs them "
                            "(`mother textures`)");
    render::AvatarWindowOptions w;
    w.loop = false;
    w.title = "mother say";
    w.frames = a.view_frames;
    w.screenshot = a.view_screenshot;
    render::AvatarWindowStats st;
    s = render::run_avatar_window(m, textures, w, &seq, nullptr, &st);
    if (!s.ok()) return apps::fail(2, cmd, s.message);
    std::printf("avatar window: %d frames in %.2f s (%s)\n", st.frames, st.seconds,
                st.backend.c_str());
    for (const std::string& f : st.screenshots) wrote.push_back(f);
  }
#else
  if (!a.out.empty() || a.view)
    return apps::fail(1, cmd, "this build has no render library: no video, no --view");
#endif
  if (!a.report.empty()) {
    std::ofstream f(a.report);
    f << rep.dump(2) << "\n";
    if (!f) return apps::fail(1, cmd, a.report + ": cannot write");
    wrote.push_back(a.report);
  }
  for (const std::string& w : wrote) std::printf("wrote %s\n", w.c_str());
  return 0;
}

void setup(CLI::App& root, apps::Runner* run_fn) {
  auto a = std::make_shared<Args>();
  auto* c = root.add_subcommand("say", "Text to visual speech with audio (espeak-ng + Öhman)");
  c->add_option("text", a->text, "French text to say")->required();
  c->add_option("--model", a->model, "model.yaml")->required();
  c->add_option("--coartic", a->coartic, "coartic.yaml (mother learn-coartic)")->required();
  c->add_option("--out", a->out, "Video to write (.mp4, 25 fps, with the audio)");
  c->add_option("--wav", a->wav, "Audio to write (16-bit mono WAV)");
  c->add_option("--params", a->params, "Parameters to write (tracker CSV columns)");
  c->add_option("--plot", a->plot, "Figure 9 PNG (vocalic, final and, with --compare, tracked)");
  c->add_option("--compare", a->compare, "Track to compare with: a `mother track` CSV");
  c->add_option("--compare-labels", a->compare_labels, "Its labels YAML: align on phoneme events");
  c->add_option("--report", a->report, "JSON with the checks and comparison figures");
  c->add_option("--voice", a->voice, "espeak-ng voice");
  c->add_option("--rate", a->rate, "Speaking rate, words per minute")->check(CLI::Range(80, 450));
  c->add_option("--fps", a->fps, "Video and CSV frame rate")->check(CLI::Range(5.0, 100.0));
  c->add_flag("--view", a->view, "Play it in the avatar window");
  c->add_option("--view-frames", a->view_frames,
                "--view: quit after N frames, rendered as fast as possible (0: play once)")
      ->check(CLI::Range(0, 100000));
  c->add_option("--view-screenshot", a->view_screenshot,
                "--view with --view-frames: PNG of the last frame");
  c->add_flag("--no-textures", a->no_textures, "Video of the mesh drawing, even with textures");
  *run_fn = [a] { return run(*a); };
}

MOTHER_COMMAND(81, setup);

}  // namespace
