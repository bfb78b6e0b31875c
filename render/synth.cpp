#include "render/synth.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "render/blend.hpp"
#include "render/parts.hpp"
#include "render/raster.hpp"

namespace mother::render {
namespace {

constexpr float kOcclusionMm = 3;  // a sample is hidden only by surfaces this much nearer

// The view of texture `tx` that textures triangle t in view v: v when it saw the triangle there
// (only then, for the tracker: the other view's pixels are lit and foreshortened differently, and
// a triangle hidden at capture time would get its occluder's colours); with `other`, else the
// other view when that saw it (the avatar's look: render/gl_avatar.cpp's rule), else −1.
int source_view(const Texture& tx, int t, int v, bool other) {
  auto saw = [&](int u) {
    const auto& seen = tx.views[size_t(u)].triangle_seen;
    return seen.size() > size_t(t) && seen[size_t(t)];
  };
  return saw(v) ? v : other && saw(1 - v) ? 1 - v : -1;
}

// Texture pixel of the surface point with 3D barycentrics b on triangle t (perspective-correct:
// the projection of Σ bₖXₖ is Σ bₖzₖpₖ / Σ bₖzₖ, so the source camera's depths weight the
// corners' texture pixels).
Eigen::Vector2f source_uv(const ViewTexture& vt, const std::array<int, 3>& tri,
                          const Eigen::Vector3f& b) {
  float w[3], s = 0;
  for (int k = 0; k < 3; ++k) s += (w[k] = b[k] / vt.inv_depth[size_t(tri[size_t(k)])]);
  Eigen::Vector2f uv = Eigen::Vector2f::Zero();
  for (int k = 0; k < 3; ++k) uv += (w[k] / s) * vt.uv[size_t(tri[size_t(k)])];
  return uv;
}

Eigen::Vector3f texel(const ViewTexture& vt, const Eigen::Vector2f& uv) {
  return bilinear_bgr(vt.bgr.data, vt.bgr.step, vt.bgr.cols, vt.bgr.rows, uv.x(), uv.y());
}

}  // namespace

bool SynthOptions::check(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (textures != 1 && textures != 5) return fail("textures must be 1 or 5");
  if (!(sample_spacing_px > 0.05 && sample_spacing_px <= 100))
    return fail("sample_spacing_px must be in (0.05, 100]");
  if (!(zbuffer_scale > 0 && zbuffer_scale <= 1)) return fail("zbuffer_scale must be in (0, 1]");
  return true;
}

struct Synthesizer::Impl {
  const model::FaceModel& model;
  const FaceMesh& mesh;
  const TextureSet& tex;
  const calib::Rig& rig;
  MouthParts parts;
  int ntex = 0;
  int T = 0;  // face triangles
  // Samples (static): triangle, barycentrics; colour per view and texture (NaN-free, have flag).
  std::vector<int> tri_first, sample_tri;
  std::vector<Eigen::Vector3f> bary;
  std::array<std::vector<Eigen::Vector3f>, 2> colour;  // [view][sample * ntex + i]
  std::array<std::vector<uint8_t>, 2> have;
  // Per call.
  std::vector<Eigen::Vector3f> v;
  std::array<std::vector<Eigen::Vector3f>, 2> vv;
  std::array<std::vector<Eigen::Vector2f>, 2> vp;
  std::array<std::vector<uint8_t>, 2> front;
  std::array<std::array<std::vector<Eigen::Vector3f>, 3>, 2> pv;  // parts' view-frame vertices
  std::array<std::array<std::vector<Eigen::Vector2f>, 3>, 2> pp;  // parts' pixels
  int zw = 0, zh = 0;
  std::array<std::vector<float>, 2> zlow, zfull;
  std::array<std::vector<uint8_t>, 2> stencil;  // mouth opening, images path
  std::vector<float> alpha;
  SynthOptions opt;

  Impl(const model::FaceModel& m, const FaceMesh& fm, const TextureSet& t, const calib::Rig& r,
       const SynthOptions& o)
      : model(m), mesh(fm), tex(t), rig(r), parts(MouthParts::build(m, fm)), opt(o) {}

  // Full-resolution synthesis of one view: every facing triangle morphed from each texture
  // that saw it (perspective-correct, bilinear), blended with the αᵢ renormalised over those
  // textures; the mouth parts in their flat colours; one z-buffer for all.
  void draw_image(int view, const ViewCamera& cam, int W, int H, ViewSynthesis* vs) {
    vs->bgr.create(H, W, CV_8UC3);
    vs->mask.create(H, W, CV_8U);
    // memset, not setTo: setTo allocates scratch (the run must stay allocation-free).
    std::memset(vs->bgr.data, 0, vs->bgr.total() * vs->bgr.elemSize());
    std::memset(vs->mask.data, 0, vs->mask.total());
    std::vector<float>& z = zfull[size_t(view)];
    std::fill(z.begin(), z.end(), 0.f);
    int bx0 = W, by0 = H, bx1 = -1, by1 = -1;
    const auto& vvw = vv[size_t(view)];
    const auto& vpw = vp[size_t(view)];
    auto put = [&](int x, int y, const Eigen::Vector3f& bgr) {
      uint8_t* p = vs->bgr.ptr<uint8_t>(y) + 3 * x;
      for (int c = 0; c < 3; ++c) p[c] = uint8_t(std::clamp(bgr[c] + 0.5f, 0.f, 255.f));
      vs->mask.ptr<uint8_t>(y)[x] = 255;
      bx0 = std::min(bx0, x), by0 = std::min(by0, y), bx1 = std::max(bx1, x),
      by1 = std::max(by1, y);
    };
    for (int t = 0; t < T; ++t) {
      if (!front[size_t(view)][size_t(t)]) continue;
      const auto& tr = mesh.triangles[size_t(t)];
      const ViewTexture* src[16];
      float w[16];
      int n = 0;
      float wsum = 0;
      for (int i = 0; i < ntex && n < 16; ++i) {
        const int sv = source_view(tex.textures[size_t(i)], t, view, opt.other_view);
        if (sv < 0) continue;
        src[n] = &tex.textures[size_t(i)].views[size_t(sv)];
        w[n] = alpha[size_t(i)];
        wsum += w[n++];
      }
      if (ntex > 0 && (n == 0 || wsum <= 0)) continue;
      const float iz[3] = {1 / vvw[size_t(tr[0])].z(), 1 / vvw[size_t(tr[1])].z(),
                           1 / vvw[size_t(tr[2])].z()};
      raster_triangle(vpw[size_t(tr[0])], vpw[size_t(tr[1])], vpw[size_t(tr[2])], cam.clip,
                      [&](int x, int y, float l0, float l1, float l2) {
                        const float q0 = l0 * iz[0], q1 = l1 * iz[1], q2 = l2 * iz[2];
                        const float izp = q0 + q1 + q2;
                        float& zb = z[size_t(y) * size_t(W) + size_t(x)];
                        if (izp <= zb) return;
                        zb = izp;
                        const Eigen::Vector3f b(q0 / izp, q1 / izp, q2 / izp);
                        Eigen::Vector3f bgr = Eigen::Vector3f::Constant(128);
                        if (n > 0) {
                          bgr.setZero();
                          for (int k = 0; k < n; ++k)
                            bgr += w[k] * texel(*src[k], source_uv(*src[k], tr, b));
                          bgr /= wsum;
                        }
                        put(x, y, bgr);
                      });
    }
    const auto all = parts.all();
    // The parts show only through the mouth opening: the inner-mouth cup (whose rim is the inner
    // lip contour) is the stencil. Without it the teeth would show where the bead mesh has no
    // skin (the speaker's right cheek) instead of leaving those pixels out of the mask.
    std::vector<uint8_t>& st = stencil[size_t(view)];
    std::memset(st.data(), 0, st.size());
    {
      const auto& pv = this->pv[size_t(view)][2];
      const auto& pp = this->pp[size_t(view)][2];
      for (const auto& tr : all[2]->triangles) {
        if (pv[size_t(tr[0])].z() <= 1e-3f || pv[size_t(tr[1])].z() <= 1e-3f ||
            pv[size_t(tr[2])].z() <= 1e-3f)
          continue;
        raster_triangle(
            pp[size_t(tr[0])], pp[size_t(tr[1])], pp[size_t(tr[2])], cam.clip,
            [&](int x, int y, float, float, float) { st[size_t(y) * size_t(W) + size_t(x)] = 1; });
      }
    }
    for (int p = 0; p < 3; ++p) {
      const auto& pv = this->pv[size_t(view)][size_t(p)];
      const auto& pp = this->pp[size_t(view)][size_t(p)];
      const Part& part = *all[size_t(p)];
      for (size_t k = 0; k < part.triangles.size(); ++k) {
        const auto& tr = part.triangles[k];
        if (pv[size_t(tr[0])].z() <= 1e-3f || pv[size_t(tr[1])].z() <= 1e-3f ||
            pv[size_t(tr[2])].z() <= 1e-3f)
          continue;
        const float iz[3] = {1 / pv[size_t(tr[0])].z(), 1 / pv[size_t(tr[1])].z(),
                             1 / pv[size_t(tr[2])].z()};
        const Eigen::Vector3f bgr = part.triangle_bgr[k];
        raster_triangle(pp[size_t(tr[0])], pp[size_t(tr[1])], pp[size_t(tr[2])], cam.clip,
                        [&](int x, int y, float l0, float l1, float l2) {
                          const float izp = l0 * iz[0] + l1 * iz[1] + l2 * iz[2];
                          const size_t at = size_t(y) * size_t(W) + size_t(x);
                          if (izp <= z[at] || !st[at]) return;
                          z[at] = izp;
                          put(x, y, bgr);
                        });
      }
    }
    vs->roi = bx1 >= bx0 ? cv::Rect(bx0, by0, bx1 - bx0 + 1, by1 - by0 + 1) : cv::Rect();
  }

  void build_samples(double spacing) {
    // Pixels per mm on the mean posture in the direct view: from the neutral texture when there
    // is one, else a nominal 450 mm viewing distance.
    double px_per_mm = rig.K(0, 0) / 450;
    std::vector<Eigen::Vector3f> v0;
    mesh.vertices(model::Params::Zero(), &v0);
    if (!tex.textures.empty()) {
      const ViewTexture& d = tex.textures[0].views[kDirect];
      std::vector<double> r;
      for (int t = 0; t < T; ++t) {
        if (d.triangle_seen.size() <= size_t(t) || !d.triangle_seen[size_t(t)]) continue;
        const auto& tr = mesh.triangles[size_t(t)];
        const double l3 =
            (tex.textures[0].vertices[size_t(tr[0])] - tex.textures[0].vertices[size_t(tr[1])])
                .norm();
        const double l2 = (d.uv[size_t(tr[0])] - d.uv[size_t(tr[1])]).norm();
        if (l3 > 1e-3 && std::isfinite(l2)) r.push_back(l2 / l3);
      }
      if (!r.empty()) {
        std::nth_element(r.begin(), r.begin() + r.size() / 2, r.end());
        px_per_mm = r[r.size() / 2];
      }
    }
    tri_first.assign(size_t(T + 1), 0);
    for (int t = 0; t < T; ++t) {
      const auto& tr = mesh.triangles[size_t(t)];
      const Eigen::Vector3f a = v0[size_t(tr[0])], b = v0[size_t(tr[1])], c = v0[size_t(tr[2])];
      const double area = 0.5 * (b - a).cross(c - a).norm() * px_per_mm * px_per_mm;
      const double lmax = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()}) * px_per_mm;
      const int n = std::clamp(
          int(std::ceil(std::max(std::sqrt(area) / spacing, lmax / (2 * spacing)))), 1, 64);
      tri_first[size_t(t)] = int(bary.size());
      for (int i = 0; i < n; ++i)
        for (int j = 0; i + j < n; ++j) {
          // Centroids of the n² sub-triangles: "up" ones, then "down" ones.
          const float u = (i + 1.f / 3) / n, w = (j + 1.f / 3) / n;
          bary.emplace_back(1 - u - w, u, w);
          sample_tri.push_back(t);
          if (i + j < n - 1) {
            const float u2 = (i + 2.f / 3) / n, w2 = (j + 2.f / 3) / n;
            bary.emplace_back(1 - u2 - w2, u2, w2);
            sample_tri.push_back(t);
          }
        }
    }
    tri_first[size_t(T)] = int(bary.size());
    const size_t N = bary.size();
    for (int view = 0; view < 2; ++view) {
      colour[size_t(view)].assign(N * size_t(std::max(ntex, 1)), Eigen::Vector3f::Constant(128));
      have[size_t(view)].assign(N * size_t(std::max(ntex, 1)), 0);
      for (int i = 0; i < ntex; ++i) {
        const Texture& tx = tex.textures[size_t(i)];
        for (size_t s = 0; s < N; ++s) {
          const int t = sample_tri[s], sv = source_view(tx, t, view, opt.other_view);
          if (sv < 0) continue;
          const ViewTexture& vt = tx.views[size_t(sv)];
          colour[size_t(view)][s * size_t(ntex) + size_t(i)] =
              texel(vt, source_uv(vt, mesh.triangles[size_t(t)], bary[s]));
          have[size_t(view)][s * size_t(ntex) + size_t(i)] = 1;
        }
      }
    }
  }
};

Synthesizer::Synthesizer(const model::FaceModel& model, const FaceMesh& mesh,
                         const TextureSet& textures, const calib::Rig& rig,
                         const SynthOptions& options)
    : options_(options), impl_(std::make_unique<Impl>(model, mesh, textures, rig, options)) {
  Impl& m = *impl_;
  m.T = int(mesh.triangles.size());
  m.ntex = std::min<int>(options.textures, int(textures.textures.size()));
  m.parts.set_colours(textures.teeth_bgr, textures.gums_bgr, textures.mouth_bgr);
  m.build_samples(options.sample_spacing_px);
  const int V = mesh.vertex_count();
  m.v.resize(size_t(V));
  for (int view = 0; view < 2; ++view) {
    m.vv[size_t(view)].resize(size_t(V));
    m.vp[size_t(view)].resize(size_t(V));
    m.front[size_t(view)].resize(size_t(m.T));
    const auto all = m.parts.all();
    for (int p = 0; p < 3; ++p) {
      m.pv[size_t(view)][size_t(p)].resize(all[size_t(p)]->vertices.size());
      m.pp[size_t(view)][size_t(p)].resize(all[size_t(p)]->vertices.size());
    }
  }
  const int W = rig.image_size.width, H = rig.image_size.height;
  m.zw = std::max(1, int(std::ceil(W * options.zbuffer_scale)));
  m.zh = std::max(1, int(std::ceil(H * options.zbuffer_scale)));
  for (int view = 0; view < 2; ++view) {
    m.zlow[size_t(view)].assign(size_t(m.zw) * size_t(m.zh), 0.f);
    if (options.images) {
      m.zfull[size_t(view)].assign(size_t(W) * size_t(H), 0.f);
      m.stencil[size_t(view)].assign(size_t(W) * size_t(H), 0);
    }
  }
  m.alpha.resize(size_t(std::max(m.ntex, 1)));
}

Synthesizer::~Synthesizer() = default;

int Synthesizer::sample_count() const { return int(impl_->bary.size()); }

void Synthesizer::run(const model::Params& params, const Eigen::Isometry3d& camera_from_head,
                      Synthesis* out) {
  Impl& m = *impl_;
  m.mesh.vertices(params, &m.v);
  m.parts.pose(m.model, params, m.v);
  const int ntex = m.ntex;
  if (ntex > 0) {
    blend_weights(m.tex, ntex, m.v, &m.alpha);
  } else {
    m.alpha.assign(1, 1.f);
  }
  out->alpha.assign(m.alpha.begin(), m.alpha.begin() + std::max(ntex, 0));
  const int W = m.rig.image_size.width, H = m.rig.image_size.height;
  const auto parts = m.parts.all();
  for (int view = 0; view < 2; ++view) {
    if (view == kMirror && !m.rig.has_mirror()) {
      // A camera without a mirror (calib::Rig::monocular): nothing is seen there, and there is
      // no plane to reflect through. With images, an empty picture: no pixel is the face's.
      ViewSynthesis& vs = out->view[size_t(view)];
      vs.samples.clear();
      vs.roi = cv::Rect();
      if (options_.images) {
        vs.bgr.create(H, W, CV_8UC3);
        vs.mask.create(H, W, CV_8U);
        std::memset(vs.bgr.data, 0, vs.bgr.total() * vs.bgr.elemSize());
        std::memset(vs.mask.data, 0, vs.mask.total());
      }
      continue;
    }
    const ViewCamera cam = ViewCamera::of(m.rig, view, camera_from_head);
    auto& vv = m.vv[size_t(view)];
    auto& vp = m.vp[size_t(view)];
    for (size_t i = 0; i < m.v.size(); ++i) {
      vv[i] = cam.to_view(m.v[i]);
      if (vv[i].z() > 1e-3f) cam.project(vv[i], &vp[i]);
    }
    auto& front = m.front[size_t(view)];
    for (int t = 0; t < m.T; ++t) {
      const auto& tr = m.mesh.triangles[size_t(t)];
      const bool in_front = vv[size_t(tr[0])].z() > 1e-3f && vv[size_t(tr[1])].z() > 1e-3f &&
                            vv[size_t(tr[2])].z() > 1e-3f;
      front[size_t(t)] =
          in_front && cam.faces(m.v[size_t(tr[0])], m.v[size_t(tr[1])], m.v[size_t(tr[2])]);
    }
    for (int p = 0; p < 3; ++p) {
      const auto& src = parts[size_t(p)]->vertices;
      auto& pv = m.pv[size_t(view)][size_t(p)];
      auto& pp = m.pp[size_t(view)][size_t(p)];
      for (size_t i = 0; i < src.size(); ++i) {
        pv[i] = cam.to_view(src[i]);
        if (pv[i].z() > 1e-3f) cam.project(pv[i], &pp[i]);
      }
    }

    // Occlusion buffer (1/z, nearest wins) at zbuffer_scale, over this view's rectangle.
    const float sc = float(m.opt.zbuffer_scale);
    std::vector<float>& zl = m.zlow[size_t(view)];
    std::fill(zl.begin(), zl.end(), 0.f);
    const ClipRect zclip{std::max(0, int(std::floor(cam.clip.x0 * sc))),
                         std::max(0, int(std::floor(cam.clip.y0 * sc))),
                         std::min(m.zw, int(std::ceil(cam.clip.x1 * sc))),
                         std::min(m.zh, int(std::ceil(cam.clip.y1 * sc)))};
    auto zraster = [&](const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c,
                       const Eigen::Vector2f& pa, const Eigen::Vector2f& pb,
                       const Eigen::Vector2f& pc) {
      if (a.z() <= 1e-3f || b.z() <= 1e-3f || c.z() <= 1e-3f) return;
      const float ia = 1 / a.z(), ib = 1 / b.z(), ic = 1 / c.z();
      // Pixel centres at integers in both grids: full x ↔ low (x + ½)·s − ½.
      const Eigen::Vector2f h(0.5f, 0.5f);
      raster_triangle((pa + h) * sc - h, (pb + h) * sc - h, (pc + h) * sc - h, zclip,
                      [&](int x, int y, float l0, float l1, float l2) {
                        float& z = zl[size_t(y) * size_t(m.zw) + size_t(x)];
                        z = std::max(z, l0 * ia + l1 * ib + l2 * ic);
                      });
    };
    for (int t = 0; t < m.T; ++t) {
      if (!front[size_t(t)]) continue;
      const auto& tr = m.mesh.triangles[size_t(t)];
      zraster(vv[size_t(tr[0])], vv[size_t(tr[1])], vv[size_t(tr[2])], vp[size_t(tr[0])],
              vp[size_t(tr[1])], vp[size_t(tr[2])]);
    }
    for (int p = 0; p < 3; ++p) {
      const auto& pv = m.pv[size_t(view)][size_t(p)];
      const auto& pp = m.pp[size_t(view)][size_t(p)];
      for (const auto& tr : parts[size_t(p)]->triangles)
        zraster(pv[size_t(tr[0])], pv[size_t(tr[1])], pv[size_t(tr[2])], pp[size_t(tr[0])],
                pp[size_t(tr[1])], pp[size_t(tr[2])]);
    }

    // Samples.
    ViewSynthesis& vs = out->view[size_t(view)];
    if (vs.samples.capacity() < m.bary.size()) vs.samples.reserve(m.bary.size());
    vs.samples.clear();
    const auto& col = m.colour[size_t(view)];
    const auto& hv = m.have[size_t(view)];
    for (int t = 0; t < m.T; ++t) {
      if (!front[size_t(t)]) continue;
      const auto& tr = m.mesh.triangles[size_t(t)];
      const Eigen::Vector3f &a = m.v[size_t(tr[0])], &b = m.v[size_t(tr[1])],
                            &c = m.v[size_t(tr[2])];
      for (int s = m.tri_first[size_t(t)]; s < m.tri_first[size_t(t + 1)]; ++s) {
        const Eigen::Vector3f& bc = m.bary[size_t(s)];
        const Eigen::Vector3f x = bc[0] * a + bc[1] * b + bc[2] * c;
        const Eigen::Vector3f xv = cam.to_view(x);
        Eigen::Vector2f px;
        Eigen::Matrix<float, 2, 3> J;
        cam.project(xv, &px, &J);
        if (!(px.x() >= cam.clip.x0 - 0.5f && px.x() < cam.clip.x1 - 0.5f &&
              px.y() >= cam.clip.y0 - 0.5f && px.y() < cam.clip.y1 - 0.5f))
          continue;
        const int zx = std::clamp(int(std::lround((px.x() + 0.5f) * sc - 0.5f)), 0, m.zw - 1);
        const int zy = std::clamp(int(std::lround((px.y() + 0.5f) * sc - 0.5f)), 0, m.zh - 1);
        const float iz = 1 / xv.z();
        if (zl[size_t(zy) * size_t(m.zw) + size_t(zx)] > iz + kOcclusionMm * iz * iz) continue;
        Eigen::Vector3f bgr = Eigen::Vector3f::Zero();
        float wsum = 0;
        if (ntex == 0) {
          bgr = Eigen::Vector3f::Constant(128), wsum = 1;
        } else {
          for (int i = 0; i < ntex; ++i) {
            const size_t k = size_t(s) * size_t(ntex) + size_t(i);
            if (!hv[k]) continue;
            bgr += m.alpha[size_t(i)] * col[k];
            wsum += m.alpha[size_t(i)];
          }
        }
        if (wsum <= 0) continue;  // no texture saw this surface point
        bgr /= wsum;
        Sample smp;
        smp.index = s;
        smp.triangle = t;
        smp.bary = bc;
        smp.px = px;
        smp.d_px_d_x = J * cam.R;
        smp.x_in_head = x;
        smp.bgr = bgr;
        smp.grey = 0.114f * bgr[0] + 0.587f * bgr[1] + 0.299f * bgr[2];
        vs.samples.push_back(smp);
      }
    }
    if (options_.images) {
      m.draw_image(view, cam, W, H, &vs);
    } else {
      vs.roi = cv::Rect();
    }
  }
}

}  // namespace mother::render
