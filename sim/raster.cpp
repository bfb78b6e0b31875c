#include "sim/raster.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>

namespace mother::sim {

// ---------------------------------------------------------------------------------------------
// WorkerPool

WorkerPool::WorkerPool(int threads) {
  for (int i = 1; i < std::max(1, threads); ++i) workers_.emplace_back([this] { loop(); });
}

WorkerPool::~WorkerPool() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    quit_ = true;
  }
  cv_start_.notify_all();
  for (auto& t : workers_) t.join();
}

void WorkerPool::work() {
  for (int i; (i = next_.fetch_add(1)) < tasks_;) (*fn_)(i);
}

void WorkerPool::loop() {
  uint64_t seen = 0;
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(mu_);
      cv_start_.wait(lock, [&] { return quit_ || generation_ != seen; });
      if (quit_) return;
      seen = generation_;
    }
    work();
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (--busy_ == 0) cv_done_.notify_all();
    }
  }
}

void WorkerPool::run(int tasks, const std::function<void(int)>& fn) {
  if (tasks <= 0) return;
  if (workers_.empty() || tasks == 1) {
    for (int i = 0; i < tasks; ++i) fn(i);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mu_);
    fn_ = &fn;
    tasks_ = tasks;
    next_ = 0;
    busy_ = int(workers_.size());
    ++generation_;
  }
  cv_start_.notify_all();
  work();
  std::unique_lock<std::mutex> lock(mu_);
  cv_done_.wait(lock, [&] { return busy_ == 0; });
  fn_ = nullptr;
}

// ---------------------------------------------------------------------------------------------
// FrameBuffer

void FrameBuffer::resize(int w, int h) {
  width = w;
  height = h;
  color.assign(size_t(w) * h * 3, 0.f);
  inv_z.assign(size_t(w) * h, 0.f);
  id.assign(size_t(w) * h, 0);
}

void FrameBuffer::clear_rows(int y0, int y1) {
  const size_t a = size_t(y0) * width, b = size_t(y1) * width;
  std::fill(inv_z.begin() + a, inv_z.begin() + b, 0.f);
  std::fill(id.begin() + a, id.begin() + b, uint8_t(0));
}

// ---------------------------------------------------------------------------------------------
// RasterPass

namespace {

// Bilinear sample of a CV_32FC3 texture, clamped at the edges; uv in [0,1], y down.
inline void sample(const cv::Mat& tex, float u, float v, float out[3]) {
  const float x = std::clamp(u, 0.f, 1.f) * tex.cols - 0.5f;
  const float y = std::clamp(v, 0.f, 1.f) * tex.rows - 0.5f;
  const int x0 = std::clamp(int(std::floor(x)), 0, tex.cols - 1);
  const int y0 = std::clamp(int(std::floor(y)), 0, tex.rows - 1);
  const int x1 = std::min(x0 + 1, tex.cols - 1), y1 = std::min(y0 + 1, tex.rows - 1);
  const float fx = std::clamp(x - x0, 0.f, 1.f), fy = std::clamp(y - y0, 0.f, 1.f);
  const float* r0 = tex.ptr<float>(y0);
  const float* r1 = tex.ptr<float>(y1);
  for (int c = 0; c < 3; ++c) {
    const float top = r0[3 * x0 + c] + fx * (r0[3 * x1 + c] - r0[3 * x0 + c]);
    const float bot = r1[3 * x0 + c] + fx * (r1[3 * x1 + c] - r1[3 * x0 + c]);
    out[c] = top + fy * (bot - top);
  }
}

}  // namespace

void RasterPass::begin(const RasterView& view, const Eigen::Matrix4d& view_from_world,
                       bool mirrored, const Eigen::Vector3d& eye_in_world, const Lighting& lights,
                       WorkerPool* pool) {
  view_ = view;
  view_from_world_ = view_from_world.cast<float>();
  mirrored_ = mirrored;
  eye_ = eye_in_world.cast<float>();
  lights_ = lights;
  pool_ = pool;
  tris_.clear();
  gloss_ = false;
}

void RasterPass::set_gloss(float sheen, float wet, float power) {
  gloss_ = sheen > 0 || wet > 0;
  sheen_ = sheen;
  wet_ = wet;
  wet_power_ = power;
  spec_total_ = std::max(1e-3f, lights_.key.intensity + lights_.fill.intensity);
}

RasterPass::Vert RasterPass::project(const ViewVert& v) const {
  Vert o;
  const float iz = 1.f / v.p.z();
  o.x = float(view_.fx * v.p.x() * iz + view_.cx);
  o.y = float(view_.fy * v.p.y() * iz + view_.cy);
  o.iz = iz;
  for (int k = 0; k < kAttr; ++k) o.a[k] = v.attr[k] * iz;
  return o;
}

void RasterPass::setup(const ViewVert* in[3], float spec, const cv::Mat* tex, uint8_t id, Tri* out,
                       int* n) {
  *n = 0;
  // Back-face culling in view space: the outward normal (CCW winding) must face the eye.
  const Eigen::Vector3f nrm = (in[1]->p - in[0]->p).cross(in[2]->p - in[0]->p);
  const float facing = nrm.dot(in[0]->p);
  if (mirrored_ ? facing <= 0 : facing >= 0) return;
  // Near-plane clipping (Sutherland–Hodgman against z = near): up to 4 vertices.
  const float zn = view_.near_mm;
  ViewVert poly[4];
  int m = 0;
  for (int i = 0; i < 3; ++i) {
    const ViewVert& a = *in[i];
    const ViewVert& b = *in[(i + 1) % 3];
    const bool ain = a.p.z() >= zn, bin = b.p.z() >= zn;
    if (ain) poly[m++] = a;
    if (ain != bin) {
      const float t = (zn - a.p.z()) / (b.p.z() - a.p.z());
      ViewVert& c = poly[m++];
      c.p = a.p + t * (b.p - a.p);
      for (int k = 0; k < kAttr; ++k) c.attr[k] = a.attr[k] + t * (b.attr[k] - a.attr[k]);
    }
  }
  if (m < 3) return;
  for (int f = 0; f + 2 < m; ++f) {
    Tri& t = out[*n];
    t.v[0] = project(poly[0]);
    t.v[1] = project(poly[f + 1]);
    t.v[2] = project(poly[f + 2]);
    float area = (t.v[1].x - t.v[0].x) * (t.v[2].y - t.v[0].y) -
                 (t.v[1].y - t.v[0].y) * (t.v[2].x - t.v[0].x);
    if (area < 0) {
      std::swap(t.v[1], t.v[2]);
      area = -area;
    }
    if (!(area > 1e-8f)) continue;
    float xmin = std::min({t.v[0].x, t.v[1].x, t.v[2].x});
    float xmax = std::max({t.v[0].x, t.v[1].x, t.v[2].x});
    float ymin = std::min({t.v[0].y, t.v[1].y, t.v[2].y});
    float ymax = std::max({t.v[0].y, t.v[1].y, t.v[2].y});
    t.xmin = std::max(int(std::ceil(std::max(xmin, -1e6f))), std::max(0, view_.clip_x0));
    t.xmax =
        std::min(int(std::floor(std::min(xmax, 1e6f))), std::min(view_.width, view_.clip_x1) - 1);
    t.ymin = std::max(int(std::ceil(std::max(ymin, -1e6f))), 0);
    t.ymax = std::min(int(std::floor(std::min(ymax, 1e6f))), view_.height - 1);
    if (t.xmin > t.xmax || t.ymin > t.ymax) continue;
    t.spec = spec;
    t.tex = tex;
    t.id = id;
    ++*n;
  }
}

void RasterPass::add(const Mesh& mesh, const Eigen::Matrix4d& world_from_mesh, uint8_t id) {
  const size_t nv = mesh.positions.size(), nt = mesh.triangles.size();
  verts_.resize(nv);
  const Eigen::Matrix4f wm = world_from_mesh.cast<float>();
  const Eigen::Matrix3f R = wm.topLeftCorner<3, 3>();
  const Eigen::Vector3f t = wm.topRightCorner<3, 1>();
  const Eigen::Matrix4f vw = view_from_world_;
  const Light* ls[2] = {&lights_.key, &lights_.fill};
  Eigen::Vector3f ldir[2], lcol[2];  // lcol in BGR
  for (int k = 0; k < 2; ++k) {
    ldir[k] = Eigen::Vector3d(ls[k]->direction[0], ls[k]->direction[1], ls[k]->direction[2])
                  .normalized()
                  .cast<float>();
    lcol[k] = Eigen::Vector3f(ls[k]->color[2], ls[k]->color[1], ls[k]->color[0]) * ls[k]->intensity;
  }
  const float amb = lights_.ambient, shin = lights_.shininess;
  const bool has_uv = mesh.uv.size() == nv, has_col = mesh.colors.size() == nv,
             has_n = mesh.normals.size() == nv;
  const int chunk = 2048;
  const int vtasks = int((nv + chunk - 1) / chunk);
  pool_->run(vtasks, [&](int task) {
    const size_t b = size_t(task) * chunk, e = std::min(nv, b + chunk);
    for (size_t i = b; i < e; ++i) {
      const Eigen::Vector3f pw = R * mesh.positions[i] + t;
      Eigen::Vector3f n = has_n ? Eigen::Vector3f(R * mesh.normals[i]) : Eigen::Vector3f(0, 0, -1);
      const float nl = n.norm();
      if (nl > 0) n /= nl;
      ViewVert& v = verts_[i];
      v.p = vw.topLeftCorner<3, 3>() * pw + vw.topRightCorner<3, 1>();
      const Eigen::Vector3f vd = (eye_ - pw).normalized();
      Eigen::Vector3f diff = Eigen::Vector3f::Constant(amb), spec = Eigen::Vector3f::Zero();
      for (int k = 0; k < 2; ++k) {
        const float d = n.dot(ldir[k]);
        if (d <= 0) continue;
        diff += d * lcol[k];
        const float h = std::max(0.f, n.dot((ldir[k] + vd).normalized()));
        spec += std::pow(h, shin) * lcol[k];
      }
      const Eigen::Vector3f c = has_col ? mesh.colors[i] : Eigen::Vector3f::Ones();
      v.attr[0] = c[2] * diff[0];
      v.attr[1] = c[1] * diff[1];
      v.attr[2] = c[0] * diff[2];
      v.attr[3] = spec[0];
      v.attr[4] = spec[1];
      v.attr[5] = spec[2];
      v.attr[6] = has_uv ? mesh.uv[i].x() : 0.f;
      v.attr[7] = has_uv ? mesh.uv[i].y() : 0.f;
    }
  });
  scratch_.resize(2 * nt);
  counts_.resize(nt);
  const int ttasks = int((nt + chunk - 1) / chunk);
  pool_->run(ttasks, [&](int task) {
    const size_t b = size_t(task) * chunk, e = std::min(nt, b + chunk);
    for (size_t i = b; i < e; ++i) {
      const Eigen::Vector3i& tri = mesh.triangles[i];
      const ViewVert* in[3] = {&verts_[tri[0]], &verts_[tri[1]], &verts_[tri[2]]};
      const int tx = i < mesh.texture.size() ? mesh.texture[i] : -1;
      const cv::Mat* tex =
          tx >= 0 && size_t(tx) < mesh.textures.size() && !mesh.textures[tx].empty()
              ? &mesh.textures[tx]
              : nullptr;
      const float sp = i < mesh.specular.size() ? mesh.specular[i] : 0.f;
      int n = 0;
      setup(in, sp, tex, id, &scratch_[2 * i], &n);
      counts_[i] = uint8_t(n);
    }
  });
  for (size_t i = 0; i < nt; ++i)
    for (int k = 0; k < counts_[i]; ++k) tris_.push_back(scratch_[2 * i + k]);
}

void RasterPass::raster(FrameBuffer* fb, int y0, int y1) const {
  const int W = fb->width;
  float* color = fb->color.data();
  float* depth = fb->inv_z.data();
  uint8_t* ids = fb->id.data();
  for (const Tri& t : tris_) {
    if (t.ymax < y0 || t.ymin >= y1) continue;
    const Vert& a = t.v[0];
    const Vert& b = t.v[1];
    const Vert& c = t.v[2];
    // Edge functions e_i = A x + B y + C, opposite vertex i; all ≥ 0 inside (area > 0).
    const float A[3] = {b.y - c.y, c.y - a.y, a.y - b.y};
    const float B[3] = {c.x - b.x, a.x - c.x, b.x - a.x};
    const float C[3] = {b.x * c.y - c.x * b.y, c.x * a.y - a.x * c.y, a.x * b.y - b.x * a.y};
    const float inv_area = 1.f / (C[0] + C[1] + C[2]);
    // Plane coefficients of 1/z and of every attribute/z.
    float px[1 + kAttr], py[1 + kAttr], pc[1 + kAttr];
    {
      const float q0[1 + kAttr] = {a.iz,   a.a[0], a.a[1], a.a[2], a.a[3],
                                   a.a[4], a.a[5], a.a[6], a.a[7]};
      const float q1[1 + kAttr] = {b.iz,   b.a[0], b.a[1], b.a[2], b.a[3],
                                   b.a[4], b.a[5], b.a[6], b.a[7]};
      const float q2[1 + kAttr] = {c.iz,   c.a[0], c.a[1], c.a[2], c.a[3],
                                   c.a[4], c.a[5], c.a[6], c.a[7]};
      for (int k = 0; k <= kAttr; ++k) {
        px[k] = (A[0] * q0[k] + A[1] * q1[k] + A[2] * q2[k]) * inv_area;
        py[k] = (B[0] * q0[k] + B[1] * q1[k] + B[2] * q2[k]) * inv_area;
        pc[k] = (C[0] * q0[k] + C[1] * q1[k] + C[2] * q2[k]) * inv_area;
      }
    }
    const int ya = std::max(t.ymin, y0), yb = std::min(t.ymax, y1 - 1);
    for (int y = ya; y <= yb; ++y) {
      const float fy = float(y);
      // Span of x where all three edge functions are ≥ 0 (widened by one, then tested exactly).
      float lo = float(t.xmin), hi = float(t.xmax);
      bool empty = false;
      for (int i = 0; i < 3; ++i) {
        const float r = B[i] * fy + C[i];
        if (A[i] > 0)
          lo = std::max(lo, -r / A[i] - 1.f);
        else if (A[i] < 0)
          hi = std::min(hi, -r / A[i] + 1.f);
        else if (r < 0)
          empty = true;
      }
      if (empty || lo > hi) continue;
      const int xa = std::max(t.xmin, int(std::ceil(lo))),
                xb = std::min(t.xmax, int(std::floor(hi)));
      const float r0 = B[0] * fy + C[0], r1 = B[1] * fy + C[1], r2 = B[2] * fy + C[2];
      float rowc[1 + kAttr];
      for (int k = 0; k <= kAttr; ++k) rowc[k] = py[k] * fy + pc[k];
      for (int x = xa; x <= xb; ++x) {
        const float fx = float(x);
        if (A[0] * fx + r0 < 0 || A[1] * fx + r1 < 0 || A[2] * fx + r2 < 0) continue;
        const size_t p = size_t(y) * W + x;
        const float iz = px[0] * fx + rowc[0];
        if (!(iz > depth[p])) continue;
        const float w = 1.f / iz;
        float at[kAttr];
        for (int k = 0; k < kAttr; ++k) at[k] = (px[k + 1] * fx + rowc[k + 1]) * w;
        float tc[3] = {1.f, 1.f, 1.f};
        if (t.tex) sample(*t.tex, at[6], at[7], tc);
        float* o = color + 3 * p;
        o[0] = at[0] * tc[0] + t.spec * at[3];
        o[1] = at[1] * tc[1] + t.spec * at[4];
        o[2] = at[2] * tc[2] + t.spec * at[5];
        if (gloss_) {
          if (t.spec < 0.3f) {
            const float k = sheen_ * t.spec;
            o[0] += k * at[3], o[1] += k * at[4], o[2] += k * at[5];
          } else if (wet_ > 0) {
            const float inv = 1.f / spec_total_;
            for (int c = 0; c < 3; ++c)
              o[c] += wet_ * spec_total_ * std::pow(std::max(0.f, at[3 + c] * inv), wet_power_);
          }
        }
        depth[p] = iz;
        ids[p] = t.id;
      }
    }
  }
}

}  // namespace mother::sim
