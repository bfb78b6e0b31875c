// `mother track --source SPEC --rig rig.yaml --model model.yaml [--method gn|seed] [--out
// track.csv] [--jsonl FILE] [--plot track.png] [--osc [HOST:PORT]] [--mirror] [--truth FILE.json]
// [--labels FILE.yaml] [--report FILE.json] [--realtime] [--rt-priority N] [--smooth]
// [--max-frames N] [--reopen S] [--view [--screenshot PNG] [--close-at-end]] [--training REC
// [--training-points P] [--training-labels L]] [--no-mirror]`:
// analysis-by-synthesis tracking (tracker/) of a live camera, a recording or the fake device.
// --no-mirror: a camera without a mirror (an ordinary webcam): the rig's mirror is dropped
// (calib::Rig::without_mirror: K and dist kept, the whole frame one direct view, nothing split);
// the rig may then also be intrinsics-only (calibrate --intrinsics-only). A monocular rig.yaml
// (`mirror: none`) implies it. The first frame starts from the neutral texture's stored pose
// turned to the middle of the picture (tracker/monocular.hpp; the two-view default triangulates
// it through the mirror), so frame 0 reports `recovered`; depth then comes from the face's size
// in the one view: weaker than with the mirror (docs/notes/natural.md).
// Recordings are replayed as fast as the fit goes, every frame fitted; --realtime paces them like
// a camera (capture thread + latest-wins slot: the tracker drops what it cannot keep up with).
// With --truth (a simulator truth JSON), the report adds the errors against it and the
// reference errors rms_oracle / rms_neutral (paper Fig. 7); with --training (the model's
// training recording and its points), rms_training, the paper's "optimal results on training
// data". Summary table to stdout.
// --view: the avatar window (render/avatar_window.hpp) on the main thread (GLFW needs it), the
// tracker (and, live, the capture) in worker threads feeding it through a render::AvatarFeed:
// the mirrored avatar at the fitted parameters, the camera frame beside it with the fitted mesh
// projected into both views, the six parameter bars, the tracker's fps, RMS and status. q / Esc
// or closing the window stops the tracking cleanly; every output is still written. Without a
// display --view fails at once (exit 2) before any work.
// Latency (apps/track_latency.hpp): with a clock (a camera, or fake:REC --realtime), the report
// has latency_us (arrival → parameters published), osc_latency_us (→ the VMC send, --osc) and
// the stages (slot wait, decode, fit, off-CPU, publish); recordings say why they have none.
// --rt-priority N runs the live capture and tracker threads SCHED_FIFO (other processes then
// cannot delay a frame on a busy machine; the tracker must keep up with the camera, or it
// holds a core); the window stays at normal priority.
// --reopen S (live, default 10): an unplugged camera (ENODEV) is reopened from the same --source
// every 0.5 s for up to S s and the tracking goes on (report: reopens, reopen_lost_s); 0 ends.
// --loop: a recording or the fake device starts again at its end (scripts/soak.sh).
#include <time.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "apps/command.hpp"
#include "apps/out_path.hpp"

#if defined(HAVE_MOTHER_TRACKER)
#include "apps/track_collected.hpp"
#include "apps/track_latency.hpp"
#include "capture/capture_thread.hpp"
#include "model/eval_points.hpp"
#include "model/eval_truth.hpp"
#include "model/points.hpp"
#include "render/avatar_feed.hpp"
#include "render/avatar_mesh_overlay.hpp"
#include "render/avatar_window.hpp"
#include "render/face_mesh.hpp"
#include "render/gl_context.hpp"
#include "render/inputs.hpp"
#include "render/texture.hpp"
#include "speech/track.hpp"
#include "tracker/evaluation.hpp"
#include "tracker/frame_tracker.hpp"
#include "tracker/monocular.hpp"
#include "tracker/plot.hpp"
#include "tracker/segments.hpp"
#include "tracker/tracker_thread.hpp"
#include "tracker/vmc.hpp"
#include "tracker/writers.hpp"

namespace mother::apps {
namespace {

using namespace mother::tracker;

struct TrackCmd {
  std::string source, rig, model, method = "gn", out, jsonl, plot, osc, truth, labels, report;
  std::string screenshot, training, training_points, training_labels;
  std::string seed_target;  // a track CSV: seed stops at its per-frame RMS (time to target)
  bool view = false, mirror = false, realtime = false, smooth = false, quiet = false;
  bool no_mirror = false;  // the camera has no mirror: drop the rig's (monocular tracking)
  bool close_at_end = false;
  int max_frames = 0;
  int rt_priority = 0;  // live: SCHED_FIFO priority of the capture and tracker threads (0: off)
  int view_frames = 0;  // --view: the window closes after this many frames (0: at q)
  // Live: keep reopening an unplugged camera (ENODEV) this long, s (0: end at once).
  double reopen_s = 10;
  bool loop = false;  // replays and the fake device: start again at the end (soaks)
  TrackOptions opt;
};

int run_track(TrackCmd o) {
  const char* cmd = "track";
  if (const ::mother::base::Status out_ok = ::mother::apps::check_out_paths(
          {{"--out", o.out}, {"--plot", o.plot}, {"--report", o.report}});
      !out_ok.ok())
    return ::mother::apps::fail(out_ok.exit_code(), cmd, out_ok.message);
  std::string why;
  if (!parse_method(o.method, &o.opt.method)) return fail(2, cmd, "--method: gn or seed");
  if (!o.seed_target.empty() && o.opt.method != Method::kSeed)
    return fail(2, cmd, "--seed-target needs --method seed");
  o.opt.smooth = o.smooth;
  if (!o.opt.check(&why)) return fail(2, cmd, why);
  if (!o.view && (!o.screenshot.empty() || o.close_at_end || o.view_frames))
    return fail(2, cmd, "--screenshot, --close-at-end and --view-frames need --view");
  if (o.view_frames < 0) return fail(2, cmd, "--view-frames must be >= 0");
  if (o.view && !render::display_available(&why))
    return fail(2, cmd, "--view: " + why + " (or track without --view)");
  if (o.training.empty() && (!o.training_labels.empty() || !o.training_points.empty()))
    return fail(2, cmd, "--training-points and --training-labels need --training REC");
  calib::Rig rig;
  base::Status s;
  if (!(s = calib::Rig::load(o.rig, &rig, /*allow_intrinsics_only=*/o.no_mirror,
                             /*allow_monocular=*/true))
           .ok())
    return fail(2, cmd, s.message);
  if (o.no_mirror && rig.has_mirror()) {
    rig = rig.without_mirror();
    if (!o.quiet)
      std::cerr << "track: --no-mirror: " << o.rig << "'s mirror dropped, the whole "
                << rig.image_size.width << "x" << rig.image_size.height
                << " frame is one direct view\n";
  }
  model::FaceModel model;
  if (s = model::FaceModel::load(o.model, &model); !s.ok()) return fail(2, cmd, s.message);
  render::TextureSet textures;
  if (s = render::TextureSet::load(o.model, &textures); !s.ok())
    return fail(2, cmd, s.message + " (make them with `mother textures`)");
  const render::FaceMesh mesh = render::FaceMesh::from_model(model);
  model::Truth truth;
  const bool have_truth = !o.truth.empty();
  if (have_truth && !(s = model::load_truth(o.truth, &truth)).ok()) return fail(2, cmd, s.message);
  // Evaluation only: the model's bead names follow our convention, the truth's the simulator's;
  // the truth is renamed to ours (matched at the model's mean posture) before any comparison.
  if (have_truth) model::rename_truth_to_model(model, &truth);
  std::vector<PhonemeSegment> segments;
  double label_fps = 25;
  if (!o.labels.empty() && !(s = load_segments(o.labels, &segments, &label_fps)).ok())
    return fail(2, cmd, s.message);
  // The model's training frames (rms_training): the labels' central frames, or the frames the
  // model's postures came from; decoded now so that a bad input fails before any tracking.
  std::vector<render::FramePoints> train_pts;
  std::vector<cv::Mat> train_bgr;
  if (!o.training.empty()) {
    std::map<int, render::FramePoints> all;
    const std::string tp =
        o.training_points.empty() ? model::points_path_of(o.model) : o.training_points;
    if (!(s = render::load_frame_points(tp, &all)).ok()) return fail(2, cmd, s.message);
    std::vector<int> frames;
    if (!o.training_labels.empty()) {
      model::Labels tl;
      if (!(s = model::load_labels(o.training_labels, &tl, false)).ok())
        return fail(s.exit_code(), cmd, s.message);
      for (const model::Segment& g : tl.segments) frames.push_back(g.central_frame());
    } else {
      for (const model::PostureRecord& p : model.postures) frames.push_back(p.frame);
    }
    std::vector<int> used;
    for (int f : frames) {
      auto it = all.find(f);
      if (it == all.end() || !it->second.camera_from_head) continue;  // no points or no pose
      used.push_back(f);
      train_pts.push_back(it->second);
    }
    if (used.empty()) return fail(2, cmd, o.training + ": no training frame with points and pose");
    if (!(s = render::read_frames(o.training, used, &train_bgr)).ok())
      return fail(s.exit_code(), cmd, s.message);
    for (const cv::Mat& m : train_bgr)
      if (m.size() != rig.image_size)
        return fail(2, cmd, o.training + ": frames are not the rig's size");
  }

  capture::SourceOptions so;
  so.paced = o.realtime;
  so.loop = o.loop;
  std::unique_ptr<capture::FrameSource> src;
  if (s = capture::open_source(o.source, so, &src); !s.ok())
    return fail(s.exit_code(), cmd, s.message);
  const capture::SourceInfo info = src->info();
  if (info.width != rig.image_size.width || info.height != rig.image_size.height)
    return fail(2, cmd,
                o.source + ": frames are " + std::to_string(info.width) + "x" +
                    std::to_string(info.height) + ", the rig's " +
                    std::to_string(rig.image_size.width) + "x" +
                    std::to_string(rig.image_size.height));

  std::map<uint64_t, double> seed_targets;  // --seed-target: per sequence, before any output
  if (!o.seed_target.empty()) {
    speech::Track tt;
    if (s = speech::load_track_csv(o.seed_target, &tt); !s.ok())
      return fail(2, cmd, "--seed-target: " + s.message);
    for (const speech::TrackRow& r : tt.rows)
      if (!r.lost() && r.rms > 0) seed_targets[uint64_t(r.sequence)] = r.rms;
    if (seed_targets.empty())
      return fail(2, cmd, "--seed-target " + o.seed_target + ": no tracked row with an RMS");
  }
  FrameTracker ft(model, mesh, textures, rig, o.opt);
  // Without a mirror the training pose cannot be triangulated (FrameTracker's default start):
  // the neutral texture's stored pose turned to the middle of the picture instead
  // (tracker/monocular.hpp), the first frame still re-initialised from it (reset: face
  // detection, candidates, settling), so it reports `recovered` rather than `tracking`.
  Eigen::Isometry3d start;
  if (!rig.has_mirror() && !textures.textures.empty() &&
      monocular_start_pose(textures.textures[0], &start)) {
    ft.set_initial_pose(start);
    ft.reset();
  }
  CsvWriter csv;
  JsonlWriter jsonl;
  VmcSender vmc;
  if (!o.out.empty() && !(s = csv.open(o.out)).ok()) return fail(1, cmd, s.message);
  if (!o.jsonl.empty() && !(s = jsonl.open(o.jsonl)).ok()) return fail(1, cmd, s.message);
  if (!o.osc.empty() && !(s = vmc.open(o.osc, o.mirror)).ok()) return fail(2, cmd, s.message);
  // Reference errors at the true pose, on a one-level fitter of its own (finest samples).
  TrackOptions eo = o.opt;
  eo.method = Method::kSeed;
  std::unique_ptr<FrameFitter> eval;
  if (have_truth || !train_pts.empty())
    eval = std::make_unique<FrameFitter>(model, mesh, textures, rig, eo);

  // The live view: the tracker thread publishes into the feed, the window (main thread) draws.
  render::AvatarFeed feed;
  std::unique_ptr<render::MeshOverlay> mesh_overlay;
  if (o.view) mesh_overlay = std::make_unique<render::MeshOverlay>(mesh, rig);
  render::AvatarUpdate upd;
  double view_fps = 0;
  std::chrono::steady_clock::time_point last_pub;

  Collected c;
  TrackerThread trk(&ft);
  if (!seed_targets.empty()) trk.set_seed_targets(std::move(seed_targets));
  // --realtime paces a recording like a camera (so.paced): the fake device then stamps arrivals.
  const LatencyClock lclock = latency_clock_for(info.kind, o.realtime);
  if (info.kind == "fake" && lclock.clock >= 0) {
    // The paced fake stamps its delivery time (like a driver): the outputs keep the
    // recording's timestamps, the latency uses the delivery time.
    std::map<uint64_t, int64_t> recorded;
    if (s = recorded_timestamps(o.source, &recorded); !s.ok())
      return fail(s.exit_code(), cmd, s.message);
    trk.set_published_timestamps(std::move(recorded));
  }
  trk.set_on_exit([&] { feed.close(); });
  TrackerThread::Consumer consumer = [&](const TrackResult& r, const cv::Mat& bgr) {
    csv.write(r);
    jsonl.write(r);
    if (!o.osc.empty()) {
      vmc.send(r);
      trk.mark_sent();  // osc_latency_us: arrival → the bundle handed to the socket
    }
    if (o.view) {
      const auto now = std::chrono::steady_clock::now();
      const double dt = std::chrono::duration<double>(now - last_pub).count();
      if (!c.t.empty() && dt > 0) view_fps = view_fps == 0 ? 1 / dt : 0.9 * view_fps + 0.1 / dt;
      last_pub = now;
      upd.sequence = r.sequence;
      upd.timestamp_us = r.timestamp_us;
      upd.params = r.params;
      upd.camera_from_head = r.camera_from_head;
      upd.pose_valid = r.status != TrackStatus::kLost;
      // The recycled update's frame is ours alone (the window uploaded it before handing it
      // back); a Mat shared with anyone else is dropped rather than overwritten.
      if (upd.camera_bgr.u && upd.camera_bgr.u->refcount > 1) upd.camera_bgr.release();
      bgr.copyTo(upd.camera_bgr);
      mesh_overlay->fill(r.params, r.camera_from_head, &upd);
      upd.fps = view_fps;
      upd.rms = r.rms;
      upd.status = status_name(r.status);
      feed.push(&upd);
    }
    if (!o.quiet && r.frame % 25 == 0)
      std::cerr << "track: frame " << r.frame << " rms " << std::fixed << std::setprecision(2)
                << r.rms << " " << status_name(r.status) << "\n";
    if (c.prev_tracking && r.status == TrackStatus::kTracking) c.add_tracking_fit(r.fit_cpu_us);
    c.prev_tracking = r.status != TrackStatus::kLost;
    if (!c.take()) return;
    c.t.push_back(double(r.timestamp_us) * 1e-6);
    c.rms.push_back(r.rms);
    c.jaw.push_back(r.params[model::kJawOpening]);
    c.pro.push_back(r.params[model::kLipProtrusion]);
    c.clo.push_back(r.params[model::kLipClosing]);
    c.lost.push_back(r.status == TrackStatus::kLost);
    c.fit_us.push_back(r.fit_us);
    c.fit_cpu_us.push_back(r.fit_cpu_us);
    c.decode_cpu_us.push_back(r.decode_cpu_us);
    c.decode_us.push_back(r.decode_us);
    const model::TruthFrame* tf = have_truth ? truth.frame(int(r.sequence)) : nullptr;
    if (tf) {
      const TruthErrors e = truth_errors(model, r.params, r.camera_from_head, *tf);
      c.pts.push_back(e.points_rmse_mm);
      c.pts_beads.push_back(e.beads_rmse_mm), c.pts_lips.push_back(e.lips_rmse_mm);
      c.pts_teeth.push_back(e.teeth_rmse_mm), c.pts_shape.push_back(e.shape_rmse_mm);
      c.rot.push_back(e.rot_err_deg);
      c.trans.push_back(e.trans_err_mm);
      eval->set_frame(bgr);
      FitState os = oracle_state(model, *tf), ns = neutral_state(*tf);
      c.oracle.push_back(eval->evaluate(&os, true).rms);
      const TruthErrors eo = truth_errors(model, os.params, os.camera_from_head, *tf);
      c.pts_oracle.push_back(eo.points_rmse_mm);
      c.ora_beads.push_back(eo.beads_rmse_mm), c.ora_lips.push_back(eo.lips_rmse_mm);
      c.ora_teeth.push_back(eo.teeth_rmse_mm), c.ora_shape.push_back(eo.shape_rmse_mm);
      c.neutral.push_back(eval->evaluate(&ns, true).rms);
    } else if (have_truth) {
      for (auto* v : {&c.pts, &c.pts_beads, &c.pts_lips, &c.pts_teeth, &c.pts_shape, &c.pts_oracle,
                      &c.ora_beads, &c.ora_lips, &c.ora_teeth, &c.ora_shape, &c.rot, &c.trans,
                      &c.oracle, &c.neutral})
        v->push_back(NAN);
    }
  };
  trk.set_consumer(consumer);

  std::string view_error;
  auto run_window = [&] {  // main thread; returns when the user quits (or the feed ends)
    render::AvatarWindowOptions wo;
    wo.textures = textures.textures.size() >= 5 && o.opt.textures > 1 ? 5 : 1;
    wo.screenshot = o.screenshot;
    wo.screenshot_on_exit = !o.screenshot.empty();
    wo.quit_when_feed_closes = o.close_at_end;
    wo.frames = o.view_frames;
    wo.title = "mother track: " + o.source;
    render::AvatarWindowStats ws;
    const base::Status w = render::run_avatar_window(model, textures, wo, nullptr, &feed, &ws);
    if (!w.ok()) view_error = w.message;
    for (const std::string& f : ws.screenshots) std::cerr << "track: wrote " << f << "\n";
    trk.stop();  // the window is gone: end the tracking after the current frame
  };

  const auto t0 = std::chrono::steady_clock::now();
  capture::CaptureStats cap_stats;
  const bool replay = !o.realtime && (info.kind == "file" || info.kind == "fake");
  base::Status end;
  int rt_granted = 0;  // the SCHED_FIFO priority the live threads got
  if (replay) {
    if (s = src->start(); !s.ok()) return fail(s.exit_code(), cmd, s.message);
    trk.start_replay(src.get(), uint64_t(o.max_frames));
    if (o.view) run_window();
    trk.join();
    src->stop();
    end = trk.status();
  } else {
    const int clock = lclock.clock;
    capture::LatestSlot<capture::Frame> slot;
    capture::CaptureThreadOptions co;
    co.reopen_s = o.reopen_s;
    if (!co.check(&why)) return fail(2, cmd, "--reopen: " + why);
    capture::CaptureThread cap(std::move(src), &slot, co);
    // Unplugged: the same spec opened again; the first frame back is re-initialised (from the
    // face detection, not the estimate of before) and starts the sequence count afresh.
    cap.set_reopener([&](std::unique_ptr<capture::FrameSource>* out) {
      return capture::open_source(o.source, so, out);
    });
    cap.set_reopen_hook([&] { trk.request_reset(); });
    // --rt-priority: the capture and tracker threads inherit SCHED_FIFO from this thread while
    // it starts them; the window (this thread, its GL threads) stays at normal priority.
    if (o.rt_priority > 0) {
      if (const base::Status p = set_thread_rt_priority(o.rt_priority); p.ok())
        rt_granted = o.rt_priority;
      else
        std::cerr << "track: --rt-priority: " << p.message << "; normal priority\n";
    }
    if (s = cap.start(); !s.ok()) return fail(s.exit_code(), cmd, s.message);
    trk.start_live(&slot, clock, uint64_t(o.max_frames));
    if (rt_granted) set_thread_rt_priority(0);
    if (o.view) run_window();
    trk.join();
    cap.stop();
    cap_stats = cap.stats();
    end = cap.status();
    if (end.ok()) end = trk.status();
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (s = csv.close(); !s.ok()) return fail(1, cmd, s.message);
  if (s = jsonl.close(); !s.ok()) return fail(1, cmd, s.message);
  const TrackerThreadStats st = trk.stats();
  if (!end.ok() && !end.is_end()) std::cerr << "track: " << end.message << "\n";

  if (!view_error.empty()) std::cerr << "track: --view: " << view_error << "\n";
  std::vector<double> train_rms;
  if (!train_pts.empty()) train_rms = training_rms(eval.get(), model, train_bgr, train_pts);
  const Summary rms = summarise(c.rms), fit = summarise(c.fit_us), dec = summarise(c.decode_us);
  nlohmann::json rep;
  rep["source"] = o.source;
  rep["method"] = method_name(o.opt.method);
  rep["monocular"] = !rig.has_mirror();  // one direct view (--no-mirror or a 'mirror: none' rig)
  rep["frames"] = st.fitted;
  rep["ms_per_frame"] = {{"median", fit.median / 1000}, {"p95", fit.p95 / 1000}};
  rep["fps"] = wall_s > 0 ? double(st.fitted) / wall_s : 0;
  rep["fit_fps"] = fit.mean > 0 ? 1e6 / fit.mean : 0;
  // One core's rate on the tracked frames (see Collected), CPU clock.
  const Summary fit_trk = summarise(c.fit_tracking_cpu_us), fit_cpu = summarise(c.fit_cpu_us);
  const Summary dec_cpu = summarise(c.decode_cpu_us);
  rep["fit_fps_tracking"] = fit_trk.mean > 0 ? 1e6 / fit_trk.mean : 0;
  rep["dropped"] = st.dropped;
  rep["rt_priority"] = rt_granted;
  add_latency_report(trk.latency(), st, lclock, !o.osc.empty(), !replay, cap_stats, &rep);
  if (!replay) {  // an unplugged camera opened again (--reopen), and the time without frames
    rep["reopens"] = cap_stats.reopens;
    rep["reopen_lost_s"] = cap_stats.reopen_lost_s;
    rep["tracker_resets"] = st.resets;  // one per reopen: the first frame back re-initialised
  }
  rep["decode_failed"] = st.decode_failed;
  rep["lost_frames"] = st.lost_frames;
  rep["lost"] = st.lost_frames;
  rep["rms"] = {{"mean", rms.mean}, {"std", rms.std}};
  rep["timings_us"] = {{"fit_median", fit.median},
                       {"fit_p95", fit.p95},
                       {"fit_mean", fit.mean},
                       {"fit_cpu_median", fit_cpu.median},
                       {"fit_cpu_mean", fit_cpu.mean},
                       {"fit_cpu_tracking_mean", fit_trk.mean},
                       {"fit_cpu_tracking_frames", double(fit_trk.count)},
                       {"decode_cpu_median", dec_cpu.median},
                       {"decode_median", dec.median},
                       {"decode_mean", dec.mean}};
  if (have_truth) {
    const Summary p = summarise(c.pts), r = summarise(c.rot), t = summarise(c.trans);
    const Summary ora = summarise(c.oracle), neu = summarise(c.neutral);
    rep["points_rmse_mm"] = p.mean;
    // The same by kind of point, and without the head pose's share (TruthErrors).
    rep["points_rmse_mm_by_kind"] = {{"beads", summarise(c.pts_beads).mean},
                                     {"lips", summarise(c.pts_lips).mean},
                                     {"incisors", summarise(c.pts_teeth).mean},
                                     {"shape", summarise(c.pts_shape).mean}};
    // The oracle's: the model fitted to the true points at the true pose — what this model can
    // reach at best on these frames (its measurement and its 6 parameters' limits).
    rep["points_rmse_mm_oracle"] = summarise(c.pts_oracle).mean;
    rep["points_rmse_mm_oracle_by_kind"] = {{"beads", summarise(c.ora_beads).mean},
                                            {"lips", summarise(c.ora_lips).mean},
                                            {"incisors", summarise(c.ora_teeth).mean},
                                            {"shape", summarise(c.ora_shape).mean}};
    rep["head_rot_err_deg"] = r.mean;
    rep["head_trans_err_mm"] = t.mean;
    rep["head_rot_err_deg_max"] = r.max;
    rep["head_trans_err_mm_max"] = t.max;
    rep["rms_oracle"] = ora.mean;  // means over the frames, like rms/mean
    rep["rms_oracle_std"] = ora.std;
    rep["rms_neutral"] = neu.mean;
    rep["rms_neutral_std"] = neu.std;
    rep["rms_over_oracle"] = ora.mean > 0 ? rms.mean / ora.mean : 0;
  }
  if (!train_rms.empty()) {
    const Summary tr = summarise(train_rms);
    rep["rms_training"] = tr.mean;  // the paper's 10: resynthesis of the training frames
    rep["rms_training_std"] = tr.std;
    rep["training_frames"] = tr.count;
  }
  if (!o.report.empty()) {
    std::ofstream f(o.report);
    f << rep.dump(2) << "\n";
    if (!f) return fail(1, cmd, o.report + ": cannot write");
  }
  if (!o.plot.empty()) {
    PlotSeries ps;
    ps.time_s = c.t;
    if (!ps.time_s.empty()) {
      const double t0s = ps.time_s.front();
      for (double& v : ps.time_s) v -= t0s;
    }
    ps.rms = c.rms, ps.rms_oracle = c.oracle, ps.rms_neutral = c.neutral;
    ps.jaw_opening = c.jaw, ps.lip_protrusion = c.pro, ps.lip_closing = c.clo, ps.lost = c.lost;
    for (const PhonemeSegment& g : segments)
      ps.segments.push_back({g.name, g.first_frame / label_fps, (g.last_frame + 1) / label_fps});
    ps.title = o.source + " (" + method_name(o.opt.method) + ")";
    if (!cv::imwrite(o.plot, draw_track_plot(ps))) return fail(1, cmd, o.plot + ": cannot write");
  }
  std::cout << std::fixed << std::setprecision(2) << "track " << method_name(o.opt.method) << ": "
            << st.fitted << " frames, " << st.lost_frames << " lost, " << st.dropped
            << " dropped\n  rms " << rms.mean << " ± " << rms.std;
  if (have_truth)
    std::cout << " (oracle " << rep["rms_oracle"].get<double>() << ", neutral "
              << rep["rms_neutral"].get<double>() << ")\n  points "
              << rep["points_rmse_mm"].get<double>() << " mm, head "
              << rep["head_rot_err_deg"].get<double>() << " deg, "
              << rep["head_trans_err_mm"].get<double>() << " mm";
  if (rep.contains("rms_training"))
    std::cout << "\n  training resynthesis rms " << rep["rms_training"].get<double>() << " over "
              << rep["training_frames"].get<int>() << " frames";
  std::cout << "\n  fit " << fit.median / 1000 << " ms median, " << fit.mean / 1000 << " ms mean ("
            << std::setprecision(0) << rep["fit_fps"].get<double>() << " fps), decode "
            << std::setprecision(2) << dec.median / 1000 << " ms\n  one core (CPU clock): fit "
            << fit_cpu.median / 1000 << " ms median, tracked frames " << fit_trk.mean / 1000
            << " ms mean (" << std::setprecision(0) << rep["fit_fps_tracking"].get<double>()
            << " fps) = " << std::setprecision(2)
            << (dec_cpu.median > 0 ? fit_trk.mean / dec_cpu.median : 0) << " x decode "
            << dec_cpu.median / 1000 << " ms\n";
  if (rep["latency_us"].is_object()) {
    const nlohmann::json& l = rep["latency_us"];
    const nlohmann::json& t = rep["latency_tracking_us"];
    std::cout << "  latency (arrival → published): p50 " << l["p50"].get<double>() / 1000
              << " ms, p99 " << l["p99"].get<double>() / 1000 << " ms, max "
              << l["max"].get<double>() / 1000 << " ms; tracking p99 "
              << t["p99"].get<double>() / 1000 << " ms, " << st.dropped_tracking
              << " dropped while tracking\n";
  }
  if (!end.ok() && !end.is_end()) return end.exit_code();
  if (!view_error.empty()) return 2;  // the window could not open (no usable GL display)
  return 0;
}

void setup(CLI::App& root, Runner* run) {
  auto* c = root.add_subcommand("track", "Track the six parameters and the head pose per frame");
  auto o = std::make_shared<TrackCmd>();
  c->add_option("--source", o->source, "SPEC: /dev/videoN, file:REC.mkv, fake:REC.mkv?faults=…")
      ->required();
  c->add_option("--rig", o->rig, "rig.yaml (mother calibrate)")->required();
  c->add_option("--model", o->model, "model.yaml (mother build-model) with its textures")
      ->required();
  c->add_option("--method", o->method, "gn (Gauss–Newton, default) or seed (the paper's)");
  c->add_option("--out", o->out, "CSV of the per-frame results");
  c->add_option("--jsonl", o->jsonl, "JSON lines of the per-frame results");
  c->add_option("--plot", o->plot, "PNG like the paper's Figure 7");
  c->add_flag("--view", o->view,
              "Show the avatar window live: the mirrored avatar beside the camera view with the "
              "fitted mesh (q quits and still writes the outputs)");
  c->add_option("--screenshot", o->screenshot, "--view: PNG of the window's last frame on exit");
  c->add_flag("--close-at-end", o->close_at_end,
              "--view: close the window when the tracking ends (default: keep the last frame)");
  c->add_option("--view-frames", o->view_frames,
                "--view: close the window after N frames, as if q were pressed (tests)");
  c->add_option("--training", o->training,
                "The model's training recording (.mkv): rms_training in the report");
  c->add_option("--training-points", o->training_points,
                "Its points.json (default: the model's own, <model>.points.json)");
  c->add_option("--training-labels", o->training_labels,
                "Its labels YAML: the segments' central frames (default: the model's postures)");
  c->add_option("--osc", o->osc, "VMC over OSC to HOST:PORT")
      ->expected(0, 1)
      ->default_str("127.0.0.1:39539");
  c->add_flag("--mirror", o->mirror, "VMC: the avatar mirrors the speaker");
  c->add_flag("--no-mirror", o->no_mirror,
              "The camera has no mirror (a webcam): drop the rig's mirror (K and dist kept) and "
              "fit the whole frame as one direct view; implied by a rig.yaml with 'mirror: none'");
  c->add_option("--truth", o->truth,
                "Evaluation only: the simulator's truth JSON; adds errors against it and "
                "reference errors to the report (the track itself does not change)");
  c->add_option("--labels", o->labels, "Labels YAML: phoneme segments on the plot");
  c->add_option("--report", o->report, "Report JSON");
  c->add_flag("--realtime", o->realtime, "Pace recordings like a camera (drops frames)");
  c->add_flag("--smooth", o->smooth, "Smooth the published results (off: raw fit)");
  c->add_option("--max-frames", o->max_frames, "Stop after N fitted frames (0: all)");
  c->add_option("--reopen", o->reopen_s,
                "Live: when the camera is unplugged (ENODEV), keep reopening the same --source "
                "for up to this many seconds, every 0.5 s, and go on tracking (0: end)")
      ->check(CLI::Range(0.0, 3600.0));
  c->add_flag("--loop", o->loop,
              "Recordings and the fake device: start again at the end (a camera that never "
              "ends, for soaks; stop with --max-frames)");
  c->add_option("--rt-priority", o->rt_priority,
                "Live: run the capture and tracker threads SCHED_FIFO at this priority (1..99; "
                "needs CAP_SYS_NICE; 0: normal): no other process delays a frame")
      ->check(CLI::Range(0, 99));
  c->add_option("--seed-target", o->seed_target,
                "seed: stop each frame as soon as its RMS reaches this track CSV's RMS for the "
                "same frame (seed's time to reach another run's error)");
  c->add_option("--levels", o->opt.levels, "Gauss–Newton pyramid levels (1..5)");
  c->add_option("--articulated-weight", o->opt.articulated_weight,
                "gn: weight of the moving face's samples against the rigid face's (0, 1]");
  c->add_option("--facing-power", o->opt.facing_power,
                "gn: weigh samples by max(0, n·d)^P, grazing ones less (0: off)")
      ->check(CLI::Range(0.0, 8.0));
  const std::map<std::string, tracker::Illumination> illum{
      {"gain", tracker::Illumination::kGainOffset},
      {"gradient", tracker::Illumination::kImageGradient},
      {"normals", tracker::Illumination::kNormals}};
  c->add_option("--illumination", o->opt.illumination,
                "Per-view light model: gain (gain + offset, default), gradient (plus a gain "
                "gradient across the view: uneven light, ~1.6x the fit time), normals (plus "
                "first-order shading)")
      ->transform(CLI::CheckedTransformer(illum, CLI::ignore_case));
  c->add_option("--textures", o->opt.textures, "Textures blended (1..5)");
  c->add_option("--spacing", o->opt.sample_spacing_px, "Finest sample spacing, pixels");
  c->add_option("--iterations", o->opt.max_iterations, "Gauss–Newton iterations per level");
  c->add_option("--finest-iterations", o->opt.finest_iterations,
                "gn: iterations on the finest level (the costliest)");
  c->add_option("--huber", o->opt.huber_delta,
                "gn: Huber threshold on a residual, grey levels (large: plain least squares)");
  c->add_option(
      "--param-prior", o->opt.param_prior,
      "gn: weight of the zero-mean prior on the six parameters at the coarse levels (0: none)");
  c->add_option(
      "--param-prior-finest", o->opt.param_prior_finest,
      "gn: the same prior at the finest pyramid level (default 0.1; < 0: as --param-prior)");
  c->add_option("--gn-restart", o->opt.gn_restart_ratio,
                "gn: descend again when a frame's RMS ends above this x the last's (0: off)");
  c->add_flag("--quiet", o->quiet, "No progress on stderr");
  *run = [o, c] {
    TrackCmd a = *o;
    if (c->count("--osc") && a.osc.empty()) a.osc = "127.0.0.1:39539";
    return run_track(a);
  };
}

MOTHER_COMMAND(60, setup);

}  // namespace
}  // namespace mother::apps
#endif
