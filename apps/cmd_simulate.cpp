// `mother simulate SCENE.yaml --out FILE.mkv --truth FILE.json ...`: renders a simulated
// recording of the virtual speaker in the virtual rig, with its ground truth (sim/).
// `--speaker N` and `--beads K` override the scene's speaker.id and speaker.beads_count;
// `--natural` takes the beads and the make-up off (speaker.natural), `--no-mirror` the mirror
// (camera.mirror: false: the whole frame is one direct view, the head centred).
#include <climits>
#include <iostream>
#include <memory>
#include <string>

#include "apps/command.hpp"
#include "apps/out_path.hpp"
#include "capture/frame.hpp"
#include "sim/simulate.hpp"

namespace {

struct SimulateArgs {
  std::string scene, out, truth, labels, png, size, format, write_layout;
  int64_t seed = -1;
  double fps = 0, noise = -1, mirror_angle = 0, head_motion = -1;
  int frames = 0, snapshot_frame = -1, threads = 2;
  int64_t speaker = INT64_MIN;  // unset
  int beads = INT_MIN;          // unset
  bool quiet = false;
  bool natural = false, no_mirror = false;
};

int run_simulate(const SimulateArgs& a) {
  using namespace mother;
  const std::string cmd = "simulate";
  if (const ::mother::base::Status out_ok =
          ::mother::apps::check_out_paths({{"--out", a.out}, {"--truth", a.truth}});
      !out_ok.ok())
    return ::mother::apps::fail(out_ok.exit_code(), cmd, out_ok.message);
  if (!a.write_layout.empty()) {
    std::string why;
    if (!sim::save_layout(a.write_layout, sim::TargetLayout::standard(), &why))
      return apps::fail(1, cmd, why);
    if (a.scene.empty()) return 0;
  }
  if (a.scene.empty()) return apps::fail(2, cmd, "no scene file given");
  if (a.out.empty()) return apps::fail(2, cmd, "--out FILE.mkv is required");
  sim::Scene scene;
  std::string why;
  if (!sim::load_scene(a.scene, &scene, &why)) return apps::fail(2, cmd, why);
  // Every option overrides the scene.
  if (a.seed >= 0) scene.seed = uint64_t(a.seed);
  if (!a.size.empty()) {
    int w = 0, h = 0;
    char x = 0;
    if (std::sscanf(a.size.c_str(), "%d%c%d", &w, &x, &h) != 3 || (x != 'x' && x != 'X'))
      return apps::fail(2, cmd, "--size '" + a.size + "': expected WxH, e.g. 640x480");
    const double sx = double(w) / scene.rig.camera.width;
    scene.rig.camera = scene.rig.camera.resized(w, h);
    if (scene.rig.mirror.inner_edge_u >= 0) scene.rig.mirror.inner_edge_u *= sx;
    scene.rig.direct = {};
    scene.rig.mirror_view = {};
  }
  if (a.fps > 0) scene.rig.fps = a.fps;
  if (a.noise >= 0) scene.rig.sensor.noise_sigma = a.noise;
  if (a.mirror_angle > 0) scene.rig.mirror.angle_deg = a.mirror_angle;
  if (a.head_motion >= 0) scene.head_motion.scale = a.head_motion;
  if (!a.format.empty()) {
    scene.rig.sensor.fourcc = capture::fourcc_from_string(a.format);
    if (scene.rig.sensor.fourcc != capture::kFourccMJPG &&
        scene.rig.sensor.fourcc != capture::kFourccYUYV)
      return apps::fail(2, cmd, "--format '" + a.format + "': expected MJPG or YUYV");
  }
  if (a.frames > 0) scene.frames = a.frames;
  if (a.speaker != INT64_MIN) {
    if (a.speaker < 0)
      return apps::fail(2, cmd,
                        "--speaker " + std::to_string(a.speaker) + ": must be >= 0 (speaker.id)");
    scene.speaker.id = a.speaker;
  }
  if (a.beads != INT_MIN) {
    if (a.beads < sim::kMinBeads || a.beads > sim::kMaxBeads)
      return apps::fail(2, cmd,
                        "--beads " + std::to_string(a.beads) + ": not in " +
                            std::to_string(sim::kMinBeads) + ".." + std::to_string(sim::kMaxBeads) +
                            " (speaker.beads_count)");
    scene.speaker.beads_count = a.beads;
  }
  if (a.natural) scene.make_natural();
  if (a.no_mirror) scene.remove_mirror();
  if (!scene.check(&why)) return apps::fail(2, cmd, a.scene + " (with options): " + why);
  sim::SimulateOptions o;
  o.out = a.out;
  o.truth = a.truth;
  o.labels = a.labels;
  o.png = a.png;
  o.snapshot_frame = a.snapshot_frame;
  o.progress = !a.quiet;
  o.threads = a.threads;
  sim::SimulateStats st;
  if (!sim::simulate(scene, o, &st, &why)) return apps::fail(1, cmd, why);
  if (!a.quiet)
    std::cerr << "simulate " << scene.name << ": " << st.frames << " frames, " << st.bytes
              << " bytes in " << st.seconds << " s (" << st.fps << " fps) -> " << a.out << "\n";
  return 0;
}

void setup(CLI::App& root, mother::apps::Runner* run) {
  auto* cmd = root.add_subcommand("simulate", "Render a simulated recording with ground truth");
  auto a = std::make_shared<SimulateArgs>();
  cmd->add_option("scene", a->scene, "Scene file (YAML, see fixtures/scenes/)");
  cmd->add_option("--out", a->out, "Recording to write (.mkv)");
  cmd->add_option("--truth", a->truth, "Truth JSON to write");
  cmd->add_option("--labels", a->labels, "Labels YAML to write (speech scenes)");
  cmd->add_option("--png", a->png, "Snapshot PNG of one frame (direct + mirror)");
  cmd->add_option("--snapshot-frame", a->snapshot_frame,
                  "Frame written by --png (default: middle)");
  cmd->add_option("--seed", a->seed, "Noise / head motion seed (overrides the scene)");
  cmd->add_option("--size", a->size, "Image size WxH (intrinsics scale with it)");
  cmd->add_option("--fps", a->fps, "Frame rate");
  cmd->add_option("--noise", a->noise, "Sensor noise sigma, grey levels");
  cmd->add_option("--mirror-angle", a->mirror_angle, "Mirror angle to the optical axis, degrees");
  cmd->add_option("--head-motion", a->head_motion, "Head motion amplitude scale (0 = still)");
  cmd->add_option("--format", a->format, "MJPG or YUYV");
  cmd->add_option("--frames", a->frames, "Number of frames (default: the script's length)");
  cmd->add_option("--speaker", a->speaker,
                  "Speaker id: 0 the base speaker, N > 0 another person (overrides speaker.id)");
  cmd->add_option("--beads", a->beads, "Number of beads, 20..40 (overrides speaker.beads_count)");
  cmd->add_option("--threads", a->threads, "Render threads (output does not depend on it)")
      ->check(CLI::Range(1, 16));
  cmd->add_option("--write-layout", a->write_layout,
                  "Write the standard bite-plane target layout YAML");
  cmd->add_flag("--natural", a->natural,
                "A bare face: no beads, the speaker's own lip colour (speaker.natural)");
  cmd->add_flag("--no-mirror", a->no_mirror,
                "No mirror: the whole frame is one direct view (camera.mirror: false)");
  cmd->add_flag("--quiet", a->quiet, "No progress line");
  *run = [a] { return run_simulate(*a); };
}
MOTHER_COMMAND(60, setup);

}  // namespace
