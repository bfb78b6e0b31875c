#include "sim/rig_render.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <opencv2/imgproc.hpp>
#include <random>

#include "sim/random.hpp"
#include "sim/rig_render_impl.hpp"

namespace mother::sim {
namespace {

constexpr int kBand = 32;          // supersampled rows per raster task
constexpr int kLutSize = 16384;    // gamma table entries over linear [0, 1]
constexpr int kNoiseTable = 4096;  // Gaussian samples (12-bit index)

uint64_t splitmix(uint64_t& s) { return splitmix64(s); }

// Smooth value noise in [-1, 1] at (x, y) (units: cells), a few octaves: a painted wall.
float wall_noise(double x, double y) { return value_noise(x, y, 0x5bd1e995ull, 4, 2.7); }

double srgb(double l) { return l <= 0.0031308 ? 12.92 * l : 1.055 * std::pow(l, 1 / 2.4) - 0.055; }

}  // namespace

RigRenderer::RigRenderer(const Rig& rig_in, int threads) : rig_(rig_in) {
  rig_.update();
  impl_ = std::make_unique<Impl>(threads);
  Impl& m = *impl_;
  const CameraModel& cam = rig_.camera;
  ss_ = rig_.sensor.supersample;
  // Ideal image bounds: undistort the output border.
  double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
  auto visit = [&](double u, double v) {
    Eigen::Vector2d xn = cam.undistort({u, v});
    const double ui = cam.fx * xn.x() + cam.cx, vi = cam.fy * xn.y() + cam.cy;
    x0 = std::min(x0, ui), x1 = std::max(x1, ui), y0 = std::min(y0, vi), y1 = std::max(y1, vi);
  };
  for (int u = 0; u < cam.width; ++u) visit(u, -0.5), visit(u, cam.height - 0.5);
  for (int v = 0; v < cam.height; ++v) visit(-0.5, v), visit(cam.width - 0.5, v);
  m.ox = std::floor(x0) - 2;
  m.oy = std::floor(y0) - 2;
  iw_ = int(std::ceil(x1) + 3 - m.ox);
  ih_ = int(std::ceil(y1) + 3 - m.oy);
  const int ws = iw_ * ss_, hs = ih_ * ss_;
  m.view.width = ws;
  m.view.height = hs;
  m.view.fx = ss_ * cam.fx;
  m.view.fy = ss_ * cam.fy;
  m.view.cx = ss_ * (cam.cx - m.ox + 0.5) - 0.5;
  m.view.cy = ss_ * (cam.cy - m.oy + 0.5) - 0.5;
  m.direct.resize(ws, hs);
  m.mirror.resize(ws, hs);
  // Where the mirror rectangle is seen directly, and how far (nowhere without a mirror: the
  // box stays empty, so accumulate() renders the direct pass only).
  m.init_iz.assign(size_t(ws) * hs, 0.f);
  m.init_id.assign(size_t(ws) * hs, kIdNothing);
  m.mx0 = ws, m.my0 = hs, m.mx1 = 0, m.my1 = 0;
  for (int y = 0; y < hs && rig_.has_mirror(); ++y)
    for (int x = 0; x < ws; ++x) {
      const Eigen::Vector3d ray((x - m.view.cx) / m.view.fx, (y - m.view.cy) / m.view.fy, 1);
      const double nr = rig_.mirror_normal.dot(ray);
      if (nr <= 0) continue;
      const Eigen::Vector3d p = ray * (rig_.mirror_distance / nr);
      const Eigen::Vector3d q = p - rig_.mirror_center;
      if (std::abs(q.dot(rig_.mirror_axis_h)) > 0.5 * rig_.mirror.width_mm ||
          std::abs(q.dot(rig_.mirror_axis_v)) > 0.5 * rig_.mirror.height_mm)
        continue;
      m.init_iz[size_t(y) * ws + x] = float(1 / p.z());
      m.init_id[size_t(y) * ws + x] = kIdMirror;
      m.mx0 = std::min(m.mx0, x), m.mx1 = std::max(m.mx1, x + 1);
      m.my0 = std::min(m.my0, y), m.my1 = std::max(m.my1, y + 1);
    }
  // Wall albedo per ideal pixel (direct: back wall; mirror: side wall seen by reflection).
  m.back_albedo.assign(size_t(iw_) * ih_, rig_.back_wall.albedo);
  m.side_albedo.assign(size_t(iw_) * ih_, rig_.side_wall.albedo);
  const Eigen::Vector3d nb(rig_.back_wall.normal[0], rig_.back_wall.normal[1],
                           rig_.back_wall.normal[2]);
  const Eigen::Vector3d ns(rig_.side_wall.normal[0], rig_.side_wall.normal[1],
                           rig_.side_wall.normal[2]);
  const Eigen::Matrix3d Rm = rig_.reflection().topLeftCorner<3, 3>();
  for (int y = 0; y < ih_; ++y)
    for (int x = 0; x < iw_; ++x) {
      const Eigen::Vector3d ray((x + m.ox - cam.cx) / cam.fx, (y + m.oy - cam.cy) / cam.fy, 1);
      double den = nb.dot(ray);
      if (std::abs(den) > 1e-9) {
        const Eigen::Vector3d p = ray * (rig_.back_wall.offset_mm / den);
        m.back_albedo[size_t(y) * iw_ + x] =
            rig_.back_wall.albedo *
            (1 + rig_.back_wall.texture * wall_noise(p.x() / 40, p.y() / 40));
      }
      den = ns.dot(Rm * ray);
      const double num =
          rig_.side_wall.offset_mm - 2 * rig_.mirror_distance * ns.dot(rig_.mirror_normal);
      if (std::abs(den) > 1e-9 && num / den > 0) {
        const Eigen::Vector3d p = rig_.reflect(ray * (num / den));
        m.side_albedo[size_t(y) * iw_ + x] =
            rig_.side_wall.albedo *
            (1 + rig_.side_wall.texture * wall_noise(p.z() / 40, p.y() / 40));
      }
    }
  // Sensor map: output pixel → supersampled ideal image. The Jacobian comes from central
  // differences of undistort over ±½ px; the distortion's curvature within one pixel is < 1e-5
  // px, so the sub-samples placed with it land where undistorting each would put them.
  const int W = cam.width, H = cam.height;
  m.map.resize(size_t(W) * H * 6);
  auto to_ss = [&](double u, double v) {
    const Eigen::Vector2d xn = cam.undistort({u, v});
    return Eigen::Vector2d(ss_ * (cam.fx * xn.x() + cam.cx - m.ox + 0.5) - 0.5,
                           ss_ * (cam.fy * xn.y() + cam.cy - m.oy + 0.5) - 0.5);
  };
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const Eigen::Vector2d c = to_ss(u, v);
      const Eigen::Vector2d du = to_ss(u + 0.5, v) - to_ss(u - 0.5, v);
      const Eigen::Vector2d dv = to_ss(u, v + 0.5) - to_ss(u, v - 0.5);
      float* o = &m.map[6 * (size_t(v) * W + u)];
      o[0] = float(c.x()), o[1] = float(c.y());
      o[2] = float(du.x()), o[3] = float(dv.x()), o[4] = float(du.y()), o[5] = float(dv.y());
    }
  m.lut.resize(kLutSize + 1);
  for (int i = 0; i <= kLutSize; ++i)
    m.lut[i] = uint16_t(std::lround(std::clamp(srgb(double(i) / kLutSize), 0.0, 1.0) * 255 * 256));
  m.noise.resize(kNoiseTable);
  {
    // Fixed table of Gaussian samples (quantiles, so the table itself has exactly N(0,1) shape).
    std::vector<double> q(kNoiseTable);
    for (int i = 0; i < kNoiseTable; ++i) {
      const double p = (i + 0.5) / kNoiseTable;
      // Inverse normal CDF by bisection on erfc (exact enough, done once).
      double lo = -8, hi = 8;
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
      }
      q[i] = 0.5 * (lo + hi);
    }
    for (int i = 0; i < kNoiseTable; ++i)
      m.noise[i] = int32_t(std::lround(q[i] * rig_.sensor.noise_sigma * 256));
  }
  m.acc.assign(size_t(ws) * hs * 3, 0.f);
  const float refl = rig_.mirror.reflectance;
  m.tint =
      cv::Vec3f(refl * rig_.mirror.tint[2], refl * rig_.mirror.tint[1], refl * rig_.mirror.tint[0]);
  if (rig_.room.enabled) init_room();
  if (rig_.webcam.enabled) init_webcam();
}

RigRenderer::~RigRenderer() = default;

void RigRenderer::begin_frame() { std::fill(impl_->acc.begin(), impl_->acc.end(), 0.f); }

void RigRenderer::accumulate(const std::vector<SceneObject>& objects, const Lighting& lights,
                             float weight) {
  Impl& m = *impl_;
  const Eigen::Matrix4d refl = rig_.reflection();
  m.pass_d.begin(m.view, Eigen::Matrix4d::Identity(), false, Eigen::Vector3d::Zero(), lights,
                 &m.pool);
  RasterView mv = m.view;
  mv.clip_x0 = m.mx0;
  mv.clip_x1 = m.mx1;
  m.pass_m.begin(mv, refl, true, rig_.virtual_camera_center(), lights, &m.pool);
  if (rig_.gloss.enabled) {
    const GlossOptions& g = rig_.gloss;
    m.pass_d.set_gloss(g.skin_sheen, g.wet_gloss, g.wet_power);
    m.pass_m.set_gloss(g.skin_sheen, g.wet_gloss, g.wet_power);
  }
  for (const SceneObject& o : objects) {
    m.pass_d.add(*o.mesh, o.camera_from_mesh, o.id);
    if (m.mx1 > m.mx0) m.pass_m.add(*o.mesh, o.camera_from_mesh, o.id);
  }
  const int hs = m.view.height, ws = m.view.width;
  const int nd = (hs + kBand - 1) / kBand;
  const int mb0 = m.my0 / kBand, mb1 = m.mx1 > m.mx0 ? (m.my1 + kBand - 1) / kBand : mb0;
  m.pool.run(nd + (mb1 - mb0), [&](int task) {
    if (task < nd) {
      const int y0 = task * kBand, y1 = std::min(hs, y0 + kBand);
      const size_t a = size_t(y0) * ws, n = size_t(y1 - y0) * ws;
      std::memcpy(m.direct.inv_z.data() + a, m.init_iz.data() + a, n * sizeof(float));
      std::memcpy(m.direct.id.data() + a, m.init_id.data() + a, n);
      m.pass_d.raster(&m.direct, y0, y1);
    } else {
      const int y0 = (mb0 + task - nd) * kBand, y1 = std::min(hs, y0 + kBand);
      m.mirror.clear_rows(y0, y1);
      m.pass_m.raster(&m.mirror, y0, y1);
    }
  });
  // Composite into the supersampled accumulator (the sensor integrates it in finish()).
  auto shade = [&](const Wall& w) {
    cv::Vec3f s(lights.ambient, lights.ambient, lights.ambient);
    for (const Light* l : {&lights.key, &lights.fill}) {
      Eigen::Vector3d d(l->direction[0], l->direction[1], l->direction[2]);
      const double c =
          std::max(0.0, d.normalized().dot(Eigen::Vector3d(w.normal[0], w.normal[1], w.normal[2])));
      for (int k = 0; k < 3; ++k) s[k] += float(c * l->intensity * l->color[2 - k]);
    }
    return s;
  };
  const cv::Vec3f sb1 = shade(rig_.back_wall), sm1 = shade(rig_.side_wall).mul(m.tint);
  const cv::Vec3f sb0 = sb1 * weight, sm0 = sm1 * weight, tint_w0 = m.tint * weight;
  const int s = ss_;
  const bool room = !m.room_back.empty();
  m.pool.run(nd, [&](int task) {
    const int y0 = task * kBand, y1 = std::min(hs, y0 + kBand);
    for (int y = y0; y < y1; ++y) {
      // Per-row weights (rolling shutter): the same products as the uniform ones.
      const bool rows = !m.row_weight.empty();
      const float weight_y = rows ? m.row_weight[y] : weight;
      const cv::Vec3f sb = rows ? sb1 * weight_y : sb0, sm = rows ? sm1 * weight_y : sm0;
      const cv::Vec3f tint_w = rows ? m.tint * weight_y : tint_w0;
      if (weight_y == 0.f) continue;
      for (int x = 0; x < ws; ++x) {
        const size_t q = size_t(y) * ws + x;
        const size_t p = size_t(y / s) * iw_ + x / s;  // the wall albedo is per ideal pixel
        float* o = &m.acc[3 * q];
        const uint8_t id = m.direct.id[q];
        if (id == kIdNothing) {
          if (room) {
            const float* a = &m.room_back[3 * p];
            const float* e = &m.room_back_emit[3 * p];
            for (int k = 0; k < 3; ++k) o[k] += a[k] * sb[k] + e[k] * weight_y;
            continue;
          }
          const float a = m.back_albedo[p];
          o[0] += a * sb[0], o[1] += a * sb[1], o[2] += a * sb[2];
        } else if (id != kIdMirror) {
          const float* c = &m.direct.color[3 * q];
          o[0] += c[0] * weight_y, o[1] += c[1] * weight_y, o[2] += c[2] * weight_y;
        } else if (m.mirror.id[q] == kIdNothing) {
          if (room) {
            const float* a = &m.room_side[3 * p];
            const float* e = &m.room_side_emit[3 * p];
            for (int k = 0; k < 3; ++k) o[k] += a[k] * sm[k] + e[k] * tint_w[k];
            continue;
          }
          const float a = m.side_albedo[p];
          o[0] += a * sm[0], o[1] += a * sm[1], o[2] += a * sm[2];
        } else {
          const float* c = &m.mirror.color[3 * q];
          o[0] += c[0] * tint_w[0], o[1] += c[1] * tint_w[1], o[2] += c[2] * tint_w[2];
        }
      }
    }
  });
}

void RigRenderer::finish(uint64_t seed, uint64_t frame, cv::Mat* bgr) {
  if (rig_.webcam.enabled) return finish_webcam(seed, frame, bgr);
  Impl& m = *impl_;
  // The lens warp resamples the ideal image in linear light, then the sensor's response (sRGB)
  // encodes it: optics blur light, not code values. Interpolating encoded values instead blurs
  // edges asymmetrically by an amount set by each pixel's sub-pixel phase, a pose-dependent
  // corner bias no real camera has (it cost calib/ ~1 px of principal point, measured).
  const int s = ss_, ws = m.view.width, hs = m.view.height;
  const float gain = float(rig_.sensor.exposure) * kLutSize / float(s * s);
  const int W = rig_.camera.width, H = rig_.camera.height;
  bgr->create(H, W, CV_8UC3);
  const bool noisy = rig_.sensor.noise_sigma > 0;
  const int rows_per = 16;
  if (rig_.sensor.optics_blur_px > 0) {
    // The lens's blur, in the supersampled ideal image (the distortion changes its size by a
    // few % across the view: left out).
    cv::Mat a(hs, ws, CV_32FC3, m.acc.data());
    cv::GaussianBlur(a, a, cv::Size(), s * rig_.sensor.optics_blur_px, 0, cv::BORDER_REPLICATE);
  }
  // Sub-sample offsets within the output pixel, in output pixels: a box aperture over the whole
  // pixel, as a sensor integrates (the lens maps the scene onto it; the pixel does not see a
  // pixel-sized box of the undistorted image resampled, whose width and shape would change
  // with each pixel's phase in the ideal grid).
  float off[4];  // s ≤ 4 (SensorOptions::check)
  for (int i = 0; i < s; ++i) off[i] = (i + 0.5f) / s - 0.5f;
  m.pool.run((H + rows_per - 1) / rows_per, [&](int task) {
    const int v0 = task * rows_per, v1 = std::min(H, v0 + rows_per);
    for (int v = v0; v < v1; ++v) {
      uint64_t state =
          seed * 0x9E3779B97F4A7C15ull ^ (frame << 20) ^ uint64_t(v) ^ 0xD1B54A32D192ED03ull;
      splitmix(state);
      uint64_t bits = 0;
      int left = 0;
      uint8_t* out = bgr->ptr<uint8_t>(v);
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
        for (int c = 0; c < 3; ++c) {
          const float lin = sum[c] * gain;
          const int k = lin <= 0 ? 0 : lin >= kLutSize ? kLutSize : int(lin + 0.5f);
          int32_t val = m.lut[k];  // 8.8 fixed-point sRGB
          if (noisy) {
            if (left == 0) bits = splitmix(state), left = 5;
            val += m.noise[bits & (kNoiseTable - 1)];
            bits >>= 12;
            --left;
          }
          out[3 * u + c] = uint8_t(std::clamp((val + 128) >> 8, 0, 255));
        }
      }
    }
  });
}

bool RigRenderer::visible_direct(const Eigen::Vector3d& x, double tol) const {
  const Impl& m = *impl_;
  if (!(x.z() > m.view.near_mm)) return false;
  const double us = m.view.fx * x.x() / x.z() + m.view.cx,
               vs = m.view.fy * x.y() / x.z() + m.view.cy;
  const int xi = int(std::floor(us)), yi = int(std::floor(vs));
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) {
      const int xx = xi + i, yy = yi + j;
      if (xx < 0 || yy < 0 || xx >= m.view.width || yy >= m.view.height) continue;
      const float iz = m.direct.inv_z[size_t(yy) * m.view.width + xx];
      if (iz <= 0 || 1.0 / iz >= x.z() - tol) return true;
    }
  return false;
}

bool RigRenderer::visible_mirror(const Eigen::Vector3d& x_in_camera, double tol) const {
  const Impl& m = *impl_;
  const Eigen::Vector3d x = rig_.reflect(x_in_camera);
  if (!(x.z() > m.view.near_mm) || !rig_.through_mirror(x)) return false;
  const double us = m.view.fx * x.x() / x.z() + m.view.cx,
               vs = m.view.fy * x.y() / x.z() + m.view.cy;
  const int xi = int(std::floor(us)), yi = int(std::floor(vs));
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) {
      const int xx = xi + i, yy = yi + j;
      if (xx < 0 || yy < 0 || xx >= m.view.width || yy >= m.view.height) continue;
      const size_t q = size_t(yy) * m.view.width + xx;
      if (m.direct.id[q] != kIdMirror) continue;  // something in front of the mirror
      const float iz = m.mirror.inv_z[q];
      if (iz <= 0 || 1.0 / iz >= x.z() - tol) return true;
    }
  return false;
}

}  // namespace mother::sim
