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

// Median image scale of a view, pixels per mm, over its seen triangles' edges.
double view_scale(const FaceMesh& mesh, const Texture& tx, const ViewTexture& vt) {
  std::vector<double> s;
  for (size_t t = 0; t < mesh.triangles.size() && t < vt.triangle_seen.size(); ++t) {
    if (!vt.triangle_seen[t]) continue;
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.triangles[t][size_t(k)], b = mesh.triangles[t][size_t((k + 1) % 3)];
      const double d3 = (tx.vertices[size_t(a)] - tx.vertices[size_t(b)]).norm();
      const Eigen::Vector2f du = vt.uv[size_t(a)] - vt.uv[size_t(b)];
      if (d3 > 1e-3 && du.allFinite()) s.push_back(du.norm() / d3);
    }
  }
  if (s.empty()) return 0;
  std::nth_element(s.begin(), s.begin() + long(s.size() / 2), s.end());
  return s[s.size() / 2];
}

// Fills the masked pixels from their surroundings: onion-peel (each ring the mean of its known
// 8-neighbours), then Jacobi sweeps of the Laplace equation (a harmonic fill: smooth, no
// seams). Our own, because render/ does not link OpenCV's photo module (cv::inpaint); for
// discs a few pixels wide the two agree to the noise.
void fill_masked(const cv::Mat& mask, cv::Mat* bgr) {
  cv::Mat known = mask == 0;
  cv::Mat f;
  bgr->convertTo(f, CV_32FC3);
  const int H = f.rows, W = f.cols;
  std::vector<cv::Point> todo;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      if (!known.at<uint8_t>(y, x)) todo.push_back({x, y});
  const std::vector<cv::Point> all = todo;
  while (!todo.empty()) {
    std::vector<cv::Point> next, ring;
    std::vector<cv::Vec3f> val;
    for (const cv::Point& p : todo) {
      cv::Vec3f s(0, 0, 0);
      int n = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int x = p.x + dx, y = p.y + dy;
          if ((dx || dy) && x >= 0 && y >= 0 && x < W && y < H && known.at<uint8_t>(y, x))
            s += f.at<cv::Vec3f>(y, x), ++n;
        }
      if (n) {
        ring.push_back(p);
        val.push_back(s / float(n));
      } else {
        next.push_back(p);
      }
    }
    if (ring.empty()) return;  // nothing known at all
    for (size_t k = 0; k < ring.size(); ++k) {
      f.at<cv::Vec3f>(ring[k]) = val[k];
      known.at<uint8_t>(ring[k]) = 255;
    }
    todo.swap(next);
  }
  for (int it = 0; it < 40; ++it)
    for (const cv::Point& p : all) {
      cv::Vec3f s(0, 0, 0);
      int n = 0;
      for (const cv::Point d :
           {cv::Point(1, 0), cv::Point(-1, 0), cv::Point(0, 1), cv::Point(0, -1)}) {
        const cv::Point q = p + d;
        if (q.x >= 0 && q.y >= 0 && q.x < W && q.y < H) s += f.at<cv::Vec3f>(q), ++n;
      }
      f.at<cv::Vec3f>(p) = s / float(n);
    }
  cv::Mat out;
  f.convertTo(out, CV_8UC3);
  out.copyTo(*bgr, mask);
}

// Inpaints the beads seen in one view; returns the number of beads.
// *unplaced counts the green blobs inpainted that no bead of the model placed.
int inpaint_beads(const FaceMesh& mesh, const Texture& tx, const AvatarFaceOptions& o,
                  ViewTexture* vt, int* pixels, int* unplaced) {
  if (vt->bgr.empty()) return 0;
  const double scale = view_scale(mesh, tx, *vt);
  if (scale <= 0) return 0;
  std::vector<uint8_t> seen(model::kBeads, 0);  // a bead is seen where a seen triangle uses it
  for (size_t t = 0; t < mesh.triangles.size() && t < vt->triangle_seen.size(); ++t)
    if (vt->triangle_seen[t])
      for (int i : mesh.triangles[t])
        if (i < model::kBeads) seen[size_t(i)] = 1;
  const double r = 0.5 * o.bead_diameter_mm * scale + o.bead_margin_px;
  cv::Mat mask(vt->bgr.size(), CV_8U, cv::Scalar(0));
  int beads = 0;
  for (int i = 0; i < model::kBeads; ++i) {
    const Eigen::Vector2f uv = vt->uv[size_t(i)];
    if (!seen[size_t(i)] || !uv.allFinite()) continue;
    const cv::Point c(int(std::lround(uv.x())), int(std::lround(uv.y())));
    if (c.x < -r || c.y < -r || c.x > mask.cols + r || c.y > mask.rows + r) continue;
    ++beads;
    cv::circle(mask, c, int(std::ceil(r)), cv::Scalar(255), cv::FILLED);
    // A bead seen obliquely or slightly off its measured centre: take the greenish pixels
    // around it too (G above both R and B), within twice the radius.
    const int R = int(std::ceil(2 * r));
    const cv::Rect box =
        cv::Rect(c.x - R, c.y - R, 2 * R + 1, 2 * R + 1) & cv::Rect(0, 0, mask.cols, mask.rows);
    for (int y = box.y; y < box.y + box.height; ++y)
      for (int x = box.x; x < box.x + box.width; ++x) {
        if ((x - c.x) * (x - c.x) + (y - c.y) * (y - c.y) > R * R) continue;
        const cv::Vec3b p = vt->bgr.at<cv::Vec3b>(y, x);
        if (int(p[1]) - std::max<int>(p[0], p[2]) > 15) mask.at<uint8_t>(y, x) = 255;
      }
  }
  // Beads the model does not place (a camera-only model leaves out beads it never named, or
  // names them elsewhere; a bead may sit on a triangle, not at a vertex): every blob of bead
  // green (G above both R and B by 15) over the seen triangles — grown by the bead's radius —
  // no larger than a bead seen at twice its size. Skin, lips and teeth are never green-dominant;
  // a larger green region (a shirt, a backdrop) is not a bead and stays.
  cv::Mat face(vt->bgr.size(), CV_8U, cv::Scalar(0));
  for (size_t t = 0; t < mesh.triangles.size() && t < vt->triangle_seen.size(); ++t) {
    if (!vt->triangle_seen[t]) continue;
    cv::Point p[3];
    bool ok = true;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector2f uv = vt->uv[size_t(mesh.triangles[t][size_t(k)])];
      ok &= uv.allFinite() && std::abs(uv.x()) < 1e6f && std::abs(uv.y()) < 1e6f;
      if (ok) p[k] = cv::Point(int(std::lround(uv.x())), int(std::lround(uv.y())));
    }
    if (ok) cv::fillConvexPoly(face, p, 3, cv::Scalar(255));
  }
  const int grow = int(std::ceil(r));
  cv::dilate(face, face,
             cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * grow + 1, 2 * grow + 1}));
  cv::Mat green(vt->bgr.size(), CV_8U, cv::Scalar(0));
  for (int y = 0; y < green.rows; ++y)
    for (int x = 0; x < green.cols; ++x) {
      if (!face.at<uint8_t>(y, x) || mask.at<uint8_t>(y, x)) continue;
      const cv::Vec3b p = vt->bgr.at<cv::Vec3b>(y, x);
      if (int(p[1]) - std::max<int>(p[0], p[2]) > 15) green.at<uint8_t>(y, x) = 255;
    }
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(green, labels, stats, centroids, 8, CV_32S);
  const double max_area = M_PI * 4 * r * r;
  cv::Mat extra(vt->bgr.size(), CV_8U, cv::Scalar(0));
  for (int k = 1; k < n; ++k) {
    const int area = stats.at<int>(k, cv::CC_STAT_AREA);
    if (area < 2 || area > max_area) continue;  // a stray pixel; not a bead
    extra.setTo(255, labels == k);
    ++*unplaced;  // fragments next to a placed bead's disc count too: an upper bound
  }
  if (!beads && !*unplaced) return 0;
  // Their anti-aliased rim (skin and green mixed, below the threshold): the margin around them.
  const int m = int(std::ceil(o.bead_margin_px));
  cv::dilate(extra, extra, cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * m + 1, 2 * m + 1}));
  mask |= extra;
  cv::dilate(mask, mask, cv::getStructuringElement(cv::MORPH_ELLIPSE, {3, 3}));
  *pixels += cv::countNonZero(mask);
  fill_masked(mask, &vt->bgr);
  return beads;
}

// Recolours the make-up inside the seen lip triangles of one view; returns the pixels changed.
int recolour_lips(const FaceMesh& mesh, const AvatarFaceOptions& o, ViewTexture* vt) {
  if (vt->bgr.empty()) return 0;
  cv::Mat region(vt->bgr.size(), CV_8U, cv::Scalar(0));
  constexpr int kShift = 4;  // sub-pixel corners
  for (size_t t = 0; t < mesh.triangles.size() && t < vt->triangle_seen.size(); ++t) {
    if (mesh.triangle_group[t] != 0 || !vt->triangle_seen[t]) continue;
    cv::Point p[3];
    bool ok = true;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector2f uv = vt->uv[size_t(mesh.triangles[t][size_t(k)])];
      ok &= uv.allFinite();
      p[k] = cv::Point(int(std::lround(uv.x() * 16)), int(std::lround(uv.y() * 16)));
    }
    if (ok) cv::fillConvexPoly(region, p, 3, cv::Scalar(255), cv::LINE_8, kShift);
  }
  if (!cv::countNonZero(region)) return 0;
  const int m = int(std::ceil(o.lip_margin_px));
  cv::dilate(region, region, cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * m + 1, 2 * m + 1}));
  // Per-pixel weight: 0 below min_blueness/2, 1 from min_blueness on.
  const double t1 = o.min_blueness, t0 = 0.5 * o.min_blueness;
  cv::Mat w(vt->bgr.size(), CV_32F, cv::Scalar(0));
  for (int y = 0; y < w.rows; ++y)
    for (int x = 0; x < w.cols; ++x) {
      if (!region.at<uint8_t>(y, x)) continue;
      const cv::Vec3b p = vt->bgr.at<cv::Vec3b>(y, x);
      const double sum = double(p[0]) + p[1] + p[2];
      if (sum <= 0) continue;
      const double bl = (double(p[0]) - std::max(p[1], p[2])) / sum;
      w.at<float>(y, x) = float(std::clamp((bl - t0) / (t1 - t0), 0.0, 1.0));
    }
  // Soft edge: the weight spreads a little to the neighbours, never drops below its own value.
  cv::Mat soft;
  cv::GaussianBlur(w, soft, {5, 5}, 1.0);
  w = cv::max(w, soft);
  w.setTo(0, region == 0);
  cv::Mat lab;
  vt->bgr.convertTo(lab, CV_32FC3, 1.0 / 255);
  cv::cvtColor(lab, lab, cv::COLOR_BGR2Lab);
  cv::Mat target(1, 1, CV_32FC3,
                 cv::Scalar(o.lip_bgr[0] / 255.0, o.lip_bgr[1] / 255.0, o.lip_bgr[2] / 255.0));
  cv::cvtColor(target, target, cv::COLOR_BGR2Lab);
  const cv::Vec3f tl = target.at<cv::Vec3f>(0, 0);
  int changed = 0;
  for (int y = 0; y < w.rows; ++y)
    for (int x = 0; x < w.cols; ++x) {
      const float a = w.at<float>(y, x);
      if (a <= 0) continue;
      cv::Vec3f& c = lab.at<cv::Vec3f>(y, x);
      c[1] = (1 - a) * c[1] + a * tl[1];  // chroma only: c[0] (lightness, the shading) stays
      c[2] = (1 - a) * c[2] + a * tl[2];
      ++changed;
    }
  cv::cvtColor(lab, lab, cv::COLOR_Lab2BGR);
  cv::Mat out;
  lab.convertTo(out, CV_8UC3, 255.0);
  out.copyTo(vt->bgr, w > 0);
  return changed;
}

Status check_fits(const FaceMesh& mesh, const TextureSet& set) {
  const size_t V = size_t(mesh.vertex_count()), T = mesh.triangles.size();
  for (size_t i = 0; i < set.textures.size(); ++i) {
    const Texture& tx = set.textures[i];
    bool ok = tx.vertices.size() == V;
    for (const ViewTexture& vt : tx.views)
      ok = ok && vt.uv.size() == V && vt.inv_depth.size() == V && vt.triangle_seen.size() == T;
    if (!ok)
      return Status::Error(Status::kBadInput,
                           "avatar face: texture " + std::to_string(i) + " (" + tx.posture +
                               ") does not fit the mesh (" + std::to_string(V) + " vertices, " +
                               std::to_string(T) + " triangles): capture the textures again");
  }
  return Status::Ok();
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

  return true;
}

Status clean_textures(const FaceMesh& half, const AvatarFaceOptions& o, TextureSet* set,
                      AvatarFaceStats* stats) {
  std::string why;
  if (!o.check(&why)) return Status::Error(EINVAL, "avatar face: " + why);
  Status s = check_fits(half, *set);
  if (!s.ok()) return s;
  AvatarFaceStats local;
  AvatarFaceStats& st = stats ? *stats : local;
  for (Texture& tx : set->textures)
    for (ViewTexture& vt : tx.views) {
      vt.bgr = vt.bgr.clone();  // never write into a crop another set shares
      st.beads_inpainted +=
          inpaint_beads(half, tx, o, &vt, &st.inpainted_pixels, &st.unplaced_green_blobs);
      st.recoloured_pixels += recolour_lips(half, o, &vt);
    }
  return Status::Ok();
}

Status build_avatar_face(const model::FaceModel& model, const FaceMesh& half,
                         const TextureSet& textures, const AvatarFaceOptions& o, AvatarFace* out) {
  std::string why;
  if (!o.check(&why)) return Status::Error(EINVAL, "avatar face: " + why);
  Status s = check_fits(half, textures);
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
    // From every seam vertex on the border, both ways: the border edges over vertices within
    // notch_width_mm of the midline (at most 4 edges, up to the next seam vertex).
    std::map<std::pair<int, int>, int> fill;  // border edge c → d -> its kept triangle
    for (int a = 0; a < V; ++a) {
      if (!self[size_t(a)]) continue;
      for (auto* step : {&next, &prev}) {
        int c = a;
        for (int k = 0; k < 4; ++k) {
          const auto it = step->find(c);
          if (it == step->end()) break;
          const int d = it->second.first;
          if (!self[size_t(d)] && std::abs(y_of(d)) > o.notch_width_mm) break;
          fill[step == &next ? std::pair(c, d) : std::pair(d, c)] = it->second.second;
          if (self[size_t(d)]) break;
          c = d;
        }
      }
    }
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
  *out = std::move(f);
  return Status::Ok();
}

}  // namespace mother::render
