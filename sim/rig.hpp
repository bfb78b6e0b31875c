// sim/rig.hpp — the virtual rig: one camera, a planar mirror at ~45° on the image-right side,
// the split of the frame into a direct and a mirror view, lights, walls and the sensor.
//
//   sim::Rig rig;                       // defaults: 640x480, fx 680, mirror at 45°, d = 450 mm
//   std::string why;
//   if (!rig.check(&why)) die(why);
//   rig.update();                       // derive the mirror plane/rectangle from the options
//   Eigen::Vector3d x_seen = rig.reflect(x_in_camera);   // where the mirror shows x
//   Eigen::Vector2d px;
//   rig.camera.project(x_seen, &px);    // its mirror-view pixel (same K, same distortion)
//
// Geometry (camera frame, OpenCV axes, mm): the mirror plane is n·x = d with unit n pointing from
// the camera toward the mirror and d > 0. `mirror.angle_deg` is the angle between the mirror
// plane and the optical axis (45°: the virtual camera looks at 90° from the real one), the plane
// contains the camera's y axis direction, and n = (cos α, 0, sin α). Reflection:
// x' = (I − 2nnᵀ) x + 2dn (det −1: it swaps handedness, so triangle windings flip). The finite
// mirror is a rectangle in the plane whose inner (image-left) edge is seen at image column
// `mirror.inner_edge_u`; a reflected point is visible only where the ray to it crosses the
// plane inside that rectangle.
//
// No mirror (`mirror.enabled = false`, a scene's `camera: {mirror: false}`): the frame is one
// direct view: update() makes the default split the whole frame and mirror_view empty (w = 0,
// contains() false everywhere); through_mirror() is false, so nothing is seen by reflection.
// reflect() still computes the (unused) plane's reflection: callers that loop over both views
// must ask has_mirror() first.
//
// Pitfalls: call update() after changing any option (check() does not). Lights are fixed in the
// camera frame: turning the head changes its shading.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>

#include "sim/camera.hpp"
#include "sim/room.hpp"
#include "sim/webcam.hpp"

namespace mother::sim {

struct MirrorOptions {
  bool enabled = true;        // false: a plain webcam, no mirror (the whole frame is one view)
  double angle_deg = 45;      // mirror plane vs optical axis, 30..60 (45: 90° between views)
  double distance_mm = 450;   // d of n·x = d, 150..3000: moves the mirror image sideways
  double width_mm = 300;      // rectangle size in the plane (horizontal extent)
  double height_mm = 420;     // vertical extent
  double inner_edge_u = -1;   // image column where the inner edge is seen; <0: W/2 + W/64
  float reflectance = 0.85f;  // 0.5..1: fraction of light a real (silvered glass) mirror returns
  std::array<float, 3> tint{0.93f, 0.97f, 0.95f};  // RGB multiplier of the glass (greenish)
};

// A rectangular view inside the frame, full-frame pixels.
struct ViewRect {
  int x = 0, y = 0, w = 0, h = 0;
  bool contains(double u, double v) const {
    return u >= x - 0.5 && u < x + w - 0.5 && v >= y - 0.5 && v < y + h - 0.5;
  }
};

struct Light {
  std::array<double, 3> direction{0, 0, -1};  // camera frame, from the scene toward the light
  std::array<float, 3> color{1, 1, 1};        // linear RGB
  float intensity = 1;                        // multiplier, 0..4
};

struct Lighting {
  float ambient = 0.22f;  // uniform light from everywhere, 0..1
  Light key{{0.45, -0.55, -0.70}, {1.0f, 0.97f, 0.92f}, 0.80f};    // upper right, warm
  Light fill{{-0.75, -0.15, -0.65}, {0.90f, 0.95f, 1.0f}, 0.35f};  // left, cool, weaker
  float shininess = 24;  // Blinn-Phong exponent, 2..200 (skin ≈ 10..40)
};

struct SensorOptions {
  double noise_sigma = 2.0;     // Gaussian noise, grey levels (0..20); deterministic per seed
  int blur_subframes = 1;       // motion blur: average of N sub-frame renders over the exposure
                                // (1 = off, 2..8)
  double exposure = 1.0;        // linear gain before gamma, 0.2..4 (auto exposure is off)
  double shutter = 0.5;         // exposure time as a fraction of the frame interval (for blur)
  uint32_t fourcc = 0;          // capture::kFourccMJPG (0 means MJPG) or kFourccYUYV
  int jpeg_quality = 85;        // MJPEG quality 10..100
  int supersample = 2;          // anti-aliasing: s×s samples per pixel, 1..4 (cost ∝ s²)
  double optics_blur_px = 0.3;  // the lens's blur before the pixels integrate: Gaussian σ, output
                                // px, 0..2 (0 = a perfect lens; webcams ≈ 0.3..1)

  bool check(std::string* why) const;
};

// Highlights beyond the per-vertex Blinn-Phong lobe (webcam presets; clean: off). Applied per
// pixel to the interpolated specular term s (the lobe of lights.shininess): skin gets
// skin_sheen · s more (oily skin: nose, forehead, cheeks), wet surfaces (triangles with specular
// ≥ 0.3: lips, tongue, teeth, eyes; also the beads' plastic) get wet_gloss · S · (s/S)^wet_power,
// S the lights' total intensity: a sharper, brighter highlight (wet_power 4 ≈ shininess × 4).
// Pitfall: a highlight on the blue lips is white, so it lowers their blueness
// (b − max(r,g))/(r+g+b) where it falls: what real wet lips do to a colour threshold.
struct GlossOptions {
  bool enabled = true;
  float skin_sheen = 1.5f;  // extra skin specular, × the base lobe, 0..10
  float wet_gloss = 0.6f;   // wet highlight strength, 0..3 (0.6: peak ≈ +60 % of the light)
  float wet_power = 4.f;    // sharpness, 1..16
  bool check(std::string* why) const;
};

// The printed target's paper (webcam presets; clean: a perfect flat print).
struct PaperOptions {
  bool enabled = true;
  float texture = 0.035f;         // paper fibre albedo variation, relative, 0..0.2
  float gloss = 0.18f;            // specular strength of the print, 0..1 (0.05: matte)
  float printer_blur_mm = 0.08f;  // toner spread σ, mm, 0..0.5 (laser ≈ 0.05..0.1)
  float bend_mm = 0.2f;           // bow of each label (cylindrical sag at its centre), 0..3
  bool check(std::string* why) const;
};

struct Wall {
  std::array<double, 3> normal{0, 0, -1};  // unit, camera frame, facing the scene
  double offset_mm = -1400;                // plane n·x = offset
  float albedo = 0.45f;                    // mean grey albedo
  float texture = 0.06f;                   // relative albedo variation (0..0.3)
};

struct Rig {
  CameraModel camera;
  double fps = 25;  // frame rate, 1..240
  MirrorOptions mirror;
  ViewRect direct, mirror_view;  // split; w = 0 → default halves (direct left, mirror right)
  Lighting lights;
  SensorOptions sensor;
  Wall back_wall;                                 // seen directly behind the head
  Wall side_wall{{1, 0, 0}, -900, 0.42f, 0.07f};  // left of the head: behind it in the mirror
  // The `camera:` block and the scene's realism (sim/webcam.hpp, sim/room.hpp); the struct
  // defaults are the webcam's; the clean preset turns all four off.
  WebcamOptions webcam;
  RoomOptions room;
  GlossOptions gloss;
  PaperOptions paper;

  bool check(std::string* why) const;
  // Derives the mirror plane and rectangle and the default split. Idempotent.
  void update();
  bool has_mirror() const { return mirror.enabled; }

  // Derived by update().
  Eigen::Vector3d mirror_normal{1, 0, 0};  // n
  double mirror_distance = 1;              // d
  Eigen::Vector3d mirror_center{0, 0, 1};  // rectangle centre in the plane
  Eigen::Vector3d mirror_axis_h{1, 0, 0};  // unit in-plane horizontal (away from the head)
  Eigen::Vector3d mirror_axis_v{0, 1, 0};  // unit in-plane vertical

  Eigen::Vector3d reflect(const Eigen::Vector3d& x) const;
  // 4x4 homogeneous reflection (det of the 3x3 block: −1). Its own inverse.
  Eigen::Matrix4d reflection() const;
  // Where the camera ray toward `x_seen` (a reflected point) crosses the mirror plane; false if
  // it does not cross in front of the camera or crosses outside the rectangle.
  bool through_mirror(const Eigen::Vector3d& x_seen, Eigen::Vector3d* hit = nullptr) const;
  // Virtual camera centre: the reflection of the real one (2dn).
  Eigen::Vector3d virtual_camera_center() const { return 2 * mirror_distance * mirror_normal; }
  uint32_t fourcc() const;
};

}  // namespace mother::sim
