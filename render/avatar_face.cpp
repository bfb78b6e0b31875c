// render/avatar_face.cpp — the symmetric, cleaned avatar face.
#include "render/avatar_face.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>

#include "model/points.hpp"
#include "render/avatar_outline.hpp"

namespace mother::render {

using base::Status;

namespace {

// Lip-grid partner of every lip vertex (column c ↔ C − c, same lip and row), −1 elsewhere.
// Quads are lip-major: quad (l, c, r) = quads[(l·C + c)·R + r] with corners (c, r), (c+1, r),
// (c+1, r+1), (c, r+1) — model/mesh.cpp.
std::vector<int> lip_partners(const model::Topology& topo, int V) {
  std::vector<int> partner(size_t(V), -1);
  const int C = topo.lip_cols, R = topo.lip_rows;
  if (int(topo.quads.size()) != 2 * C * R) return partner;
  for (int l = 0; l < 2; ++l)
    for (int c = 0; c < C; ++c)
      for (int r = 0; r < R; ++r) {
        const auto& q = topo.quads[size_t((l * C + c) * R + r)];
        const auto& m = topo.quads[size_t((l * C + (C - 1 - c)) * R + r)];
        const int pairs[4][2] = {{q[0], m[1]}, {q[1], m[0]}, {q[2], m[3]}, {q[3], m[2]}};
        for (const auto& p : pairs)
          if (p[0] >= 0 && p[0] < V && p[1] >= 0 && p[1] < V && partner[size_t(p[0])] < 0)
            partner[size_t(p[0])] = p[1];
      }
  return partner;
}

}  // namespace

bool AvatarFaceOptions::check(std::string* why) const {
  auto bad = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (!(seam_tolerance_mm > 0 && seam_tolerance_mm <= 10))
    return bad("seam_tolerance_mm must be in (0, 10]");
  if (!(notch_width_mm >= 0 && notch_width_mm <= 40))
    return bad("notch_width_mm must be in [0, 40]");
  if (!(bead_diameter_mm > 0 && bead_diameter_mm <= 20))
    return bad("bead_diameter_mm must be in (0, 20]");
  if (!(bead_margin_px >= 0 && bead_margin_px <= 20))
    return bad("bead_margin_px must be in [0, 20]");
  if (!(min_blueness > 0 && min_blueness < 1)) return bad("min_blueness must be in (0, 1)");
  if (!(lip_margin_px >= 0 && lip_margin_px <= 20)) return bad("lip_margin_px must be in [0, 20]");
  if (!((lip_bgr.array() >= 0).all() && (lip_bgr.array() <= 255).all()))
    return bad("lip_bgr must be in 0..255");
  std::string w;
  if (!outline.check(&w)) return bad(w.c_str());
  if (!(grazing_cos >= 0 && grazing_cos < 1)) return bad("grazing_cos must be in [0, 1)");
  if (!(background_chroma >= 0 && background_chroma <= 100))
    return bad("background_chroma must be in [0, 100]");

  return true;
}

Status build_avatar_face(const model::FaceModel& model, const FaceMesh& half,
                         const TextureSet& textures, const AvatarFaceOptions& o, AvatarFace* out) {
  std::string why;
  if (!o.check(&why)) return Status::Error(EINVAL, "avatar face: " + why);
  Status s = check_texture_fit(half, textures);
  if (!s.ok()) return s;
  AvatarFace f;
  AvatarFaceStats& st = f.stats;
  const int V = half.vertex_count(), K = int(half.vertex_basis.cols());
  st.half_vertices = V;
  st.half_triangles = int(half.triangles.size());
  const std::vector<int> partner = lip_partners(model.topology, V);
  auto y_of = [&](int i) { return half.vertex_mean[3 * i + 1]; };
  // mirror_self[i]: i is its own mirror (on the seam).
  std::vector<uint8_t> self(size_t(V), 0);
  for (int i = 0; i < V; ++i) {
    const int p = partner[size_t(i)];
    self[size_t(i)] = p >= 0 ? p == i : std::abs(y_of(i)) < o.seam_tolerance_mm;
    st.seam_vertices += self[size_t(i)];
  }
  // New vertices, made on first use: mean/basis rows, source vertex, source-mesh formula.
  std::vector<int> added(size_t(V), -1);
  std::vector<Eigen::Vector3d> new_mean;
  std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>> new_basis;
  f.source.resize(size_t(V));
  for (int i = 0; i < V; ++i) f.source[size_t(i)] = i;
  const Eigen::Vector3d flip_y(1, -1, 1);
  auto mirror_of = [&](int i) {
    if (self[size_t(i)]) return i;
    if (added[size_t(i)] < 0) {
      const int p = partner[size_t(i)];
      Eigen::Vector3d mu;
      Eigen::Matrix<double, 3, Eigen::Dynamic> b(3, K);
      if (p >= 0) {  // exactly on the lip partner (the measured other side of the lips)
        mu = half.vertex_mean.segment<3>(3 * p);
        b = half.vertex_basis.block(3 * p, 0, 3, K);
      } else {  // the reflection: y negated in the mean and in every parameter's direction
        mu = half.vertex_mean.segment<3>(3 * i).cwiseProduct(flip_y);
        b = flip_y.asDiagonal() * half.vertex_basis.block(3 * i, 0, 3, K);
      }
      added[size_t(i)] = V + int(new_mean.size());
      new_mean.push_back(mu);
      new_basis.push_back(b);
      f.source.push_back(i);
    }
    return added[size_t(i)];
  };
  // Triangles: kept ones first (half-mesh order), then the mirrored ones.
  std::vector<std::array<int, 3>> mirrored;
  std::vector<int> mirrored_source;
  for (size_t t = 0; t < half.triangles.size(); ++t) {
    const std::array<int, 3>& tr = half.triangles[t];
    const uint8_t g = half.triangle_group[t];
    if (g != 0) {
      const double cy = (y_of(tr[0]) + y_of(tr[1]) + y_of(tr[2])) / 3;
      if (cy < 0) {
        ++st.dropped_triangles;
        continue;
      }
    }
    f.mesh.triangles.push_back(tr);
    f.mesh.triangle_group.push_back(g);
    f.triangle_source.push_back(int(t));
    if (g == 0) continue;  // the lips are whole already
    bool crossing = false;
    for (int i : tr) crossing |= !self[size_t(i)] && y_of(i) < -o.seam_tolerance_mm;
    st.crossing_triangles += crossing;
    if (self[size_t(tr[0])] && self[size_t(tr[1])] && self[size_t(tr[2])]) {
      ++st.seam_triangles;
      continue;
    }
    mirrored.push_back({mirror_of(tr[0]), mirror_of(tr[2]), mirror_of(tr[1])});  // winding flips
    mirrored_source.push_back(int(t));
  }
  f.triangle_kind.assign(f.mesh.triangles.size(), 0);
  for (size_t k = 0; k < mirrored.size(); ++k) {
    f.mesh.triangles.push_back(mirrored[k]);
    f.mesh.triangle_group.push_back(half.triangle_group[size_t(mirrored_source[k])]);
    f.triangle_source.push_back(mirrored_source[k]);
    f.triangle_kind.push_back(1);
  }
  st.mirrored_triangles = int(mirrored.size());
  // Seam notches: where the half's border leaves a seam vertex over vertices just off the
  // midline (to the next seam vertex, or out to the face's outline), the half and its mirror
  // image touch only at the seam vertex, leaving a diamond- or V-shaped hole. Close it with a
  // strip between the border chain and its mirror image. Border: directed edges of the kept
  // sewing/skin triangles whose reverse no kept triangle has (the interior is on their left).
  {
    std::map<std::pair<int, int>, int> kept_edge;  // directed edge -> kept triangle
    const size_t kept = f.mesh.triangles.size() - mirrored.size();
    for (size_t t = 0; t < kept; ++t) {
      const auto& tr = f.mesh.triangles[t];
      for (int k = 0; k < 3; ++k) kept_edge[{tr[size_t(k)], tr[size_t((k + 1) % 3)]}] = int(t);
    }
    // Border edges, both ways round: vertex -> (next vertex, triangle), (previous, triangle).
    std::map<int, std::pair<int, int>> next, prev;
    // The lips' outer contour is border too (below the nose); their inner contour, the mouth
    // opening, is not.
    std::vector<uint8_t> outer(size_t(V), 0);
    {
      const int C = model.topology.lip_cols, R = model.topology.lip_rows;
      if (int(model.topology.quads.size()) == 2 * C * R)
        for (int l = 0; l < 2; ++l)
          for (int c = 0; c < C; ++c) {
            const auto& q = model.topology.quads[size_t((l * C + c) * R)];
            for (int k : {0, 1})
              if (q[size_t(k)] >= 0 && q[size_t(k)] < V) outer[size_t(q[size_t(k)])] = 1;
          }
    }
    for (const auto& [e, t] : kept_edge)
      if ((f.mesh.triangle_group[size_t(t)] != 0 ||
           (outer[size_t(e.first)] && outer[size_t(e.second)])) &&
          !kept_edge.count({e.second, e.first})) {
        next[e.first] = {e.second, t};
        prev[e.second] = {e.first, t};
      }
    // A border edge is medial when, seen from the front, nothing of the kept half lies between
    // it and the midline (at a quarter, half and three quarters of its length): the half's
    // border faces the midline there, and its mirror image faces it back across a gap (a
    // speaker whose beads leave the nose's ridge or the forehead's middle bare).
    auto z_of = [&](int i) { return half.vertex_mean[3 * i + 2]; };
    auto medial = [&](int c, int d) {
      for (double u : {0.25, 0.5, 0.75}) {
        const double ym = (1 - u) * y_of(c) + u * y_of(d), zm = (1 - u) * z_of(c) + u * z_of(d);
        if (ym <= o.seam_tolerance_mm) return false;
        for (size_t t = 0; t < kept; ++t) {  // the triangle's span along the line z = zm
          const auto& tr = f.mesh.triangles[t];
          double lo = 1e9, hi = -1e9;
          for (int k = 0; k < 3; ++k) {
            const int p = tr[size_t(k)], q = tr[size_t((k + 1) % 3)];
            const double zp = z_of(p), zq = z_of(q);
            if ((zp - zm) * (zq - zm) > 0 || zp == zq) continue;
            const double y = y_of(p) + (zm - zp) / (zq - zp) * (y_of(q) - y_of(p));
            lo = std::min(lo, y), hi = std::max(hi, y);
          }
          if (lo < ym - 0.5 && hi > 0.5) return false;
        }
      }
      return true;
    };
    // From every seam vertex on the border, both ways: the border edges over vertices within
    // notch_width_mm of the midline (at most 4 edges), or medial ones (at most 24), up to the
    // next seam vertex.
    std::map<std::pair<int, int>, int> fill;  // border edge c → d -> its kept triangle
    for (int a = 0; a < V; ++a) {
      if (!self[size_t(a)]) continue;
      for (auto* step : {&next, &prev}) {
        int c = a;
        for (int k = 0; k < 24; ++k) {
          const auto it = step->find(c);
          if (it == step->end()) break;
          const int d = it->second.first;
          const bool near = self[size_t(d)] || std::abs(y_of(d)) <= o.notch_width_mm;
          if (!(near && k < 4) && !medial(c, d)) break;
          fill[step == &next ? std::pair(c, d) : std::pair(d, c)] = it->second.second;
          if (self[size_t(d)]) break;
          c = d;
        }
      }
    }
    // Medial edges anywhere on the border, not only in a chain from a seam vertex (where the
    // half's nose, say, reaches the midline between them): each closes to its mirror image.
    for (const auto& [c, nt] : next)
      if (!fill.count({c, nt.first}) && medial(c, nt.first)) fill[{c, nt.first}] = nt.second;
    auto add = [&](int p, int q, int r, int source) {
      if (p == q || q == r || p == r) return;
      f.mesh.triangles.push_back({p, q, r});
      f.mesh.triangle_group.push_back(2);
      f.triangle_source.push_back(f.triangle_source[size_t(source)]);
      f.triangle_kind.push_back(2);
      ++st.seam_fill_triangles;
    };
    // The strip between border edge c → d and its mirror image M(d) → M(c) (the kept edge's
    // reverse and the mirrored one's reverse: windings agree).
    for (const auto& [e, t] : fill) {
      const int c = e.first, d = e.second;
      add(d, c, mirror_of(c), t);
      add(d, mirror_of(c), mirror_of(d), t);
    }
    st.seam_notches = int(fill.size());
  }
  {  // Holes closed, then the outline's pockets filled (render/avatar_outline.hpp).
    const size_t n = size_t(V) + new_mean.size();
    std::vector<Eigen::Vector3d> pos(n);
    std::vector<Eigen::Vector2d> frontal(n);
    for (size_t i = 0; i < n; ++i) {
      pos[i] = i < size_t(V) ? Eigen::Vector3d(half.vertex_mean.segment<3>(3 * long(i)))
                             : new_mean[i - size_t(V)];
      frontal[i] = pos[i].tail<2>();  // y (the speaker's left), z (up)
    }
    std::vector<uint8_t> lip(n, 0);
    for (size_t t = 0; t < f.mesh.triangles.size(); ++t)
      if (f.mesh.triangle_group[t] == 0)
        for (int i : f.mesh.triangles[t]) lip[size_t(i)] = 1;
    auto take = [&](const BorderFill& b, uint8_t kind) {
      for (size_t k = 0; k < b.triangles.size(); ++k) {
        f.mesh.triangles.push_back(b.triangles[k]);
        f.mesh.triangle_group.push_back(2);
        f.triangle_source.push_back(f.triangle_source[size_t(b.across[k])]);
        f.triangle_kind.push_back(kind);
      }
      return int(b.triangles.size());
    };
    const BorderFill holes = fill_holes(pos, f.mesh.triangles, lip);
    st.holes_closed = holes.filled;
    st.hole_fill_triangles = take(holes, 3);
    const BorderFill pockets = fill_outline_pockets(frontal, f.mesh.triangles, lip, o.outline);
    st.outline_pockets = pockets.filled;
    st.outline_pockets_left = pockets.skipped;
    st.outline_deepest_mm = pockets.deepest_mm;
    st.outline_fill_triangles = take(pockets, 4);
  }

  st.added_vertices = int(new_mean.size());  // after the notches: they may add mirrors
  const int W = V + st.added_vertices;
  f.mesh.vertex_mean.resize(3 * W);
  f.mesh.vertex_basis.resize(3 * W, K);
  f.mesh.vertex_mean.head(3 * V) = half.vertex_mean;
  f.mesh.vertex_basis.topRows(3 * V) = half.vertex_basis;
  for (int k = 0; k < st.added_vertices; ++k) {
    f.mesh.vertex_mean.segment<3>(3 * (V + k)) = new_mean[size_t(k)];
    f.mesh.vertex_basis.block(3 * (V + k), 0, 3, K) = new_basis[size_t(k)];
  }

  // Textures: cleaned on the half mesh, then extended to the full one.
  f.textures = textures;
  if (o.clean && !(s = clean_textures(half, o, &f.textures, &st)).ok()) return s;
  for (Texture& tx : f.textures.textures) {
    const std::vector<Eigen::Vector3f> src = tx.vertices;
    tx.vertices.resize(size_t(W));
    for (int j = V; j < W; ++j) {  // the source mesh Mᵢ by the same rule as the new vertex
      const int i = f.source[size_t(j)], p = partner[size_t(i)];
      tx.vertices[size_t(j)] =
          p >= 0 ? src[size_t(p)]
                 : Eigen::Vector3f(src[size_t(i)].cwiseProduct(flip_y.cast<float>()));
    }
    for (ViewTexture& vt : tx.views) {
      vt.uv.resize(size_t(W));
      vt.inv_depth.resize(size_t(W));
      for (int j = V; j < W; ++j) {
        vt.uv[size_t(j)] = vt.uv[size_t(f.source[size_t(j)])];
        vt.inv_depth[size_t(j)] = vt.inv_depth[size_t(f.source[size_t(j)])];
      }
      const std::vector<uint8_t> seen = vt.triangle_seen;
      vt.triangle_seen.resize(f.mesh.triangles.size());
      for (size_t t = 0; t < f.mesh.triangles.size(); ++t)
        vt.triangle_seen[t] = seen[size_t(f.triangle_source[t])];
    }
    // A triangle this texture saw in neither view (under the nose, facing down at capture)
    // would be left out — a hole; the avatar takes its direct projection instead (the glTF
    // export's rule), a plausible skin colour from just beside it.
    if (!o.fill_unseen) continue;
    ViewTexture& d = tx.views[0];
    for (size_t t = 0; t < f.mesh.triangles.size(); ++t) {
      if (d.triangle_seen[t] || tx.views[1].triangle_seen[t]) continue;
      bool ok = !d.bgr.empty();
      for (int i : f.mesh.triangles[t])
        ok = ok && d.uv[size_t(i)].allFinite() && d.inv_depth[size_t(i)] > 0;
      if (ok) d.triangle_seen[t] = 1, ++st.unseen_filled;
    }
  }
  if (o.clean && !(s = clean_border(f.mesh, o, &f.textures, &st)).ok()) return s;
  *out = std::move(f);
  return Status::Ok();
}

}  // namespace mother::render
