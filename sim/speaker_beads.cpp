// Random bead layouts inside the paper's regions (contract in sim/speaker_beads.hpp).
#include "sim/speaker_beads.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "sim/head_shape.hpp"
#include "sim/random.hpp"

namespace mother::sim::head {
namespace {

inline float sq(float t) { return t * t; }

using Rng = SplitMix;

enum Region { kForehead, kNose, kTemple, kZygoma, kLips, kCheek, kChin, kUnderChin, kJaw, kN };
struct RegionSpec {
  bool rigid;
  float share;    // of its class (rigid / moving)
  int min;        // at least this many
  float midline;  // > 0: the first bead of the region lies within this |y| of the midline
};
// Shares follow the base speaker's 32 sites: 10 rigid (3 forehead, 3 nose, 1 temple, 3 upper
// cheek), 22 moving (7 round the lips, 5 cheek, 4 chin, 3 under the chin, 3 jaw line).
constexpr RegionSpec kSpecs[kN] = {
    {true, 0.3f, 1, 0},        {true, 0.3f, 1, 3.f},    {true, 0.1f, 1, 0},
    {true, 0.3f, 0, 0},        {false, 7 / 22.f, 1, 0}, {false, 5 / 22.f, 1, 0},
    {false, 4 / 22.f, 1, 4.f}, {false, 3 / 22.f, 1, 0}, {false, 3 / 22.f, 1, 0},
};

// Region of a skin vertex (or -1), from its base-head rest position and normal.
int region_of(const BeadSkin& s, int v) {
  const Eigen::Vector3f& p = s.base[v];
  const Eigen::Vector3f& n = s.normal[v];
  const float x = p.x(), y = p.y(), z = p.z(), c = s.cos_theta[v];
  if (s.valence[v] < 6 || y < 0.f || x < -72.f) return -1;
  if (!(n.x() > 0.25f || n.y() > 0.35f)) return -1;                      // faces a view
  if (sq((y - kEyeY) / 17.f) + sq((z - kEyeZ) / 11.f) < 1.f) return -1;  // eye and lids
  const float nw = s.nose_width;
  if (sq((y - 6.5f * nw) / 6.f) + sq((z - 20.5f) / 4.5f) < 1.f) return -1;  // nostril
  if (z > hairline(c) + s.hairline_mm - 6.f) return -1;                     // hair
  if (s.lip_distance[v] < 4.5f) return -1;                                  // make-up
  if (s.rigid_ok[v]) {
    if (z >= 86 && z <= 112 && y <= 48 && c > 0.45f) return kForehead;
    if (y <= 11 && z >= 27 && z <= 68 && c > 0.6f) return kNose;
    if (x >= -45 && x <= -8 && y >= 45 && z >= 58 && z <= 90) return kTemple;
    if (y >= 30 && y <= 64 && z >= 32 && z <= 50) return kZygoma;
    return -1;
  }
  if (s.mobility[v] < 0.1f) return -1;
  if (s.lip_distance[v] <= 13.f && z >= -22 && z <= 19 && y <= 42) return kLips;
  if (y >= 28 && y <= 62 && z >= -14 && z <= 28 && c > 0.3f) return kCheek;
  if (y <= 26 && z >= -46 && z <= -17 && c > 0.6f) return kChin;
  if (z >= -75 && z <= -42 && x >= -60 && y <= 42) return kUnderChin;
  if (x >= -68 && x <= -12 && y >= 38 && z >= -36 && z <= 0) return kJaw;
  return -1;
}

// Counts per region of one class: largest remainder over the shares, with the minimums.
void allocate(bool rigid, int total, int* counts) {
  float share_sum = 0;
  int given = 0;
  for (int r = 0; r < kN; ++r)
    if (kSpecs[r].rigid == rigid) share_sum += kSpecs[r].share;
  std::vector<std::pair<float, int>> rem;
  for (int r = 0; r < kN; ++r) {
    if (kSpecs[r].rigid != rigid) continue;
    const float exact = total * kSpecs[r].share / share_sum;
    counts[r] = std::max(kSpecs[r].min, int(std::floor(exact)));
    given += counts[r];
    rem.push_back({exact - std::floor(exact), r});
  }
  std::stable_sort(rem.begin(), rem.end(), [](auto& a, auto& b) { return a.first > b.first; });
  for (size_t i = 0; given < total; i = (i + 1) % rem.size()) ++counts[rem[i].second], ++given;
  for (size_t i = rem.size(); given > total && i-- > 0;)
    if (counts[rem[i].second] > kSpecs[rem[i].second].min) --counts[rem[i].second], --given;
}

}  // namespace

int rigid_bead_count(int count) { return std::max(5, int(std::lround(count * 10.0 / 32.0))); }

std::vector<int> layout_beads(const BeadSkin& s, int count, uint64_t seed) {
  Rng rng{seed * 0xA24BAED4963EE407ull + 0xBEAD5};
  std::vector<std::vector<int>> cand(kN);
  for (int v = 0; v < int(s.base.size()); ++v) {
    const int r = region_of(s, v);
    if (r >= 0) cand[r].push_back(v);
  }
  for (auto& c : cand)  // Fisher-Yates with our own generator (std::shuffle is not portable)
    for (size_t i = c.size(); i > 1; --i) std::swap(c[i - 1], c[rng.next() % i]);
  int counts[kN] = {};
  const int rigid = rigid_bead_count(count);
  allocate(true, rigid, counts);
  allocate(false, count - rigid, counts);

  std::vector<int> chosen;
  const float min2 = sq(kMinBeadSpacingMm + 0.3f);  // margin: the posed normals differ a little
  auto fits = [&](int v) {
    for (int u : chosen)
      if ((s.speaker[u] - s.speaker[v]).squaredNorm() < min2) return false;
    return true;
  };
  std::vector<size_t> next(kN, 0);
  auto place = [&](int r, float midline) {
    for (size_t& i = next[r]; i < cand[r].size(); ++i) {
      const int v = cand[r][i];
      if (midline > 0 && s.base[v].y() > midline) continue;
      if (!fits(v)) continue;
      chosen.push_back(v);
      ++i;
      return true;
    }
    return false;
  };
  for (int cls = 0; cls < 2; ++cls) {  // rigid first
    int missing = 0;
    for (int r = 0; r < kN; ++r) {
      if (kSpecs[r].rigid != (cls == 0)) continue;
      for (int k = 0; k < counts[r]; ++k) {
        bool ok = false;
        if (k == 0 && kSpecs[r].midline > 0) {
          ok = place(r, kSpecs[r].midline);
          next[r] = 0;  // the midline pass skipped others: scan them again
        }
        if (!ok) ok = place(r, 0);
        missing += !ok;
      }
    }
    // A full region spills over into the others of its class.
    for (int r = 0; missing > 0 && r < kN; ++r)
      while (missing > 0 && kSpecs[r].rigid == (cls == 0) && place(r, 0)) --missing;
    if (missing > 0)
      throw std::runtime_error("bead layout: no room for " + std::to_string(count) + " beads");
  }
  return chosen;
}

}  // namespace mother::sim::head
