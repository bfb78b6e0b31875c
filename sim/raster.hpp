// sim/raster.hpp — the simulator's own software rasteriser: z-buffered triangles with
// perspective-correct interpolation, Gouraud lighting (Lambert + Blinn-Phong, per-vertex) times
// a bilinear texture, back-face culling and near-plane clipping; plus a tiny two-thread pool.
//
//   sim::WorkerPool pool(2);
//   sim::RasterView view{.width = 1400, .height = 1060, .fx = 1360, ...};   // ideal pinhole
//   sim::RasterPass pass;
//   pass.begin(view, view_from_world, /*mirrored=*/false, eye_in_world, lights, &pool);
//   pass.add(mesh, world_from_mesh, /*id=*/2);      // vertex stage + triangle setup
//   sim::FrameBuffer fb; fb.resize(view.width, view.height);
//   fb.clear_rows(0, fb.height);                     // or initialise depth/id yourself
//   pass.raster(&fb, 0, fb.height);                  // any split of rows gives the same bytes
//
// Coordinates: OpenCV camera axes; pixel centres at integer coordinates. "World" is the real
// camera frame: shading always happens there (lights are fixed in it), while projection uses
// view_from_world, which for the mirror pass is the reflection (det −1: `mirrored` flips the
// culling test so front faces stay front faces).
//
// Pitfalls: the frame buffer stores BGR (OpenCV order) linear colour; Mesh colours are RGB and
// are swapped here. Depth is stored as 1/z (0 = nothing drawn; larger = nearer). raster() may be
// called concurrently for disjoint row ranges; every pixel's value is computed from scratch per
// row, so the result does not depend on how rows are split between threads.
#pragma once

#include <Eigen/Core>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "sim/mesh.hpp"
#include "sim/rig.hpp"

namespace mother::sim {

// Runs n tasks on `threads` threads (the caller is one of them). Tasks are picked dynamically;
// callers must make each task's output independent of which thread runs it.
class WorkerPool {
 public:
  explicit WorkerPool(int threads = 2);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;
  void run(int tasks, const std::function<void(int)>& fn);
  int threads() const { return int(workers_.size()) + 1; }

 private:
  void loop();
  void work();
  std::vector<std::thread> workers_;
  std::mutex mu_;
  std::condition_variable cv_start_, cv_done_;
  const std::function<void(int)>* fn_ = nullptr;
  int tasks_ = 0;
  std::atomic<int> next_{0};
  int busy_ = 0;
  uint64_t generation_ = 0;
  bool quit_ = false;
};

struct RasterView {
  int width = 0, height = 0;              // render target size, pixels
  double fx = 1, fy = 1, cx = 0, cy = 0;  // ideal pinhole intrinsics of the target
  float near_mm = 5;                      // near clipping plane (view z)
  int clip_x0 = 0, clip_x1 = 1 << 30;     // columns [x0, x1) that may be written
};

struct FrameBuffer {
  int width = 0, height = 0;
  std::vector<float> color;  // 3 per pixel, BGR linear
  std::vector<float> inv_z;  // 1 / view depth (mm⁻¹); 0 = empty
  std::vector<uint8_t> id;   // what covers the pixel (0 = nothing)
  void resize(int w, int h);
  void clear_rows(int y0, int y1);  // inv_z = 0, id = 0 (colour left as is)
};

class RasterPass {
 public:
  // Starts a pass; `eye_in_world` is where the (real or virtual) eye sits, for specular.
  void begin(const RasterView& view, const Eigen::Matrix4d& view_from_world, bool mirrored,
             const Eigen::Vector3d& eye_in_world, const Lighting& lights, WorkerPool* pool);
  // Extra highlights for this pass (rig.hpp GlossOptions; begin() turns them off): skin
  // (specular < 0.3) gets sheen × its specular term more; wet surfaces (≥ 0.3) get
  // wet · S · (s/S)^power per channel, s the interpolated specular term, S the lights' total.
  void set_gloss(float sheen, float wet, float power);
  // Transforms, lights and sets up the triangles of `mesh` (drawn in the order added).
  void add(const Mesh& mesh, const Eigen::Matrix4d& world_from_mesh, uint8_t id);
  // Rasterises every added triangle into rows [y0, y1) of fb (fb sized to the view).
  void raster(FrameBuffer* fb, int y0, int y1) const;
  size_t triangles() const { return tris_.size(); }

  static constexpr int kAttr = 8;  // B G R diffuse·albedo, B G R specular, u, v
  struct Vert {
    float x, y, iz;  // screen position, 1/z
    float a[kAttr];  // attributes / z
  };
  struct Tri {
    Vert v[3];
    int ymin, ymax, xmin, xmax;
    float spec;          // specular strength
    const cv::Mat* tex;  // or null
    uint8_t id;
  };

 private:
  struct ViewVert {
    Eigen::Vector3f p;  // view position
    float attr[kAttr];  // un-divided attributes
  };
  void setup(const ViewVert* v[3], float spec, const cv::Mat* tex, uint8_t id, Tri* out, int* n);
  Vert project(const ViewVert& v) const;

  RasterView view_;
  Eigen::Matrix4f view_from_world_;
  bool mirrored_ = false;
  Eigen::Vector3f eye_;
  Lighting lights_;
  bool gloss_ = false;
  float sheen_ = 0, wet_ = 0, wet_power_ = 1, spec_total_ = 1;
  WorkerPool* pool_ = nullptr;
  std::vector<ViewVert> verts_;
  std::vector<Tri> scratch_;  // 2 slots per source triangle (near-plane split)
  std::vector<uint8_t> counts_;
  std::vector<Tri> tris_;
};

}  // namespace mother::sim
