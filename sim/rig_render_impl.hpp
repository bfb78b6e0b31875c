// sim/rig_render_impl.hpp — RigRenderer's private state, shared by sim/rig_render.cpp (the
// clean pipeline) and sim/rig_render_webcam.cpp (room, exposure rows, webcam sensor). Not for
// use outside those two files.
#pragma once

#include <memory>
#include <vector>

#include "sim/raster.hpp"
#include "sim/rig_render.hpp"
#include "sim/webcam.hpp"

namespace mother::sim {

struct RigRenderer::Impl {
  WorkerPool pool;
  explicit Impl(int threads) : pool(threads) {}
  RasterView view;        // supersampled ideal pinhole
  double ox = 0, oy = 0;  // ideal image origin in real-camera pixel units
  FrameBuffer direct, mirror;
  std::vector<float> init_iz;  // direct pass initial depth: the mirror where it is seen
  std::vector<uint8_t> init_id;
  int mx0 = 0, mx1 = 0, my0 = 0, my1 = 0;       // mirror bounding box, supersampled pixels
  std::vector<float> back_albedo, side_albedo;  // per ideal (1x) pixel
  std::vector<float> acc;  // linear BGR accumulator, supersampled ideal image (ws × hs)
  // Per output pixel: where its centre falls in the supersampled ideal image and the local
  // Jacobian of that map (supersampled px per output px), so its s × s sensor sub-samples are
  // placed *in the output pixel* and then mapped: {x, y, dx/du, dx/dv, dy/du, dy/dv}.
  std::vector<float> map;
  std::vector<uint16_t> lut;   // linear → 8.8 sRGB
  std::vector<int32_t> noise;  // σ N(0,1) × 256
  RasterPass pass_d, pass_m;
  cv::Vec3f tint;  // BGR reflectance × tint
  // Webcam path (sim/rig_render_webcam.cpp); empty / null with the clean preset.
  std::vector<float> row_weight;  // per supersampled row, for accumulate_rows(); empty = uniform
  std::vector<float> room_back, room_side;            // BGR albedo per ideal (1x) pixel
  std::vector<float> room_back_emit, room_side_emit;  // BGR emitted light per ideal pixel
  std::vector<float> lin;                             // linear BGR output image (W × H × 3)
  std::unique_ptr<WebcamSensor> sensor;
};

}  // namespace mother::sim
