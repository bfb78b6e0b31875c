#include "sim/rig.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <sstream>

#include "capture/frame.hpp"

namespace mother::sim {
namespace {

bool finish(std::ostringstream& e, std::string* why) {
  if (e.tellp() == 0) return true;
  if (why) {
    *why = e.str();
    why->resize(why->size() - 2);
  }
  return false;
}

bool light_ok(const Light& l) {
  const double n = std::hypot(l.direction[0], l.direction[1], l.direction[2]);
  return n > 1e-6 && l.intensity >= 0 && l.intensity <= 4;
}

}  // namespace

bool SensorOptions::check(std::string* why) const {
  std::ostringstream e;
  if (!(noise_sigma >= 0 && noise_sigma <= 20))
    e << "noise sigma " << noise_sigma << " not in 0..20; ";
  if (blur_subframes < 1 || blur_subframes > 8)
    e << "blur subframes " << blur_subframes << " not in 1..8; ";
  if (!(exposure >= 0.2 && exposure <= 4)) e << "exposure " << exposure << " not in 0.2..4; ";
  if (!(shutter > 0 && shutter <= 1)) e << "shutter " << shutter << " not in (0, 1]; ";
  if (fourcc != 0 && fourcc != capture::kFourccMJPG && fourcc != capture::kFourccYUYV)
    e << "format " << capture::fourcc_to_string(fourcc) << " is not MJPG or YUYV; ";
  if (jpeg_quality < 10 || jpeg_quality > 100)
    e << "jpeg quality " << jpeg_quality << " not in 10..100; ";
  if (supersample < 1 || supersample > 4) e << "supersample " << supersample << " not in 1..4; ";
  if (!(optics_blur_px >= 0 && optics_blur_px <= 2))
    e << "optics blur " << optics_blur_px << " px not in 0..2; ";
  return finish(e, why);
}

bool GlossOptions::check(std::string* why) const {
  std::ostringstream e;
  if (!(skin_sheen >= 0 && skin_sheen <= 10))
    e << "gloss.skin_sheen " << skin_sheen << " not in 0..10; ";
  if (!(wet_gloss >= 0 && wet_gloss <= 3)) e << "gloss.wet_gloss " << wet_gloss << " not in 0..3; ";
  if (!(wet_power >= 1 && wet_power <= 16))
    e << "gloss.wet_power " << wet_power << " not in 1..16; ";
  return finish(e, why);
}

bool PaperOptions::check(std::string* why) const {
  std::ostringstream e;
  if (!(texture >= 0 && texture <= 0.2f)) e << "paper.texture " << texture << " not in 0..0.2; ";
  if (!(gloss >= 0 && gloss <= 1)) e << "paper.gloss " << gloss << " not in 0..1; ";
  if (!(printer_blur_mm >= 0 && printer_blur_mm <= 0.5f))
    e << "paper.printer_blur_mm " << printer_blur_mm << " not in 0..0.5; ";
  if (!(bend_mm >= 0 && bend_mm <= 3)) e << "paper.bend_mm " << bend_mm << " not in 0..3; ";
  return finish(e, why);
}

bool Rig::check(std::string* why) const {
  std::ostringstream e;
  std::string sub;
  if (webcam.enabled && !webcam.check(&sub)) e << sub << "; ";
  if (webcam.enabled && webcam.exposure_ms > 1000 / fps)
    e << "camera.exposure_ms " << webcam.exposure_ms << " longer than a frame (" << 1000 / fps
      << " ms); ";
  if (webcam.enabled && webcam.rolling_shutter_ms > 1000 / fps)
    e << "camera.rolling_shutter_ms " << webcam.rolling_shutter_ms << " longer than a frame; ";
  if (room.enabled && !room.check(&sub)) e << sub << "; ";
  if (gloss.enabled && !gloss.check(&sub)) e << sub << "; ";
  if (paper.enabled && !paper.check(&sub)) e << sub << "; ";
  if (!camera.check(&sub)) e << "camera: " << sub << "; ";
  if (!sensor.check(&sub)) e << "sensor: " << sub << "; ";
  if (!(fps >= 1 && fps <= 240)) e << "fps " << fps << " not in 1..240; ";
  if (!(mirror.angle_deg >= 30 && mirror.angle_deg <= 60))
    e << "mirror angle " << mirror.angle_deg << " deg not in 30..60; ";
  if (!(mirror.distance_mm >= 150 && mirror.distance_mm <= 3000))
    e << "mirror distance " << mirror.distance_mm << " mm not in 150..3000; ";
  if (!(mirror.width_mm > 10 && mirror.height_mm > 10)) e << "mirror size must be > 10 mm; ";
  if (!(mirror.reflectance >= 0.5f && mirror.reflectance <= 1.f))
    e << "mirror reflectance " << mirror.reflectance << " not in 0.5..1; ";
  for (float t : mirror.tint)
    if (!(t >= 0.5f && t <= 1.f)) e << "mirror tint " << t << " not in 0.5..1; ";
  if (mirror.inner_edge_u >= camera.width) e << "mirror inner edge beyond the image; ";
  auto rect_ok = [&](const ViewRect& r) {
    return r.w == 0 || (r.x >= 0 && r.y >= 0 && r.w > 0 && r.h > 0 && r.x + r.w <= camera.width &&
                        r.y + r.h <= camera.height);
  };
  if (!rect_ok(direct) || !rect_ok(mirror_view)) e << "split rectangles outside the image; ";
  if (!light_ok(lights.key) || !light_ok(lights.fill))
    e << "lights need a non-zero direction and intensity 0..4; ";
  if (!(lights.ambient >= 0 && lights.ambient <= 1)) e << "ambient not in 0..1; ";
  if (!(lights.shininess >= 2 && lights.shininess <= 200)) e << "shininess not in 2..200; ";
  return finish(e, why);
}

void Rig::update() {
  const double a = mirror.angle_deg * M_PI / 180;
  mirror_normal = Eigen::Vector3d(std::cos(a), 0, std::sin(a));
  mirror_distance = mirror.distance_mm;
  mirror_axis_v = Eigen::Vector3d(0, 1, 0);
  // In-plane horizontal pointing away from the camera's optical axis toward +x.
  mirror_axis_h = mirror_axis_v.cross(mirror_normal).normalized();
  if (mirror_axis_h.x() < 0) mirror_axis_h = -mirror_axis_h;
  const double edge_u =
      mirror.inner_edge_u >= 0 ? mirror.inner_edge_u : camera.width / 2.0 + camera.width / 64.0;
  // Ray through (edge_u, cy) in ideal coordinates (the edge is straight only in the ideal image;
  // the small distortion bends it slightly in the real one, as with a real mirror).
  const Eigen::Vector3d ray((edge_u - camera.cx) / camera.fx, 0, 1);
  const double t = mirror_distance / mirror_normal.dot(ray);
  const Eigen::Vector3d edge = t * ray;
  mirror_center = edge + 0.5 * mirror.width_mm * mirror_axis_h;
  if (!mirror.enabled) {
    if (direct.w == 0) direct = {0, 0, camera.width, camera.height};
    mirror_view = {};
    return;
  }
  if (direct.w == 0) direct = {0, 0, camera.width / 2, camera.height};
  if (mirror_view.w == 0)
    mirror_view = {camera.width / 2, 0, camera.width - camera.width / 2, camera.height};
}

Eigen::Vector3d Rig::reflect(const Eigen::Vector3d& x) const {
  return x - 2 * (mirror_normal.dot(x) - mirror_distance) * mirror_normal;
}

Eigen::Matrix4d Rig::reflection() const {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() -= 2 * mirror_normal * mirror_normal.transpose();
  m.topRightCorner<3, 1>() = 2 * mirror_distance * mirror_normal;
  return m;
}

bool Rig::through_mirror(const Eigen::Vector3d& x_seen, Eigen::Vector3d* hit) const {
  if (!mirror.enabled) return false;
  const double nd = mirror_normal.dot(x_seen);
  if (!(nd > mirror_distance)) return false;  // the point must lie behind the mirror plane
  const Eigen::Vector3d p = x_seen * (mirror_distance / nd);
  const Eigen::Vector3d q = p - mirror_center;
  if (std::abs(q.dot(mirror_axis_h)) > 0.5 * mirror.width_mm ||
      std::abs(q.dot(mirror_axis_v)) > 0.5 * mirror.height_mm)
    return false;
  if (hit) *hit = p;
  return true;
}

uint32_t Rig::fourcc() const { return sensor.fourcc ? sensor.fourcc : capture::kFourccMJPG; }

}  // namespace mother::sim
