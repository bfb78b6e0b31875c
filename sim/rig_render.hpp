// sim/rig_render.hpp — renders one camera frame of the virtual rig: the direct pass, the mirror
// pass (the scene seen by the reflected virtual camera), the composite through the finite
// mirror, anti-aliasing, the lens distortion warp, gamma and sensor noise.
//
//   sim::RigRenderer r(rig);                     // precomputes maps (rig.update() done inside)
//   std::vector<sim::SceneObject> objs = {{&head_mesh, camera_from_head, sim::kIdHead}};
//   r.begin_frame();
//   r.accumulate(objs, rig.lights, 1.0);         // or several sub-frames for motion blur
//   cv::Mat bgr;                                  // 8-bit BGR, rig.camera size; reused
//   r.finish(seed, frame_index, &bgr);
//   bool seen = r.visible_direct(x_in_camera, 1.0);     // against the last accumulate()
//
// How: both passes are rendered into an *ideal* (undistorted) supersampled pinhole image that
// is slightly wider than the real field of view, blurred there by the lens (a Gaussian of
// sensor.optics_blur_px, default 0.3 px). The sensor then integrates each output pixel
// over its own square: s × s sub-samples spread over the output pixel are each mapped through
// undistort (a per-pixel centre and Jacobian, precomputed) into the supersampled ideal image and
// read there bilinearly, in linear light; only then is the sensor's sRGB response applied
// (interpolating encoded values would blur each edge asymmetrically by its sub-pixel phase: a
// pose-dependent corner bias no camera has). So a point projected with K and the distortion
// lands exactly where the image shows it. Why not box-filter the ideal image and resample it:
// each pixel's aperture would follow its phase in the ideal grid and shift the mirror view's
// corners by hundredths of a px, which the calibration's one-camera mirror model cannot absorb
// (docs/notes/sim.md).
// Composite: where the mirror rectangle is the nearest thing seen directly, the pixel shows the
// mirror pass × reflectance × tint; elsewhere the direct pass; where nothing was drawn, a
// lightly textured grey wall (back wall directly, side wall in the mirror). Without a mirror
// (Rig::has_mirror() false) there is no mirror rectangle: the direct pass only, over the whole
// frame, and visible_mirror() is false for every point.
//
// Camera and room: with rig.webcam.enabled (every preset but `clean`) finish() hands the linear
// image to sim::WebcamSensor (noise, fixed pattern, exposure drift, flicker, white balance,
// vignetting, sharpening) after a lens blur of σ = √(optics_blur_px² + defocus_px²); with
// rig.room.enabled the walls are sim::Room's (door, shelf, window) instead of flat grey; with
// rig.gloss.enabled the raster passes add skin sheen and wet highlights. With all off (clean)
// the code path and bytes are exactly today's.
//
// Pitfalls: output is deterministic for a given (seed, frame) whatever the thread count: work is
// split by rows and every row is computed from scratch. The renderer keeps pointers to nothing
// after accumulate() returns, except the depth buffers used by visible_*().
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "sim/mesh.hpp"
#include "sim/raster.hpp"
#include "sim/rig.hpp"

namespace mother::sim {

inline constexpr uint8_t kIdNothing = 0;
inline constexpr uint8_t kIdMirror = 1;
inline constexpr uint8_t kIdHead = 2;
inline constexpr uint8_t kIdTarget = 3;
inline constexpr uint8_t kIdHand = 4;  // the occluder (sim/occluder.hpp)

struct SceneObject {
  const Mesh* mesh = nullptr;
  Eigen::Matrix4d camera_from_mesh = Eigen::Matrix4d::Identity();
  uint8_t id = kIdHead;
};

class RigRenderer {
 public:
  explicit RigRenderer(const Rig& rig, int threads = 2);
  ~RigRenderer();

  void begin_frame();
  // Renders the objects and adds weight × the linear composite to the frame accumulator.
  void accumulate(const std::vector<SceneObject>& objects, const Lighting& lights, float weight);
  // The same with a weight per output row (a rolling shutter: rows see different instants);
  // row_weight(v) for v in [0, H) (fractional rows: the ideal image's rows mapped without the
  // distortion, which moves rows by < 2 px at the corners).
  void accumulate_rows(const std::vector<SceneObject>& objects, const Lighting& lights,
                       const std::function<float(double)>& row_weight);
  // Gamma, distortion warp and noise (σ = rig.sensor.noise_sigma, from (seed, frame)).
  void finish(uint64_t seed, uint64_t frame, cv::Mat* bgr);

  // Visibility tests against the depth buffers of the last accumulate(): the point (camera
  // frame, mm) must be the nearest surface within tol_mm along its pixel's ray. For the mirror,
  // pass the *unreflected* point: it is reflected here and must be seen through the rectangle,
  // which itself must not be hidden by something in front of it.
  bool visible_direct(const Eigen::Vector3d& x_in_camera, double tol_mm) const;
  bool visible_mirror(const Eigen::Vector3d& x_in_camera, double tol_mm) const;
  // True when, at the point's pixel in that view, the nearest surface is object `id` and it lies
  // in front of the point (by more than tol_mm): the point is hidden by that object.
  bool covered_by(const Eigen::Vector3d& x_in_camera, uint8_t id, bool mirror_view,
                  double tol_mm) const;

  const Rig& rig() const { return rig_; }
  int ideal_width() const { return iw_; }
  int ideal_height() const { return ih_; }
  int supersample() const { return ss_; }

 private:
  struct Impl;
  void init_room();    // sim/rig_render_webcam.cpp
  void init_webcam();  // sim/rig_render_webcam.cpp
  void finish_webcam(uint64_t seed, uint64_t frame, cv::Mat* bgr);
  Rig rig_;
  int ss_ = 2, iw_ = 0, ih_ = 0;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mother::sim
