#include "sim/room.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "sim/random.hpp"

namespace mother::sim {
namespace {

uint64_t splitmix(uint64_t& s) { return splitmix64(s); }

double uniform(uint64_t& s) { return double(splitmix(s) >> 11) / double(1ull << 53); }

// Smooth value noise in [-1, 1], cells of 1 unit, two octaves (paint, wood grain).
float noise(double x, double y) { return value_noise(x, y, 0x2545F491ull, 2, 2.9); }

// 0 outside [a, b], 1 inside, soft over `soft` mm at both ends.
double soft_box(double x, double a, double b, double soft) {
  auto ss = [](double t) {
    t = std::clamp(t, 0.0, 1.0);
    return t * t * (3 - 2 * t);
  };
  return ss((x - a) / soft + 0.5) * ss((b - x) / soft + 0.5);
}

bool in(double x, double a, double b) { return x >= a && x < b; }

std::array<float, 3> scale(std::array<float, 3> c, float k) {
  for (float& v : c) v *= k;
  return c;
}

}  // namespace

bool RoomOptions::check(std::string* why) const {
  std::ostringstream e;
  if (!(window_light >= 0 && window_light <= 3))
    e << "room.window_light " << window_light << " not in 0..3; ";
  for (float p : paint)
    if (!(p >= 0 && p <= 1)) e << "room.paint " << p << " not in 0..1; ";
  if (e.tellp() == 0) return true;
  if (why) *why = e.str().substr(0, e.str().size() - 2);
  return false;
}

Room::Room(const RoomOptions& o, const WallBounds& back, const WallBounds& side)
    : o_(o), b_(back), s_(side) {
  uint64_t st = o.seed * 0x9E3779B97F4A7C15ull + 12345;
  auto bx = [&](double f) { return b_.a0 + f * (b_.a1 - b_.a0); };
  auto by = [&](double f) { return b_.y0 + f * (b_.y1 - b_.y0); };
  // An 820 mm door whose handle side stands in the left third (the back wall seen beside the
  // head is only ~0.7 m wide at 1.4 m), a bookshelf on the right beyond the head.
  door_x1_ = bx(0.24 + 0.06 * uniform(st));
  door_x0_ = door_x1_ - 820;
  door_top_ = by(0.06 + 0.1 * uniform(st));
  door_color_ = uniform(st) < 0.5 ? std::array<float, 3>{0.72f, 0.70f, 0.64f}
                                  : std::array<float, 3>{0.30f, 0.17f, 0.08f};
  shelf_x0_ = bx(0.42 + 0.08 * uniform(st));
  shelf_x1_ = bx(0.97);
  plank_y_[0] = by(0.36 + 0.06 * uniform(st));
  plank_y_[1] = plank_y_[0] + 300;
  const std::array<float, 3> palette[] = {
      {0.32f, 0.05f, 0.04f}, {0.05f, 0.07f, 0.22f}, {0.06f, 0.17f, 0.07f}, {0.45f, 0.30f, 0.09f},
      {0.60f, 0.55f, 0.42f}, {0.03f, 0.03f, 0.03f}, {0.20f, 0.25f, 0.30f}, {0.50f, 0.12f, 0.20f}};
  for (int k = 0; k < 2; ++k) {
    double x = shelf_x0_ + 10;
    while (x < shelf_x1_ - 20) {
      const double w = 16 + 32 * uniform(st);
      if (uniform(st) < 0.08) {  // a gap
        x += w * 2;
        continue;
      }
      Book b{x, std::min(x + w, shelf_x1_ - 5), plank_y_[k] - (150 + 100 * uniform(st)),
             scale(palette[splitmix(st) % 8], float(0.7 + 0.5 * uniform(st)))};
      books_[k].push_back(b);
      x += w + 1.5;
    }
  }
  auto sz = [&](double f) { return s_.a0 + f * (s_.a1 - s_.a0); };
  auto sy = [&](double f) { return s_.y0 + f * (s_.y1 - s_.y0); };
  win_z0_ = sz(0.52 + 0.08 * uniform(st));
  win_z1_ = win_z0_ + 0.28 * (s_.a1 - s_.a0);
  win_y0_ = sy(0.10 + 0.05 * uniform(st));
  win_y1_ = sy(0.62);
  pic_z0_ = sz(0.10 + 0.08 * uniform(st));
  pic_z1_ = pic_z0_ + 0.16 * (s_.a1 - s_.a0);
  pic_y0_ = sy(0.22);
  pic_y1_ = sy(0.48);
  pic_color_ = scale(palette[splitmix(st) % 8], 1.2f);
}

RoomSample Room::back(double x, double y) const {
  RoomSample s;
  const float n = noise(x / 45, y / 45);
  std::array<float, 3> a = scale(o_.paint, 1 + 0.035f * n);
  if (o_.door && in(x, door_x0_ - 60, door_x1_ + 60) && y > door_top_ - 60) {
    const bool trim = !in(x, door_x0_, door_x1_) || y < door_top_;
    a = scale(door_color_, trim ? 0.85f : 1.f + 0.03f * noise(x / 8, y / 120));
    // Two recessed panels (their shadowed edges) and the handle.
    const double px0 = door_x0_ + 110, px1 = door_x1_ - 110;
    for (double py0 : {door_top_ + 120, door_top_ + 900}) {
      const double py1 = py0 + 640;
      if (!trim && in(x, px0, px1) && in(y, py0, py1) &&
          (x < px0 + 14 || x > px1 - 14 || y < py0 + 14 || y > py1 - 14))
        a = scale(a, 0.72f);
    }
    if (!trim && in(x, door_x1_ - 110, door_x1_ - 60) && in(y, door_top_ + 1030, door_top_ + 1060))
      a = {0.30f, 0.30f, 0.32f};
  }
  if (o_.shelf && in(x, shelf_x0_, shelf_x1_)) {
    for (int k = 0; k < 2; ++k) {
      if (in(y, plank_y_[k], plank_y_[k] + 22)) {
        a = scale({0.40f, 0.25f, 0.12f}, 1 + 0.12f * noise(x / 60, y / 3));
      } else if (in(y, plank_y_[k] + 22, plank_y_[k] + 34)) {
        a = scale(a, 0.55f);  // the plank's shadow
      } else {
        for (const Book& b : books_[k])
          if (in(x, b.x0, b.x1) && in(y, b.top, plank_y_[k])) {
            // Spines: a lighter label band, darker edges.
            const bool edge = x < b.x0 + 1.5 || x > b.x1 - 1.5;
            const bool band = in(y, b.top + 25, b.top + 40);
            a = scale(b.color, edge ? 0.6f : band ? 1.5f : 1.f);
          }
      }
    }
  }
  // Daylight from the side window: brighter toward it (low x), a soft sunlit patch.
  const double ramp = std::exp(-(x - b_.a0) / 500);
  const double patch =
      soft_box(x, b_.a0 + 0.12 * (b_.a1 - b_.a0), b_.a0 + 0.42 * (b_.a1 - b_.a0), 120) *
      soft_box(y, b_.y0 + 0.45 * (b_.y1 - b_.y0), b_.y1 + 200, 150);
  const float k = float(o_.window ? 1 + o_.window_light * (0.5 * ramp + patch) : 1.0);
  for (int c = 0; c < 3; ++c) s.albedo[c] = a[c] * k;
  return s;
}

RoomSample Room::side(double z, double y) const {
  RoomSample s;
  const float n = noise(z / 45, y / 45);
  std::array<float, 3> a = scale(o_.paint, 0.95f + 0.035f * n);
  if (o_.window && in(z, win_z0_ - 50, win_z1_ + 50) && in(y, win_y0_ - 50, win_y1_ + 70)) {
    const bool glass = in(z, win_z0_, win_z1_) && in(y, win_y0_, win_y1_);
    const double mz = 0.5 * (win_z0_ + win_z1_), my = 0.5 * (win_y0_ + win_y1_);
    if (glass && std::abs(z - mz) > 18 && std::abs(y - my) > 18) {
      // Sky, brighter at the top, with a faint tree line: light leaving the window.
      const float sky = float(1.6 + 0.8 * (win_y1_ - y) / (win_y1_ - win_y0_));
      const bool tree = y > my + 60 + 40 * noise(z / 40, 0.5);
      const std::array<float, 3> c = tree ? std::array<float, 3>{0.25f, 0.35f, 0.18f}
                                          : std::array<float, 3>{0.85f, 0.93f, 1.0f};
      for (int k = 0; k < 3; ++k) s.emission[k] = c[k] * (tree ? 0.7f : sky);
      a = {0, 0, 0};
    } else {
      a = {0.80f, 0.80f, 0.78f};  // white frame, mullions, sill
    }
  } else if (in(z, pic_z0_, pic_z1_) && in(y, pic_y0_, pic_y1_)) {
    const bool frame = z < pic_z0_ + 20 || z > pic_z1_ - 20 || y < pic_y0_ + 20 || y > pic_y1_ - 20;
    a = frame ? std::array<float, 3>{0.08f, 0.06f, 0.05f}
              : scale(pic_color_, 1 + 0.4f * noise(z / 30, y / 30));
  }
  const double glow = o_.window ? soft_box(z, win_z0_ - 250, win_z1_ + 250, 300) *
                                      soft_box(y, win_y0_ - 200, win_y1_ + 400, 300)
                                : 0.0;
  const float k = float(1 + o_.window_light * 0.6 * glow);
  for (int c = 0; c < 3; ++c) s.albedo[c] = a[c] * k;
  return s;
}

}  // namespace mother::sim
