// render/avatar_clean.cpp — the avatar's textures cleaned: beads inpainted, make-up recoloured,
// the better view chosen along the border (render/avatar_face.hpp).
#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>

#include "model/points.hpp"
#include "render/avatar_face.hpp"
#include "render/avatar_outline.hpp"

namespace mother::render {

using base::Status;

namespace {

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
  return v[v.size() / 2];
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

// Foreshortening of a triangle in a view: its image area ÷ (its area in mm² × the view's
// (px/mm)²), about the cosine between its normal and the line of sight (0 when not projected).
double facing(const FaceMesh& mesh, const Texture& tx, const ViewTexture& vt, double scale,
              size_t t) {
  const auto& tr = mesh.triangles[t];
  const Eigen::Vector2f a = vt.uv[size_t(tr[1])] - vt.uv[size_t(tr[0])],
                        b = vt.uv[size_t(tr[2])] - vt.uv[size_t(tr[0])];
  const double img = 0.5 * std::abs(double(a.x() * b.y() - a.y() * b.x()));
  const double mm2 =
      0.5 * double((tx.vertices[size_t(tr[1])] - tx.vertices[size_t(tr[0])])
                       .cross(tx.vertices[size_t(tr[2])] - tx.vertices[size_t(tr[0])])
                       .norm());
  return std::isfinite(img) && mm2 > 1e-6 && scale > 0 ? img / (mm2 * scale * scale) : 0;
}

// Mean colour of a triangle's pixels in a view: BGR, CIE chroma (a*, b*), pixel count.
struct TriangleColour {
  Eigen::Vector3d bgr = Eigen::Vector3d::Zero();
  Eigen::Vector2d ab = Eigen::Vector2d::Zero();
  int n = 0;
};
TriangleColour triangle_colour(const FaceMesh& mesh, const ViewTexture& vt, size_t t) {
  TriangleColour out;
  std::vector<cv::Point> p;
  for (int i : mesh.triangles[t]) {
    if (!vt.uv[size_t(i)].allFinite()) return out;
    p.push_back({cvRound(vt.uv[size_t(i)].x() * 16), cvRound(vt.uv[size_t(i)].y() * 16)});
  }
  cv::Rect box = cv::boundingRect(std::vector<cv::Point>{p[0] / 16, p[1] / 16, p[2] / 16});
  box = (box + cv::Size(2, 2)) & cv::Rect(0, 0, vt.bgr.cols, vt.bgr.rows);
  if (box.empty()) return out;
  cv::Mat mask(box.size(), CV_8U, cv::Scalar(0)), lab;
  for (cv::Point& q : p) q -= cv::Point(box.x, box.y) * 16;
  cv::fillConvexPoly(mask, p.data(), 3, cv::Scalar(255), cv::LINE_8, 4);
  cv::cvtColor(vt.bgr(box), lab, cv::COLOR_BGR2Lab);
  for (int y = 0; y < box.height; ++y)
    for (int x = 0; x < box.width; ++x)
      if (mask.at<uint8_t>(y, x)) {
        const cv::Vec3b c = lab.at<cv::Vec3b>(y, x), q = vt.bgr(box).at<cv::Vec3b>(y, x);
        out.ab += Eigen::Vector2d(c[1] - 128.0, c[2] - 128.0);
        out.bgr += Eigen::Vector3d(q[0], q[1], q[2]);
        ++out.n;
      }
  if (out.n) out.ab /= out.n, out.bgr /= out.n;
  return out;
}

// The avatar draws a triangle from the direct view wherever that saw it. Where the direct view
// saw it edge-on (the jaw's sides), its texture is a smear — or, where the measured mesh reaches
// past the face's silhouette, the wall behind the speaker: a pale band along the border. A
// triangle both views saw, the direct one edge-on (facing < grazing_cos), is drawn from the
// mirror view when its colour there is nearer that view's skin (the median chroma of its skin
// triangles) than in the direct view — the test that keeps the nose's ridge direct, whose
// mirror image lies on the profile's silhouette, over the background. The mirror crop's colours
// are first levelled to the direct crop's (a gain per channel, the median ratio over the skin
// triangles both saw squarely): its reflectance and angle make the profile paler. Returns the
// triangles switched.
int prefer_squarer_view(const FaceMesh& mesh, const AvatarFaceOptions& o, Texture* tx) {
  ViewTexture &d = tx->views[0], &m = tx->views[1];
  if (d.bgr.empty() || m.bgr.empty() || o.grazing_cos <= 0) return 0;
  const double sd = view_scale(mesh, *tx, d), sm = view_scale(mesh, *tx, m);
  const size_t T = mesh.triangles.size();
  std::vector<TriangleColour> cd(T), cm(T);
  std::vector<double> fd(T, 0), fm(T, 0);
  std::array<std::vector<double>, 2> ad, am;  // skin chroma samples per view
  for (size_t t = 0; t < T; ++t) {
    if (mesh.triangle_group[t] == 0) continue;
    if (d.triangle_seen[t]) {
      cd[t] = triangle_colour(mesh, d, t), fd[t] = facing(mesh, *tx, d, sd, t);
      if (cd[t].n) ad[0].push_back(cd[t].ab.x()), ad[1].push_back(cd[t].ab.y());
    }
    if (m.triangle_seen[t]) {
      cm[t] = triangle_colour(mesh, m, t), fm[t] = facing(mesh, *tx, m, sm, t);
      if (cm[t].n) am[0].push_back(cm[t].ab.x()), am[1].push_back(cm[t].ab.y());
    }
  }
  if (ad[0].size() < 8 || am[0].size() < 8) return 0;
  const Eigen::Vector2d skin_d(median(ad[0]), median(ad[1])), skin_m(median(am[0]), median(am[1]));
  std::array<std::vector<double>, 3> ratio;
  std::vector<size_t> switched;
  for (size_t t = 0; t < T; ++t) {
    if (!cd[t].n || !cm[t].n) continue;
    if (fd[t] < o.grazing_cos && (cm[t].ab - skin_m).norm() < (cd[t].ab - skin_d).norm())
      switched.push_back(t);
    if (fd[t] >= o.grazing_cos && fm[t] >= o.grazing_cos)
      for (int c = 0; c < 3; ++c)
        if (cm[t].bgr[c] > 8) ratio[size_t(c)].push_back(cd[t].bgr[c] / cm[t].bgr[c]);
  }
  if (switched.empty()) return 0;
  if (ratio[0].size() >= 8 && ratio[1].size() >= 8 && ratio[2].size() >= 8) {
    const cv::Scalar gain(std::clamp(median(ratio[0]), 0.5, 2.0),
                          std::clamp(median(ratio[1]), 0.5, 2.0),
                          std::clamp(median(ratio[2]), 0.5, 2.0));
    cv::Mat f;
    m.bgr.convertTo(f, CV_32FC3);
    cv::multiply(f, gain, f);
    f.convertTo(m.bgr, CV_8UC3);  // saturated
  }
  for (size_t t : switched) d.triangle_seen[t] = 0;
  return int(switched.size());
}

}  // namespace

Status check_texture_fit(const FaceMesh& mesh, const TextureSet& set) {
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

Status clean_textures(const FaceMesh& half, const AvatarFaceOptions& o, TextureSet* set,
                      AvatarFaceStats* stats) {
  std::string why;
  if (!o.check(&why)) return Status::Error(EINVAL, "avatar face: " + why);
  Status s = check_texture_fit(half, *set);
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
  for (Texture& tx : set->textures) st.squarer_view += prefer_squarer_view(half, o, &tx);
  return Status::Ok();
}

Status clean_border(const FaceMesh& mesh, const AvatarFaceOptions& o, TextureSet* set,
                    AvatarFaceStats* stats) {
  Status s = check_texture_fit(mesh, *set);
  if (!s.ok() || o.background_chroma <= 0) return s;
  const size_t T = mesh.triangles.size();
  std::vector<uint8_t> lip(size_t(mesh.vertex_count()), 0), touches(T, 0);
  std::vector<Eigen::Vector2d> frontal(lip.size());
  for (size_t t = 0; t < T; ++t)
    if (mesh.triangle_group[t] == 0)
      for (int i : mesh.triangles[t]) lip[size_t(i)] = 1;
  for (int i = 0; i < mesh.vertex_count(); ++i)
    frontal[size_t(i)] = mesh.vertex_mean.segment<2>(3 * i + 1);
  const std::vector<uint8_t> rim = outer_outline_vertices(frontal, mesh.triangles, lip);
  for (size_t t = 0; t < T; ++t)
    for (int i : mesh.triangles[t]) touches[t] = touches[t] || rim[size_t(i)];

  for (Texture& tx : set->textures)
    for (int v = 0; v < 2; ++v) {
      ViewTexture& vt = tx.views[size_t(v)];
      if (vt.bgr.empty()) continue;
      cv::Mat any(vt.bgr.size(), CV_8U, cv::Scalar(0)), region = any.clone();
      std::vector<double> a, b;
      cv::Mat lab;
      cv::cvtColor(vt.bgr, lab, cv::COLOR_BGR2Lab);  // 8-bit: a*, b* + 128
      cv::Mat inner = any.clone(), lips = any.clone(), keep;
      for (size_t t = 0; t < T; ++t) {
        const auto& tr = mesh.triangles[t];
        bool ok = vt.triangle_seen[t];
        for (int i : tr) ok = ok && vt.uv[size_t(i)].allFinite();
        if (!ok) continue;
        cv::Point p[3];
        for (int k = 0; k < 3; ++k)
          p[k] = {cvRound(vt.uv[size_t(tr[size_t(k)])].x() * 16),
                  cvRound(vt.uv[size_t(tr[size_t(k)])].y() * 16)};
        cv::fillConvexPoly(any, p, 3, cv::Scalar(255), cv::LINE_8, 4);
        // Drawn from this view (render/gl_avatar.cpp: the direct view where it saw, else the
        // mirror), skin, touching the outline: where the wall may show.
        const bool drawn = v == 0 || !tx.views[0].triangle_seen[t];
        if (drawn)
          cv::fillConvexPoly(mesh.triangle_group[t] == 0 ? lips
                             : touches[t]                ? region
                                                         : inner,
                             p, 3, cv::Scalar(255), cv::LINE_8, 4);
      }
      // Never touched: the other triangles drawn from this view and 2 px round them (their
      // bilinear samples at the edges read there).
      cv::dilate(inner | lips, keep, cv::Mat(), {-1, -1}, 2);
      for (int y = 0; y < lab.rows; ++y)
        for (int x = 0; x < lab.cols; ++x)
          if (inner.at<uint8_t>(y, x))
            a.push_back(lab.at<cv::Vec3b>(y, x)[1]), b.push_back(lab.at<cv::Vec3b>(y, x)[2]);
      if (a.size() < 16) continue;
      const double ma = median(a), mb = median(b);
      // Far from skin, in the rim's triangles or outside every triangle; kept where connected to
      // outside the face (the wall), so that eyes, brows, nostrils and the lips inside stay.
      cv::Mat far(lab.size(), CV_8U, cv::Scalar(0));
      for (int y = 0; y < lab.rows; ++y)
        for (int x = 0; x < lab.cols; ++x) {
          const cv::Vec3b c = lab.at<cv::Vec3b>(y, x);
          if ((region.at<uint8_t>(y, x) || !any.at<uint8_t>(y, x)) && !keep.at<uint8_t>(y, x) &&
              std::hypot(c[1] - ma, c[2] - mb) > o.background_chroma)
            far.at<uint8_t>(y, x) = 255;
        }
      cv::Mat labels;
      const int n = cv::connectedComponents(far, labels, 4, CV_32S);
      // Outside the face: the crop's frame (the crop may end inside a triangle that reaches past
      // the face) and the uncovered pixels connected to it (not the mouth's opening, which the
      // lips enclose).
      cv::Mat open_labels, uncovered = any == 0;
      const int m = cv::connectedComponents(uncovered, open_labels, 4, CV_32S);
      std::vector<uint8_t> exterior(size_t(m), 0), outside(size_t(n), 0);
      for (int y = 0; y < lab.rows; ++y)
        for (int x = 0; x < lab.cols; ++x)
          if ((x == 0 || y == 0 || x == lab.cols - 1 || y == lab.rows - 1) &&
              uncovered.at<uint8_t>(y, x))
            exterior[size_t(open_labels.at<int>(y, x))] = 1;
      for (int y = 0; y < lab.rows; ++y)
        for (int x = 0; x < lab.cols; ++x) {
          const bool frame = x == 0 || y == 0 || x == lab.cols - 1 || y == lab.rows - 1;
          if (far.at<uint8_t>(y, x) && (frame || (uncovered.at<uint8_t>(y, x) &&
                                                  exterior[size_t(open_labels.at<int>(y, x))])))
            outside[size_t(labels.at<int>(y, x))] = 1;
        }

      cv::Mat mask(lab.size(), CV_8U, cv::Scalar(0));
      int filled = 0;
      for (int y = 0; y < lab.rows; ++y)
        for (int x = 0; x < lab.cols; ++x)
          if (far.at<uint8_t>(y, x) && outside[size_t(labels.at<int>(y, x))]) {
            mask.at<uint8_t>(y, x) = 255;
            filled += region.at<uint8_t>(y, x) != 0;
          }
      if (!filled) continue;
      vt.bgr = vt.bgr.clone();
      fill_masked(mask, &vt.bgr);
      if (stats) stats->border_pixels_filled += filled;
    }
  return Status::Ok();
}

}  // namespace mother::render
