// RigRenderer's webcam path: the procedural room's walls, per-row exposure weights, occluder
// coverage, and finish() through sim::WebcamSensor. The clean path is in sim/rig_render.cpp.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "sim/rig_render_impl.hpp"
#include "sim/room.hpp"

namespace mother::sim {

void RigRenderer::init_room() {
  Impl& m = *impl_;
  const CameraModel& cam = rig_.camera;
  const Eigen::Vector3d nb(rig_.back_wall.normal[0], rig_.back_wall.normal[1],
                           rig_.back_wall.normal[2]);
  const Eigen::Vector3d ns(rig_.side_wall.normal[0], rig_.side_wall.normal[1],
                           rig_.side_wall.normal[2]);
  const Eigen::Matrix3d Rm = rig_.reflection().topLeftCorner<3, 3>();
  const size_t n = size_t(iw_) * ih_;
  // Wall coordinates of every ideal pixel (NaN: the wall is not behind it), then the extents the
  // camera really sees of each (the back wall outside the mirror, the side wall through it).
  std::vector<Eigen::Vector2d> back(n, Eigen::Vector2d::Constant(NAN)), side = back;
  WallBounds bb{1e9, -1e9, 1e9, -1e9}, sb = bb;
  const int ws = m.view.width;
  for (int y = 0; y < ih_; ++y)
    for (int x = 0; x < iw_; ++x) {
      const size_t i = size_t(y) * iw_ + x;
      const bool in_mirror = m.init_id[size_t(y * ss_) * ws + x * ss_] == kIdMirror;
      const Eigen::Vector3d ray((x + m.ox - cam.cx) / cam.fx, (y + m.oy - cam.cy) / cam.fy, 1);
      double den = nb.dot(ray);
      if (std::abs(den) > 1e-9) {
        const Eigen::Vector3d p = ray * (rig_.back_wall.offset_mm / den);
        back[i] = {p.x(), p.y()};
        if (!in_mirror)
          bb = {std::min(bb.a0, p.x()), std::max(bb.a1, p.x()), std::min(bb.y0, p.y()),
                std::max(bb.y1, p.y())};
      }
      den = ns.dot(Rm * ray);
      const double num =
          rig_.side_wall.offset_mm - 2 * rig_.mirror_distance * ns.dot(rig_.mirror_normal);
      if (std::abs(den) > 1e-9 && num / den > 0) {
        const Eigen::Vector3d p = rig_.reflect(ray * (num / den));
        side[i] = {p.z(), p.y()};
        if (in_mirror)
          sb = {std::min(sb.a0, p.z()), std::max(sb.a1, p.z()), std::min(sb.y0, p.y()),
                std::max(sb.y1, p.y())};
      }
    }
  if (!(bb.a1 > bb.a0)) bb = WallBounds{};
  if (!(sb.a1 > sb.a0)) sb = WallBounds{};
  const Room room(rig_.room, bb, sb);
  m.room_back.assign(3 * n, 0.f);
  m.room_side.assign(3 * n, 0.f);
  m.room_back_emit.assign(3 * n, 0.f);
  m.room_side_emit.assign(3 * n, 0.f);
  m.pool.run(ih_, [&](int y) {
    for (int x = 0; x < iw_; ++x) {
      const size_t i = size_t(y) * iw_ + x;
      if (!std::isnan(back[i].x())) {
        const RoomSample r = room.back(back[i].x(), back[i].y());
        for (int c = 0; c < 3; ++c)
          m.room_back[3 * i + c] = r.albedo[2 - c], m.room_back_emit[3 * i + c] = r.emission[2 - c];
      }
      if (!std::isnan(side[i].x())) {
        const RoomSample r = room.side(side[i].x(), side[i].y());
        for (int c = 0; c < 3; ++c)
          m.room_side[3 * i + c] = r.albedo[2 - c], m.room_side_emit[3 * i + c] = r.emission[2 - c];
      }
    }
  });
}

void RigRenderer::init_webcam() {
  Impl& m = *impl_;
  const CameraModel& cam = rig_.camera;
  m.sensor =
      std::make_unique<WebcamSensor>(rig_.webcam, cam.width, cam.height, cam.cx, cam.cy, rig_.fps);
  m.lin.assign(size_t(cam.width) * cam.height * 3, 0.f);
}

void RigRenderer::accumulate_rows(const std::vector<SceneObject>& objects, const Lighting& lights,
                                  const std::function<float(double)>& row_weight) {
  Impl& m = *impl_;
  const int hs = m.view.height;
  m.row_weight.resize(hs);
  // Supersampled row → output row (the ideal image's rows; distortion left out).
  for (int y = 0; y < hs; ++y) m.row_weight[y] = row_weight((y + 0.5) / ss_ - 0.5 + m.oy);
  accumulate(objects, lights, 0.f);
  m.row_weight.clear();
}

bool RigRenderer::covered_by(const Eigen::Vector3d& x_in_camera, uint8_t id, bool mirror_view,
                             double tol) const {
  const Impl& m = *impl_;
  const Eigen::Vector3d x = mirror_view ? rig_.reflect(x_in_camera) : x_in_camera;
  if (!(x.z() > m.view.near_mm)) return false;
  const double us = m.view.fx * x.x() / x.z() + m.view.cx,
               vs = m.view.fy * x.y() / x.z() + m.view.cy;
  const int xi = int(std::floor(us)), yi = int(std::floor(vs));
  bool covered = false;
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) {
      const int xx = xi + i, yy = yi + j;
      if (xx < 0 || yy < 0 || xx >= m.view.width || yy >= m.view.height) continue;
      const size_t q = size_t(yy) * m.view.width + xx;
      const FrameBuffer& fb = mirror_view ? m.mirror : m.direct;
      if (mirror_view && m.direct.id[q] != kIdMirror) continue;
      const float iz = fb.inv_z[q];
      if (fb.id[q] == id && iz > 0 && 1.0 / iz < x.z() - tol) covered = true;
    }
  return covered;
}

void RigRenderer::finish_webcam(uint64_t seed, uint64_t frame, cv::Mat* bgr) {
  Impl& m = *impl_;
  const int s = ss_, ws = m.view.width, hs = m.view.height;
  const int W = rig_.camera.width, H = rig_.camera.height;
  // Lens blur and the fixed-focus lens's defocus, one Gaussian (they add in quadrature).
  const double sigma = std::hypot(rig_.sensor.optics_blur_px, rig_.webcam.defocus_px);
  if (sigma > 0) {
    cv::Mat a(hs, ws, CV_32FC3, m.acc.data());
    cv::GaussianBlur(a, a, cv::Size(), s * sigma, 0, cv::BORDER_REPLICATE);
  }
  // The pixels integrate their own squares (as in finish()), into linear light.
  const float gain = float(rig_.sensor.exposure) / float(s * s);
  float off[4];
  for (int i = 0; i < s; ++i) off[i] = (i + 0.5f) / s - 0.5f;
  const int rows_per = 16;
  m.pool.run((H + rows_per - 1) / rows_per, [&](int task) {
    const int v0 = task * rows_per, v1 = std::min(H, v0 + rows_per);
    for (int v = v0; v < v1; ++v)
      for (int u = 0; u < W; ++u) {
        const size_t p = size_t(v) * W + u;
        const float* mp = &m.map[6 * p];
        float sum[3] = {0.f, 0.f, 0.f};
        for (int j = 0; j < s; ++j)
          for (int i = 0; i < s; ++i) {
            const float xs = mp[0] + mp[2] * off[i] + mp[3] * off[j];
            const float ys = mp[1] + mp[4] * off[i] + mp[5] * off[j];
            const int xi = std::clamp(int(std::floor(xs)), 0, ws - 2);
            const int yi = std::clamp(int(std::floor(ys)), 0, hs - 2);
            const float fx = std::clamp(xs - xi, 0.f, 1.f), fy = std::clamp(ys - yi, 0.f, 1.f);
            const float* t = &m.acc[3 * (size_t(yi) * ws + xi)];
            const float* tb = t + 3 * size_t(ws);
            for (int c = 0; c < 3; ++c) {
              const float top = t[c] + fx * (t[3 + c] - t[c]);
              const float bot = tb[c] + fx * (tb[3 + c] - tb[c]);
              sum[c] += top + fy * (bot - top);
            }
          }
        for (int c = 0; c < 3; ++c) m.lin[3 * p + c] = sum[c] * gain;
      }
  });
  m.sensor->expose(m.lin.data(), seed, frame, &m.pool, bgr);
}

}  // namespace mother::sim
