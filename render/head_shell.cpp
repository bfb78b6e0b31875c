// render/head_shell.cpp — the generic skull, hair and neck behind the avatar face.
#include "render/head_shell.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <map>
#include <utility>

#include "model/face_model.hpp"

namespace mother::render {

using base::Status;

bool HeadShellOptions::check(std::string* why) const {
  auto bad = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  auto in = [](double v, double lo, double hi) { return v >= lo && v <= hi; };
  if (!in(skull_width, 0.8, 1.6)) return bad("skull_width must be in 0.8..1.6");
  if (!in(skull_length, 0.8, 2)) return bad("skull_length must be in 0.8..2");
  if (!in(skull_height, 0.3, 1.2)) return bad("skull_height must be in 0.3..1.2");
  if (!in(skull_top, 0, 1)) return bad("skull_top must be in 0..1");
  if (!in(gap_mm, 0, 20)) return bad("gap_mm must be in 0..20");
  if (!in(neck_width, 0.3, 1)) return bad("neck_width must be in 0.3..1");
  if (!in(neck_depth, 0.5, 2)) return bad("neck_depth must be in 0.5..2");
  if (!in(neck_length, 0, 2)) return bad("neck_length must be in 0..2");
  if (!in(hairline, 0, 1)) return bad("hairline must be in 0..1");
  if (!in(hair_blend_mm, 0, 50)) return bad("hair_blend_mm must be in 0..50");
  if (rings < 8 || rings > 256 || segments < 8 || segments > 256)
    return bad("rings and segments must be in 8..256");
  for (const Eigen::Vector3f* c : {&hair_bgr, &skin_bgr})
    if (!c->allFinite() || c->minCoeff() < 0 || c->maxCoeff() > 255)
      return bad("colours must be BGR in 0..255");
  return true;
}

namespace {

// The median colour of the skin (non-lip) triangles' corners the texture's direct view saw.
bool skin_colour(const FaceMesh& mesh, const TextureSet& set, Eigen::Vector3f* out) {
  if (set.textures.empty() || set.textures[0].views.empty()) return false;
  const ViewTexture& vt = set.textures[0].views[0];
  if (vt.bgr.empty() || vt.bgr.type() != CV_8UC3) return false;
  std::array<std::vector<float>, 3> ch;
  for (size_t t = 0; t < mesh.triangles.size() && t < vt.triangle_seen.size(); ++t) {
    if (!vt.triangle_seen[t] || mesh.triangle_group[t] == 0) continue;
    // The centroid and the corners (inside the crop).
    Eigen::Vector2f c = Eigen::Vector2f::Zero();
    std::array<Eigen::Vector2f, 4> at;
    bool ok = true;
    for (int k = 0; k < 3; ++k) {
      const int vi = mesh.triangles[t][size_t(k)];
      if (size_t(vi) >= vt.uv.size() || !vt.uv[size_t(vi)].allFinite()) ok = false;
      if (!ok) break;
      at[size_t(k)] = vt.uv[size_t(vi)];
      c += at[size_t(k)] / 3;
    }
    if (!ok) continue;
    at[3] = c;
    for (const Eigen::Vector2f& p : at) {
      const int x = int(std::lround(p.x())), y = int(std::lround(p.y()));
      if (x < 0 || y < 0 || x >= vt.bgr.cols || y >= vt.bgr.rows) continue;
      const cv::Vec3b& v = vt.bgr.at<cv::Vec3b>(y, x);
      for (int i = 0; i < 3; ++i) ch[size_t(i)].push_back(v[i]);
    }
  }
  if (ch[0].size() < 16) return false;
  for (int i = 0; i < 3; ++i) {
    auto& v = ch[size_t(i)];
    std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
    (*out)[i] = v[v.size() / 2];
  }
  return true;
}

double smoothstep(double e0, double e1, double x) {
  if (e1 <= e0) return x >= e0 ? 1 : 0;
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

}  // namespace

std::vector<uint8_t> face_outline(const FaceMesh& face) {
  std::map<std::pair<int, int>, int> edges;
  for (const auto& t : face.triangles)
    for (int k = 0; k < 3; ++k) {
      const int a = t[size_t(k)], b = t[size_t((k + 1) % 3)];
      ++edges[{std::min(a, b), std::max(a, b)}];
    }
  const size_t V = size_t(std::max(face.vertex_count(), 0));
  std::vector<uint8_t> out(V, 0), lip(V, 0);
  for (size_t t = 0; t < face.triangles.size() && t < face.triangle_group.size(); ++t)
    if (face.triangle_group[t] == 0)
      for (int i : face.triangles[t])
        if (size_t(i) < V) lip[size_t(i)] = 1;
  for (const auto& [e, n] : edges)
    if (n == 1)
      for (int i : {e.first, e.second})
        if (size_t(i) < V && !lip[size_t(i)]) out[size_t(i)] = 1;
  return out;
}

Status build_head_shell(const FaceMesh& face, const TextureSet* textures, const HeadShellOptions& o,
                        HeadShell* out) {
  std::string why;
  if (!o.check(&why)) return Status::Error(EINVAL, "head shell: " + why);
  const int V = face.vertex_count();
  if (V < 3 || !face.vertex_mean.allFinite() || !face.vertex_basis.allFinite())
    return Status::Error(Status::kBadInput, "head shell: the face mesh is empty or not finite");
  std::vector<Eigen::Vector3f> rest;
  face.vertices(model::Params::Zero(), &rest);
  const std::vector<uint8_t> border = face_outline(face);
  double ymax = 0, zmin = 1e9, zmax = -1e9, xmean = 0;
  for (const Eigen::Vector3f& x : rest) {
    ymax = std::max(ymax, double(std::abs(x.y())));
    zmin = std::min(zmin, double(x.z())), zmax = std::max(zmax, double(x.z()));
    xmean += x.x() / V;
  }
  const double W = 2 * ymax, H = zmax - zmin;
  if (!(W > 10 && H > 10))
    return Status::Error(Status::kBadInput, "head shell: the face mesh is smaller than 10 mm");
  HeadShell s;
  const double ay = o.skull_width * W / 2, ax = o.skull_length * ay, az = o.skull_height * H;
  const double zc = zmax + o.skull_top * H - az;
  // The skull's surface meets the face's outline: its centre where the median outline vertex
  // inside the skull's outline lies on the surface, then gap_mm further back.
  std::vector<double> xcs;
  for (int i = 0; i < V; ++i) {
    if (!border[size_t(i)]) continue;
    const Eigen::Vector3d p = rest[size_t(i)].cast<double>();
    const double u = (p.y() / ay) * (p.y() / ay) + ((p.z() - zc) / az) * ((p.z() - zc) / az);
    if (u < 1) xcs.push_back(p.x() - ax * std::sqrt(1 - u));
  }
  double xc = xmean - ax;
  if (!xcs.empty()) {
    std::nth_element(xcs.begin(), xcs.begin() + long(xcs.size() / 2), xcs.end());
    xc = xcs[xcs.size() / 2];
  }
  xc -= o.gap_mm;
  s.skull_centre = {xc, 0, zc};
  s.skull_axes = {ax, ay, az};
  // The neck: under the skull's front half, behind the face's lower part.
  const double ny = o.neck_width * W / 2, nx = o.neck_depth * ny;
  const double nz_top = zc - 0.3 * az, nz_bottom = zmin - o.neck_length * H;
  const double ncx = xc + 0.25 * ax;
  Eigen::Vector3f skin = o.skin_bgr;
  if (textures) skin_colour(face, *textures, &skin);
  s.skin_bgr = skin;
  // Hair: above the hairline at the front, dropping to the nape behind the skull's centre.
  const double z_front_hair = zmax - o.hairline * H;
  auto hair_weight = [&](const Eigen::Vector3d& p) {
    const double back = std::max(0.0, xc + 0.35 * ax - p.x());  // mm behind the temples
    const double z_hair = z_front_hair - 1.1 * back;
    return smoothstep(z_hair - o.hair_blend_mm / 2, z_hair + o.hair_blend_mm / 2, p.z());
  };
  auto add = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& n, const Eigen::Vector3f& c) {
    s.vertices.push_back(p.cast<float>());
    s.normals.push_back(n.normalized().cast<float>());
    s.bgr.push_back(c);
    return int(s.vertices.size()) - 1;
  };
  const int R = o.rings, S = o.segments;
  // Skull: rings 1..R-1 of S vertices, then the two poles.
  const Eigen::Vector3d c(xc, 0, zc);
  for (int i = 1; i < R; ++i) {
    const double th = M_PI * i / R;
    for (int j = 0; j < S; ++j) {
      const double ph = 2 * M_PI * j / S;
      const Eigen::Vector3d d(ax * std::sin(th) * std::cos(ph), ay * std::sin(th) * std::sin(ph),
                              az * std::cos(th));
      const Eigen::Vector3d p = c + d;
      const double h = hair_weight(p);
      add(p, Eigen::Vector3d(d.x() / (ax * ax), d.y() / (ay * ay), d.z() / (az * az)),
          (float(1 - h) * skin + float(h) * o.hair_bgr));
    }
  }
  const int top = add(c + Eigen::Vector3d(0, 0, az), {0, 0, 1}, o.hair_bgr);
  const int bottom = add(c - Eigen::Vector3d(0, 0, az), {0, 0, -1}, skin);
  auto ring = [&](int i, int j) { return (i - 1) * S + (j % S); };  // i in 1..R-1
  for (int j = 0; j < S; ++j) {
    s.triangles.push_back({top, ring(1, j), ring(1, j + 1)});
    s.triangles.push_back({ring(R - 1, j), bottom, ring(R - 1, j + 1)});
  }
  for (int i = 1; i + 1 < R; ++i)
    for (int j = 0; j < S; ++j) {
      s.triangles.push_back({ring(i, j), ring(i + 1, j), ring(i, j + 1)});
      s.triangles.push_back({ring(i, j + 1), ring(i + 1, j), ring(i + 1, j + 1)});
    }
  // Neck: an open elliptic cylinder, a little darker (in the head's shadow).
  const int NR = 6, first = int(s.vertices.size());
  const Eigen::Vector3f neck_bgr = 0.85f * skin;
  for (int k = 0; k <= NR; ++k) {
    const double z = nz_top + (nz_bottom - nz_top) * k / NR;
    for (int j = 0; j < S; ++j) {
      const double ph = 2 * M_PI * j / S;
      add({ncx + nx * std::cos(ph), ny * std::sin(ph), z},
          {std::cos(ph) / nx, std::sin(ph) / ny, 0}, neck_bgr);
    }
  }
  auto nv = [&](int k, int j) { return first + k * S + (j % S); };
  for (int k = 0; k < NR; ++k)
    for (int j = 0; j < S; ++j) {
      s.triangles.push_back({nv(k, j), nv(k + 1, j), nv(k, j + 1)});
      s.triangles.push_back({nv(k, j + 1), nv(k + 1, j), nv(k + 1, j + 1)});
    }
  *out = std::move(s);
  return Status::Ok();
}

int shell_triangle_arrays(const HeadShell& shell, float light, const Eigen::Vector3f& light_in_head,
                          std::vector<float>* pos, std::vector<float>* rgb) {
  const Eigen::Vector3f l = light_in_head.normalized();
  for (const auto& t : shell.triangles)
    for (int i : t) {
      const Eigen::Vector3f& x = shell.vertices[size_t(i)];
      const float lambert = std::max(shell.normals[size_t(i)].dot(l), 0.f) / l.x();
      const float shade = 1 - light + light * std::min(lambert, 1.25f);
      const Eigen::Vector3f c = (shade * shell.bgr[size_t(i)] / 255.f).cwiseMin(1.f);
      pos->insert(pos->end(), {x.x(), x.y(), x.z()});
      rgb->insert(rgb->end(), {c[2], c[1], c[0]});
    }
  return int(shell.triangles.size());
}

}  // namespace mother::render
