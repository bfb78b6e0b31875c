// sim/room.hpp — a procedural room behind the speaker instead of two flat grey walls: the back
// wall (seen directly) holds a door and a bookshelf, the side wall (seen behind the profile in
// the mirror) a window with its daylight, a picture frame; daylight from the window falls on the
// walls as a soft bright patch and a gradient. Seeded: the same seed, the same room.
//
//   sim::RoomOptions o;                       // enabled by the webcam camera presets
//   sim::Room room(o, back_bounds, side_bounds);   // wall-plane extents the camera sees, mm
//   sim::RoomSample s = room.back(x_mm, y_mm);     // albedo (linear RGB) + emitted light
//   sim::RoomSample w = room.side(z_mm, y_mm);
//
// Coordinates: back wall points by their camera-frame (x, y) (the wall is z = const), side-wall
// points by (z, y) (the wall is x = const); y is down, mm. The layout is placed by fractions of
// the visible extents, so the door, shelf and window land in view whatever the rig.
// The renderer multiplies the albedo by the wall's shading (the scene's key/fill/ambient lights,
// as for the flat walls) and adds the emission (the window: sky light, ~2× white, it clips like a
// real window behind a speaker). Flat: the shelf and door are painted on the wall plane (no
// parallax between the direct and mirror views; the walls are > 1 m away).
// Pitfalls: the room is the background only: it does not light the face (lights: does); its
// brightness follows lights.ramp like the walls did.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace mother::sim {

struct RoomOptions {
  bool enabled = true;        // false: the flat textured walls of today (clean preset)
  uint64_t seed = 5;          // layout, book colours and widths
  bool door = true;           // a door with its frame and handle on the back wall
  bool shelf = true;          // a bookshelf (two planks of books) on the back wall
  bool window = true;         // a window on the side wall (bright sky) with its light
  float window_light = 0.6f;  // extra daylight on the walls near the window, 0..3
  std::array<float, 3> paint{0.62f, 0.57f, 0.50f};  // wall paint, linear RGB albedo 0..1

  bool check(std::string* why) const;
};

struct RoomSample {
  std::array<float, 3> albedo{0, 0, 0};    // linear RGB
  std::array<float, 3> emission{0, 0, 0};  // linear RGB light leaving the surface (window)
};

// Visible extents of a wall in its own two coordinates (mm).
struct WallBounds {
  double a0 = -700, a1 = 700, y0 = -500, y1 = 500;
};

class Room {
 public:
  Room(const RoomOptions& o, const WallBounds& back, const WallBounds& side);
  RoomSample back(double x, double y) const;
  RoomSample side(double z, double y) const;

 private:
  struct Book {
    double x0, x1, top;
    std::array<float, 3> color;
  };
  RoomOptions o_;
  WallBounds b_, s_;
  double door_x0_ = 0, door_x1_ = 0, door_top_ = 0;
  double shelf_x0_ = 0, shelf_x1_ = 0, plank_y_[2] = {0, 0};
  std::vector<Book> books_[2];
  double win_z0_ = 0, win_z1_ = 0, win_y0_ = 0, win_y1_ = 0;
  double pic_z0_ = 0, pic_z1_ = 0, pic_y0_ = 0, pic_y1_ = 0;
  std::array<float, 3> door_color_{}, pic_color_{};
};

}  // namespace mother::sim
