#include "sim/head_shape.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace mother::sim::head {
namespace {

constexpr float kPi = 3.14159265358979f;
constexpr int kCols = 161;  // incl. the duplicated seam column
constexpr int kRows = 128;

// A smooth curve through knots (piecewise cubic Hermite, Catmull-Rom tangents).
struct Curve {
  std::vector<float> x, y;
  float operator()(float t) const {
    const int n = int(x.size());
    if (t <= x.front()) return y.front();
    if (t >= x.back()) return y.back();
    int i = int(std::upper_bound(x.begin(), x.end(), t) - x.begin()) - 1;
    auto slope = [&](int k) {
      int a = std::max(k - 1, 0), b = std::min(k + 1, n - 1);
      return (y[b] - y[a]) / (x[b] - x[a]);
    };
    float h = x[i + 1] - x[i], s = (t - x[i]) / h;
    float h00 = (1 + 2 * s) * (1 - s) * (1 - s), h10 = s * (1 - s) * (1 - s);
    float h01 = s * s * (3 - 2 * s), h11 = s * s * (s - 1);
    return h00 * y[i] + h10 * h * slope(i) + h01 * y[i + 1] + h11 * h * slope(i + 1);
  }
};

// Mid-sagittal stations from the crown (a pole) down to the neck: height z, front-most x of the
// base shape (without nose, lips, brows), back-most x, half-width. Human adult male-ish sizes:
// head length ~190 mm, width ~150 mm, brow-to-chin ~120 mm.
struct Station {
  float z, xf, xb, w;
};
constexpr Station kStations[] = {
    {172, -80, -80, 0},   {168, -52, -108, 30},  {158, -28, -138, 52},  {140, -9, -160, 66},
    {120, 3, -172, 73},   {100, 9, -176, 75},    {85, 10, -176, 75},    {70, 6, -174, 73},
    {55, 7, -170, 70},    {40, 9, -162, 67},     {25, 12, -150, 63},    {12, 11, -136, 59},
    {0, 8, -126, 56},     {-12, 8, -121, 53},    {-20, 4, -118, 51},    {-30, 6, -116, 49},
    {-40, 1, -115, 48},   {-46, -12, -115, 47},  {-50, -30, -116, 48},  {-56, -42, -118, 49},
    {-70, -47, -121, 51}, {-100, -50, -125, 54}, {-135, -52, -128, 57},
};
constexpr int kStationCount = sizeof(kStations) / sizeof(kStations[0]);

Curve station_curve(float Station::*field) {
  Curve c;
  for (int i = 0; i < kStationCount; ++i) {
    c.x.push_back(float(i));
    c.y.push_back(kStations[i].*field);
  }
  return c;
}

// Nose: ridge height above the base face and half-width, by height z.
const Curve kNoseHeight{{16, 19, 22, 25, 28, 31, 35, 42, 50, 58, 65, 72, 78},
                        {0, 1.5, 7, 14, 19.5, 21, 19.5, 15.5, 11.5, 7.5, 4.5, 2, 0}};
const Curve kNoseWidth{{16, 21, 25, 28, 31, 35, 42, 50, 58, 78},
                       {11, 13, 14, 13.5, 12.5, 11, 9.5, 8.5, 8, 8}};

// The fold, on the +y side as (|y|, z), from the nose wing down past the mouth corner.
constexpr float kFold[][2] = {{17.5, 25}, {21, 17}, {25.5, 9}, {29.5, 1.5}, {31.5, -6}, {32, -12}};

float smooth_max(float a, float b, float k) {
  float h = std::clamp(0.5f + 0.5f * (a - b) / k, 0.f, 1.f);
  return b + (a - b) * h + k * h * (1 - h);
}

}  // namespace

float wrinkle_distance(float y, float z) {
  const float ay = std::fabs(y);
  float best = 1e9f;
  for (size_t i = 0; i + 1 < std::size(kFold); ++i) {
    Eigen::Vector2f a(kFold[i][0], kFold[i][1]), b(kFold[i + 1][0], kFold[i + 1][1]);
    Eigen::Vector2f p(ay, z), ab = b - a;
    float s = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.f, 1.f);
    best = std::min(best, (p - a - s * ab).norm());
  }
  return best;
}

float skin_jaw_weight(const Eigen::Vector3f& p) {
  // Lower edge / upper edge of the transition band between mandible and maxilla skin, by |y|:
  // sharp just below the mouth slit (the lips part there), wide over the cheek.
  static const Curve lo{{0, 18, 26, 36, 50, 70}, {-3.5, -3.5, -5, -9, -14, -16}};
  static const Curve hi{{0, 18, 26, 36, 50, 70}, {1, 1, 5, 13, 19, 12}};
  const float ay = std::fabs(p.y());
  float w = 1.f - smoothstep(lo(ay), hi(ay), p.z());
  w *= smoothstep(-102.f, -68.f, p.x());  // behind the ramus the skin stays with the skull
  w *= smoothstep(-85.f, -47.f, p.z());   // the neck stretches under the chin
  // At the edges of the mouth slit the skin must follow the lip tubes, whose corners move
  // half-way with the jaw (sim/lips.cpp): share the motion near the corners.
  const float s = ay / kMouthHalfWidth, z = p.z();
  const float share = 0.5f * smoothstep(0.5f, 1.f, s) * (1.f - smoothstep(1.1f, 1.6f, s)) *
                      smoothstep(-40.f, -20.f, p.x());
  if (share > 0.f) {
    if (z >= 0.f)
      w = std::max(w, share * (1.f - smoothstep(0.f, 10.f, z)));
    else
      w = std::min(w, 1.f - share * (1.f - smoothstep(0.f, -10.f, z)));
  }
  return w;
}

Skin build_skin(const SpeakerOptions& options, const SpeakerParams& sp) {
  Skin skin;
  skin.cols = kCols;
  skin.rows = kRows;
  const Curve cz = station_curve(&Station::z), cxf = station_curve(&Station::xf),
              cxb = station_curve(&Station::xb), cw = station_curve(&Station::w);

  // Rows: stations re-sampled by arc length, denser on the face.
  const int dense = 4000;
  std::vector<float> ts(dense + 1), cum(dense + 1, 0.f);
  for (int i = 0; i <= dense; ++i) ts[i] = float(kStationCount - 1) * i / dense;
  for (int i = 1; i <= dense; ++i) {
    float a = ts[i - 1], b = ts[i], z = cz(0.5f * (a + b));
    float dz = cz(b) - cz(a);
    float ds = 0.5f * std::hypot(dz, cxf(b) - cxf(a)) + 0.5f * std::hypot(dz, cw(b) - cw(a));
    float dens = 1.f + 1.6f * smoothstep(-72.f, -52.f, z) * (1.f - smoothstep(92.f, 112.f, z)) +
                 1.2f * bump(((z - 15.f) / 40.f) * ((z - 15.f) / 40.f));
    cum[i] = cum[i - 1] + ds * dens;
  }
  std::vector<float> row_t(kRows);
  for (int r = 0, k = 0; r < kRows; ++r) {
    float target = cum[dense] * r / (kRows - 1);
    while (k < dense && cum[k + 1] < target) ++k;
    float f = cum[k + 1] > cum[k] ? (target - cum[k]) / (cum[k + 1] - cum[k]) : 0.f;
    row_t[r] = ts[k] + std::clamp(f, 0.f, 1.f) * (ts[std::min(k + 1, dense)] - ts[k]);
  }

  Mesh& m = skin.mesh;
  const int n = kCols * kRows;
  m.positions.resize(n);
  m.uv.resize(n);
  skin.cos_theta.resize(n);
  std::vector<float> sin_theta(n);
  for (int r = 0; r < kRows; ++r) {
    const float t = row_t[r], z = cz(t), xf = cxf(t), xb = cxb(t), w = cw(t);
    const float xc = 0.5f * (xf + xb), a = 0.5f * (xf - xb);
    const float kf =
        0.2f + 0.3f * smoothstep(-60.f, -40.f, z) * (1.f - smoothstep(100.f, 130.f, z));
    for (int j = 0; j < kCols; ++j) {
      const float u = -1.f + 2.f * j / (kCols - 1);
      const float th = kPi * (0.45f * u + 0.55f * u * u * u);
      float c = std::cos(th), s = std::sin(th);
      if (j == kCols - 1) s = 0.f, c = -1.f;  // exact seam
      if (j == 0) s = 0.f, c = -1.f;
      const float g = c > 0 ? c * (1 + kf * s * s) : c * (1 + 0.12f * s * s);
      Eigen::Vector3f p(xc + a * g, w * s, z);
      // Perioral arch: around the mouth the face follows the dental arch.
      const float y = p.y(), pband = bump(((z + 2.f) / 24.f) * ((z + 2.f) / 24.f));
      const float q = 7.f * (1.f - std::exp(-y * y / (140.f * 7.f)));
      p.x() -= pband * q * smoothstep(0.2f, 0.6f, c);
      const int v = r * kCols + j;
      m.positions[v] = p;
      m.uv[v] = Eigen::Vector2f(float(j) / (kCols - 1), float(r) / (kRows - 1));
      skin.cos_theta[v] = c;
      sin_theta[v] = s;
    }
  }
  // Triangles (CCW from outside: columns go from -y through +x to +y, rows go down).
  for (int r = 0; r + 1 < kRows; ++r)
    for (int j = 0; j + 1 < kCols; ++j) {
      int a = r * kCols + j, b = a + 1, c = a + kCols, d = c + 1;
      m.triangles.push_back({a, b, d});
      m.triangles.push_back({a, d, c});
    }
  m.compute_normals();
  // Make sure the normals point outward (orientation convention of the grid).
  {
    int v = (kRows / 2) * kCols + kCols / 2;  // front, mid-face
    if (m.normals[v].x() < 0) {
      for (auto& t : m.triangles) std::swap(t[1], t[2]);
      m.compute_normals();
    }
  }

  // Face features: compact bumps along the base normal.
  std::vector<Eigen::Vector3f> base = m.positions;
  for (int v = 0; v < n; ++v) {
    const Eigen::Vector3f& p = base[v];
    const float x = p.x(), y = p.y(), z = p.z(), ay = std::fabs(y), c = skin.cos_theta[v];
    auto sq = [](float t) { return t * t; };
    const float front = smoothstep(0.05f, 0.35f, c);
    float d = 0.f;
    const float nw = kNoseWidth(z);
    // Speaker gains multiply (exact for the base speaker's 1).
    const float ns = sp.nose_size, nws = sp.nose_width;
    d += ns * kNoseHeight(z) * bump(sq(y / (nws * nw)));
    d += ns * 6.5f * bump(sq((ay - nws * 14.5f) / (nws * 7.f)) + sq((z - 24.f) / 6.f));  // wings
    d -= 1.5f * bump(sq((ay - nws * 6.5f) / (nws * 3.5f)) + sq((z - 20.5f) / 2.5f));     // nostrils
    d += sp.brow_ridge * 4.f * bump(sq((z - 83.f) / 9.f)) *
         (1.f - smoothstep(38.f, 58.f, ay));                                          // brow ridge
    d -= 8.f * bump(sq((ay - kEyeY) / 17.f) + sq((z - kEyeZ) / 14.f));                // eye sockets
    d += sp.cheekbones * 5.f * bump(sq((ay - 46.f) / 19.f) + sq((z - 33.f) / 15.f));  // cheekbones
    d += sp.chin_fullness * 4.f * bump(sq(y / 17.f) + sq((z + 30.f) / 11.f));         // chin
    d -= 3.f * bump(sq(y / (kMouthHalfWidth + 4.f)) + sq(z / 9.f));  // behind the lips
    d -= 0.7f * bump(sq(y / 4.f) + sq((z - 14.f) / 6.f));            // philtrum
    d += 4.f * bump(sq(y / 12.f) + sq((z + 64.f) / 12.f));           // larynx prominence
    d -= 0.5f * bump(sq(wrinkle_distance(y, z) / 3.5f)) * smoothstep(0.3f, 0.6f, c);  // fold
    if (sp.cheek_fullness_mm != 0.f)  // soft cheeks (buccal fat), below the cheekbones
      d += sp.cheek_fullness_mm * bump(sq((ay - 42.f) / 20.f) + sq((z + 2.f) / 20.f));
    d *= front;
    const float side = smoothstep(0.8f, 0.95f, std::fabs(sin_theta[v]));
    // Ears: the auricle (a rim standing out) with the concha hollow in front of its centre.
    d += side * (13.f * bump(sq((x + 88.f) / 14.f) + sq((z - 45.f) / 28.f)) -
                 6.f * bump(sq((x + 83.f) / 6.5f) + sq((z - 40.f) / 10.f)) -
                 2.5f * bump(sq((x + 91.f) / 5.f) + sq((z - 55.f) / 12.f)));
    m.positions[v] = p + d * m.normals[v];
  }
  // Eyeballs behind the openings; eyelids wrap them.
  for (int e = 0; e < 2; ++e) {
    const float ey = e == 0 ? -kEyeY : kEyeY;
    int best = 0;
    float bd = 1e9f;
    for (int v = 0; v < n; ++v) {
      if (skin.cos_theta[v] < 0.5f) continue;
      float dd = std::hypot(m.positions[v].y() - ey, m.positions[v].z() - kEyeZ);
      if (dd < bd) bd = dd, best = v;
    }
    skin.eye_centre[e] = Eigen::Vector3f(m.positions[best].x() - kEyeRadius + 3.f, ey, kEyeZ);
  }
  for (int v = 0; v < n; ++v) {
    if (skin.cos_theta[v] < 0.5f) continue;
    Eigen::Vector3f& p = m.positions[v];
    for (int e = 0; e < 2; ++e) {
      const Eigen::Vector3f& ec = skin.eye_centre[e];
      float dy = p.y() - ec.y(), dz = p.z() - ec.z();
      float r2 = (kEyeRadius + 1.f) * (kEyeRadius + 1.f) - dy * dy - dz * dz;
      if (r2 <= 0.f || dy * dy / 256.f + dz * dz / 169.f >= 1.f) continue;
      p.x() = smooth_max(p.x(), ec.x() + std::sqrt(r2), 1.5f);
    }
  }

  // Holes: the mouth slit and the eye openings (triangles whose rest centroid is inside).
  std::vector<Eigen::Vector3i> kept;
  std::vector<uint8_t> in_removed(n, 0), in_kept(n, 0);
  for (const auto& t : m.triangles) {
    Eigen::Vector3f g = (base[t[0]] + base[t[1]] + base[t[2]]) / 3.f;
    float c = (skin.cos_theta[t[0]] + skin.cos_theta[t[1]] + skin.cos_theta[t[2]]) / 3.f;
    if (c > 0.5f) {
      const float hw = kMouthHalfWidth - 0.5f;
      float e = 1.f - (g.y() / hw) * (g.y() / hw);
      if (e > 0.f && std::fabs(g.z()) < 4.5f * std::sqrt(e)) continue;
      float ady = std::fabs(std::fabs(g.y()) - kEyeY), dz = g.z() - kEyeZ;
      float f = 1.f - (ady / kEyeHalfWidth) * (ady / kEyeHalfWidth);
      if (f > 0.f && dz < kEyeUpper * f && dz > -kEyeLower * f) {
        for (int k = 0; k < 3; ++k) in_removed[t[k]] = 1;
        continue;
      }
    }
    for (int k = 0; k < 3; ++k) in_kept[t[k]] = 1;
    kept.push_back(t);
  }
  m.triangles = std::move(kept);
  // Snap the eye openings' rims onto the almond curves (the grid would leave them jagged) and
  // lay them on the eyeball.
  for (int v = 0; v < n; ++v) {
    if (!in_removed[v] || !in_kept[v]) continue;
    Eigen::Vector3f& p = m.positions[v];
    const int e = p.y() > 0 ? 1 : 0;
    const Eigen::Vector3f& ec = skin.eye_centre[e];
    const float ady = std::fabs(p.y() - ec.y());
    const float f = std::max(0.f, 1.f - (ady / kEyeHalfWidth) * (ady / kEyeHalfWidth));
    p.z() = base[v].z() > kEyeZ ? kEyeZ + kEyeUpper * f : kEyeZ - kEyeLower * f;
    base[v].z() = p.z();
    const float dy = p.y() - ec.y(), dz = p.z() - ec.z();
    const float r2 = (kEyeRadius + 0.6f) * (kEyeRadius + 0.6f) - dy * dy - dz * dz;
    if (r2 > 0.f) p.x() = ec.x() + std::sqrt(r2);
  }
  m.texture.assign(m.triangles.size(), 0);
  m.specular.assign(m.triangles.size(), 0.08f);
  m.compute_normals();

  // Base colours (multiplied by the albedo texture): hair, brows, nostrils, lash line.
  m.colors.assign(n, Eigen::Vector3f::Ones());
  const Eigen::Vector3f brow = sp.brow_rgb;
  for (int v = 0; v < n; ++v) {
    const Eigen::Vector3f& p = base[v];
    const float y = p.y(), z = p.z(), ay = std::fabs(y), c = skin.cos_theta[v];
    auto sq = [](float t) { return t * t; };
    Eigen::Vector3f col = Eigen::Vector3f::Ones();
    if (c > 0.4f) {
      float zb = 80.f + 3.f * std::sin(kPi * std::clamp((ay - 12.f) / 38.f, 0.f, 1.f));
      float b = bump(sq((z - zb) / 3.2f)) * bump(sq((ay - 31.f) / 20.f));
      col = col + (brow - col) * std::min(1.f, 1.6f * std::sqrt(b));
      float nos =
          bump(sq((ay - sp.nose_width * 6.5f) / (sp.nose_width * 3.8f)) + sq((z - 20.5f) / 2.8f));
      col *= 1.f - 0.85f * nos;
      // Rosier cheeks.
      float rosy = bump(sq((ay - 46.f) / 18.f) + sq((z - 28.f) / 14.f));
      col = col.cwiseProduct(Eigen::Vector3f(1.f + 0.05f * sp.rosiness * rosy,
                                             1.f - 0.05f * sp.rosiness * rosy,
                                             1.f - 0.05f * sp.rosiness * rosy));
      // Lash line along the upper lid, and the dark inside of the mouth slit.
      float ady = std::fabs(ay - kEyeY), dz = z - kEyeZ;
      float f = 1.f - sq(ady / (kEyeHalfWidth + 1.5f));
      if (f > 0.f && dz > 0.f && dz < kEyeUpper * f + 1.5f) col *= 0.45f;
      float e = 1.f - sq(y / kMouthHalfWidth);
      if (e > 0.f && std::fabs(z) < 6.f * std::sqrt(e)) col = Eigen::Vector3f(0.2f, 0.07f, 0.07f);
    }
    m.colors[v] = col;
  }
  (void)options;
  return skin;
}

float hairline(float c) {
  return c >= 0 ? 122.f - 50.f * smoothstep(0.6f, 0.0f, c)
                : 72.f - 70.f * smoothstep(0.f, -0.6f, c);
}

cv::Mat skin_texture(const Skin& skin, int size, uint64_t seed, const SpeakerParams& sp) {
  cv::RNG rng(seed * 0x9E3779B97F4A7C15ull + 12345);
  // The speaker's skin tone (base: linear RGB 0.60, 0.40, 0.31), stored BGR.
  cv::Mat tex(size, size, CV_32FC3, cv::Scalar(sp.skin_rgb.z(), sp.skin_rgb.y(), sp.skin_rgb.x()));
  auto layer = [&](int rows, int cols, double sigma) {
    cv::Mat small(rows, cols, CV_32FC1), big;
    rng.fill(small, cv::RNG::NORMAL, 0.0, sigma);
    cv::resize(small, big, cv::Size(size, size), 0, 0, cv::INTER_CUBIC);
    return big;
  };
  cv::Mat low = layer(12, 12, 0.07 * sp.blotches), mid = layer(96, 96, 0.035 * sp.blotches),
          red = layer(20, 20, 0.05 * sp.redness);
  cv::Mat strands = layer(24, 384, 0.25);  // hair: stretched along v (strands run down)
  cv::Mat fine(size, size, CV_32FC1);
  rng.fill(fine, cv::RNG::NORMAL, 0.0, 0.025 * sp.grain);
  const cv::Vec3f hair(sp.hair_rgb.z(), sp.hair_rgb.y(), sp.hair_rgb.x());  // BGR
  const Mesh& m = skin.mesh;
  for (int r = 0; r < size; ++r) {
    auto* px = tex.ptr<cv::Vec3f>(r);
    const float *l = low.ptr<float>(r), *md = mid.ptr<float>(r), *rd = red.ptr<float>(r),
                *fn = fine.ptr<float>(r), *st = strands.ptr<float>(r);
    // Where this texel lies on the head (bilinear in the grid): for the hairline.
    const float gr = std::min((r + 0.5f) / size * (skin.rows - 1), skin.rows - 1.001f);
    const int r0 = int(gr);
    const float fr = gr - r0;
    for (int c = 0; c < size; ++c) {
      float k = 1.f + l[c] + md[c] + fn[c];
      cv::Vec3f skin_px(px[c][0] * k * (1 - 0.5f * rd[c]), px[c][1] * k * (1 - 0.3f * rd[c]),
                        px[c][2] * k * (1 + 0.4f * rd[c]));
      const float gc = std::min((c + 0.5f) / size * (skin.cols - 1), skin.cols - 1.001f);
      const int c0 = int(gc);
      const float fc = gc - c0;
      auto at = [&](int rr, int cc) { return rr * skin.cols + cc; };
      const float z = (1 - fr) * ((1 - fc) * m.positions[at(r0, c0)].z() +
                                  fc * m.positions[at(r0, c0 + 1)].z()) +
                      fr * ((1 - fc) * m.positions[at(r0 + 1, c0)].z() +
                            fc * m.positions[at(r0 + 1, c0 + 1)].z());
      const float cs = (1 - fc) * skin.cos_theta[at(r0, c0)] + fc * skin.cos_theta[at(r0, c0 + 1)];
      const float hz = hairline(cs) + sp.hairline_mm + 1.5f * st[c];
      const float hmask = smoothstep(hz - 1.5f, hz + 1.5f, z);
      const cv::Vec3f hair_px = hair * (1.f + st[c] + 2.f * fn[c]);
      px[c] = skin_px * (1.f - hmask) + hair_px * hmask;
      for (int ch = 0; ch < 3; ++ch) px[c][ch] = std::clamp(px[c][ch], 0.f, 1.f);
    }
  }
  return tex;
}

}  // namespace mother::sim::head
