// sim/random.hpp — internal to sim/: the simulator's one small generator and its value noise.
//
//   uint64_t s = seed;
//   const uint64_t bits = sim::splitmix64(s);              // advances s
//   const float n = sim::value_noise(x, y, 0x5bd1e995, 4, 2.7);   // in [-1, 1]
//
// splitmix64 (Steele, Lea & Flood 2014): well mixed, one word of state, fast; every seeded draw of
// the simulator goes through it, so the same seed gives the same bytes. value_noise: smooth value
// noise with cells of 1 unit, `octaves` octaves at `lacunarity` × the frequency each, amplitudes
// halving, hashed lattice values salted by `salt` (independent textures). Pitfall: the draw order
// and the constants are part of every render's bytes: changing them changes the fixtures.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <cmath>
#include <cstdint>

namespace mother::sim {

inline uint64_t splitmix64(uint64_t& s) {
  uint64_t z = (s += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// A generator object over splitmix64, for code that passes one around.
struct SplitMix {
  uint64_t s;
  uint64_t next() { return splitmix64(s); }
};

inline float value_noise(double x, double y, uint64_t salt, int octaves, double lacunarity) {
  auto h = [salt](int64_t i, int64_t j) {
    uint64_t s = uint64_t(i) * 73856093ull ^ uint64_t(j) * 19349663ull ^ salt;
    return float(splitmix64(s) >> 40) / float(1 << 24) * 2.f - 1.f;
  };
  float sum = 0, amp = 1, norm = 0;
  for (int o = 0; o < octaves; ++o) {
    const double fx = std::floor(x), fy = std::floor(y);
    const float tx = float(x - fx), ty = float(y - fy);
    const float sx = tx * tx * (3 - 2 * tx), sy = ty * ty * (3 - 2 * ty);
    const int64_t i = int64_t(fx), j = int64_t(fy);
    const float a = h(i, j) + sx * (h(i + 1, j) - h(i, j));
    const float b = h(i, j + 1) + sx * (h(i + 1, j + 1) - h(i, j + 1));
    sum += amp * (a + sy * (b - a));
    norm += amp;
    amp *= 0.5f;
    x *= lacunarity;
    y *= lacunarity;
  }
  return sum / norm;
}

}  // namespace mother::sim
