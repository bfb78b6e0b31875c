// sim/scene.hpp — a simulated recording session as a YAML file: rig, speaker, lights, sensor,
// head placement and motion, and the motion script (what the speaker says or holds).
//
//   sim::Scene scene;
//   std::string why;
//   if (!sim::load_scene("fixtures/scenes/apa-ipi-upu.yaml", &scene, &why)) die(why);  // exit 2
//   scene.frames = 10;                        // CLI overrides go straight into the struct
//   sim::ScriptFrame f = scene.script_at(7);  // articulators + phoneme/posture of frame 7
//   Eigen::Matrix4d camera_from_head = scene.camera_from_head(7);
//
// YAML keys (all optional except motion; see fixtures/scenes/*.yaml for complete examples):
//   name, seed, frames, start_us,
//   rig: {size: [W, H], fps, K: [[fx,0,cx],[0,fy,cy],[0,0,1]], dist: [k1,k2,p1,p2,k3],
//         mirror: {angle_deg, distance_mm, width_mm, height_mm, inner_edge_u, reflectance,
//                  tint: [r,g,b]}, split: {direct: [x,y,w,h], mirror: [x,y,w,h]}}
//   speaker: {id, beads_count, seed, bead_diameter_mm, beads, lip_makeup, natural, texture_size,
//             wrinkle_strength}   (id: 0 the base speaker, N > 0 another person, see
//             sim/speaker.hpp; beads_count 20..40; the speaker's habits scale the script)
//     natural: true — a bare face: no beads rendered and the speaker's own lip colour instead of
//             the blue make-up (= beads: false, lip_makeup: false; giving either as true with it
//             is refused). The truth keeps every point: the beads' positions stay points on the
//             face (B01..BK, where the bead centres would be), flagged "beads_visible": false.
//   lights: {ambient, shininess, key: {direction: [x,y,z], color: [r,g,b], intensity},
//            fill: {...}, ramp: {key_intensity: I, first_frame, last_frame}}
//   sensor: {noise_sigma, format: MJPG|YUYV, jpeg_quality, blur_subframes, shutter, exposure,
//            supersample, optics_blur_px}
//   head: {position_mm: [x,y,z], yaw_deg, pitch_deg, roll_deg}   (camera frame; the head
//         faces the camera centre, then these rotations apply; default position (-118, 28, 470),
//         in the image's left half, or (0, 28, 470), centred, without a mirror)
//   head_motion: {scale, rotation_deg: [roll,pitch,yaw], translation_mm: [x,y,z], seed}
//   target: {layout: PATH (relative to the scene file), articulators: {...}}
//   camera: the webcam (sim/webcam.hpp: model, presets; no block = preset webcam)
//     preset: clean | webcam | low_light | motion — clean = today's renders bit for bit (no
//             webcam stage; room, gloss, paper off); other keys override the preset
//     seed (1..2^63, default 1: the fixed pattern of one physical camera across scenes)
//     light_scale (0.02..4, 1: scene light vs the clean render; < 1 darker, noisier)
//     exposure_ms (0.1..1000/fps, 20: brightness ∝ it; longer = more motion blur)
//     gain (1..16, 1: analog gain; brightens, noise with it)
//     ae_drift (0..0.3, 0.04: auto-exposure wander, relative), ae_period_s (1..120 s, 7)
//     flicker_hz (0 | 50 | 60, 0: mains; light at 2× it), flicker_depth (0..1, 0.15)
//     electrons_at_white (100..100000, 2500: fewer = noisier), read_noise_e (0..50 e, 6)
//     prnu (0..0.1, 0.008: per-pixel gain σ), dsnu_e (0..50 e, 2.5: per-pixel offset σ)
//     wb_gain ([r,g,b] 0.5..2, [1.05,1,0.94]: white-balance error)
//     vignetting (0..0.8, 0.28: share of light lost in the corners)
//     defocus_px (0..4 px, 0.55: Gaussian σ, in quadrature with sensor.optics_blur_px)
//     sharpen (0..2, 0.35: ISP unsharp mask; halos, sharpened noise)
//     motion_step_px (0.2..5 px, 0.75: one sub-frame render per this much motion; smaller =
//             smoother blur, slower), max_subframes (1..15, 7; 1 = no motion blur)
//     rolling_shutter_ms (0..1000/fps, 0: readout time, top row first; > 0 costs ≥ 3 renders)
//     jpeg_quality (50..95, 75: overrides sensor.jpeg_quality), format (MJPG | YUYV)
//     mirror (bool, true; any preset): false = a plain webcam, no mirror: the whole frame is one
//             direct view (Scene::remove_mirror: split reset, head centred unless head.position_mm
//             is given; the truth's rig then has "mirror": null and split.mirror null)
//     sensor.noise_sigma and sensor.blur_subframes/shutter only act with the clean preset.
//   room: {enabled, seed, door, shelf, window (bools), window_light (0..3, 0.6), paint: [r,g,b]
//          0..1} — the procedural room behind the speaker (sim/room.hpp); on with webcam presets
//   gloss: {enabled, skin_sheen (0..10, 1.5), wet_gloss (0..3, 0.6), wet_power (1..16, 4)} —
//          highlights on skin and wet lips/teeth/eyes/beads (sim/rig.hpp GlossOptions)
//   paper: {enabled, texture (0..0.2, 0.035), gloss (0..1, 0.18), printer_blur_mm (0..0.5,
//          0.08), bend_mm (0..3, 0.2)} — the printed target's labels (sim/target.hpp)
//   occluder: {first_frame (≥ 0), frames (1..10000, 12), distance_mm (10..200, 40), skin:
//          [r,g,b], enabled} — a hand sweeping across the mouth; truth frames list the points
//          it hides (`hidden`) (sim/occluder.hpp)
//   motion: exactly one of
//     utterance: "_ apa ipi upu _"   (+ tempo)           — sim::parse_utterance
//     phonemes: [[a, 0.2], [p, 0.1], ...]               — explicit durations, seconds
//     postures: [{name, phoneme | utterance + at | articulators: {...}, frames, center,
//                 turn_deg}]   (turn_deg: a head turn over the posture, see Posture)
//
// Pitfalls: head_motion.scale 0 gives a perfectly still head (the corpus scene). Frame times
// are index / fps; the script is sampled at each frame's time (sub-frames for motion blur at
// fractions of the shutter).
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "sim/occluder.hpp"
#include "sim/phonetics.hpp"
#include "sim/rig.hpp"
#include "sim/speaker.hpp"
#include "sim/target.hpp"

namespace mother::sim {

struct HeadMotion {
  double scale = 1;                                   // multiplies all amplitudes; 0 = still
  std::array<double, 3> rotation_deg{1.5, 2.5, 3.0};  // roll (about head x), pitch (y), yaw (z)
  std::array<double, 3> translation_mm{3, 2, 3};      // camera-frame x, y, z
  uint64_t seed = 0;                                  // 0: derived from the scene seed
};

struct Posture {
  std::string name;           // label ("a", "apa")
  std::string phoneme;        // phoneme the truth reports for its frames
  Articulators articulators;  // what the speaker holds
  int frames = 3;
  bool center = true;  // label the central frame
  // Head turn over the posture (an enrolment's slow turn), degrees, -90..90; 0 = none. The yaw
  // goes 0 → +turn_deg → −turn_deg → 0 as one sine period over the posture's frames (+: toward
  // the speaker's left, about the head's z axis through the neck pivot), on top of head.yaw_deg
  // and head_motion.
  double turn_deg = 0;
};

struct LightRamp {
  bool enabled = false;
  float key_intensity = 0.4f;  // key intensity reached at last_frame (from lights.key)
  int first_frame = 0, last_frame = 0;
};

struct ScriptFrame {
  Articulators articulators;
  std::optional<std::string> phoneme;  // null outside speech
  int posture = -1;                    // index into postures, or -1
};

struct Scene {
  std::string name = "scene";
  std::string path;            // file it was read from
  uint64_t seed = 1;           // noise, head motion; the speaker has its own seed
  int frames = 0;              // 0: the script's length
  int64_t start_us = 1000000;  // timestamp of frame 0, µs
  Rig rig;
  SpeakerOptions speaker;
  Lighting lights() const { return rig.lights; }
  LightRamp ramp;
  Eigen::Vector3d head_position_mm{-118, 28, 470};  // head-frame origin, camera frame
  bool head_position_given = false;                 // head.position_mm was in the file
  double head_yaw_deg = 0, head_pitch_deg = -4, head_roll_deg = 0;
  HeadMotion head_motion;
  OccluderOptions occluder;  // `occluder:` (sim/occluder.hpp); off unless given
  bool target = false;
  std::string target_layout;  // resolved path
  TargetLayout layout;
  Articulators target_articulators;  // speaker posture while biting
  // Motion script (one kind).
  std::vector<PhoneSegment> segments;  // utterance / phonemes
  std::string utterance;               // the text of an utterance script (for word labels)
  std::vector<Posture> postures;

  bool check(std::string* why) const;
  // A camera without the mirror (`camera: {mirror: false}`, `mother simulate --no-mirror`): the
  // rig's mirror off, the split reset (the whole frame is the direct view) and, unless the file
  // gave head.position_mm, the head centred in front of the camera (x = 0) where a webcam user
  // sits, instead of the image-left place that leaves the right half to the mirror.
  void remove_mirror();
  // The speaker without beads or make-up (`speaker: {natural: true}`, `--natural`).
  void make_natural() { speaker.beads = speaker.lip_makeup = false; }
  int frame_count() const;
  double frame_time_s(double index) const { return index / rig.fps; }
  ScriptFrame script_at(double index) const;
  Eigen::Matrix4d camera_from_head(double index) const;
  Lighting lights_at(int index) const;
  // First frame index of each posture.
  std::vector<int> posture_starts() const;
};

bool load_scene(const std::string& path, Scene* scene, std::string* why);

}  // namespace mother::sim
