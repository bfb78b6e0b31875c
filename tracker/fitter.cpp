#include "tracker/fitter.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "render/raster.hpp"
#include "tracker/fitter_internal.hpp"
#include "tracker/illumination.hpp"
#include "tracker/image_pyramid.hpp"
#include "tracker/sample_weights.hpp"

namespace mother::tracker {

Eigen::Isometry3d apply_twist(const Eigen::Vector3d& omega, const Eigen::Vector3d& v,
                              const Eigen::Isometry3d& T, const Eigen::Vector3d& pivot) {
  const double angle = omega.norm();
  Eigen::Matrix3d dR = Eigen::Matrix3d::Identity();
  if (angle > 1e-12) dR = Eigen::AngleAxisd(angle, omega / angle).toRotationMatrix();
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = dR * T.linear();
  out.translation() = pivot + dR * (T.translation() - pivot) + v;
  return out;
}

FrameFitter::FrameFitter(const model::FaceModel& model, const render::FaceMesh& mesh,
                         const render::TextureSet& textures, const calib::Rig& rig,
                         const TrackOptions& options)
    : model_(model), mesh_(mesh), rig_(rig), options_(options) {
  const int rows = int(mesh.vertex_basis.rows());
  basis_.resize(size_t(rows) * 6);
  mean_.resize(size_t(rows));
  for (int r = 0; r < rows; ++r) mean_[size_t(r)] = float(mesh.vertex_mean[r]);
  for (int r = 0; r < rows; ++r)
    for (int k = 0; k < 6; ++k) basis_[size_t(r) * 6 + k] = float(mesh.vertex_basis(r, k));
  // How far each parameter moves the surface (largest vertex displacement per SD), relative to
  // the parameter that moves it most: parameter changes are measured in those units.
  for (int k = 0; k < 6; ++k)
    for (int v = 0; v + 2 < rows; v += 3)
      param_reach_[size_t(k)] =
          std::max(param_reach_[size_t(k)], mesh.vertex_basis.block(v, k, 3, 1).norm());
  const double reach_max = *std::max_element(param_reach_.begin(), param_reach_.end());
  for (double& r : param_reach_) r = reach_max > 0 ? r / reach_max : 1.0;
  const int nlev = options.method == Method::kSeed ? 1 : options.levels;
  for (int l = 0; l < nlev; ++l) {
    auto L = std::make_unique<Level>();
    L->scale = 1.0f / float(1 << l);
    L->stride = 1 << (2 * l);
    levels_.push_back(std::move(L));
  }
  held_ = std::make_unique<Held>();
  render::SynthOptions so;
  so.textures = options.textures;
  so.images = false;
  so.sample_spacing_px = options.sample_spacing_px;
  so.zbuffer_scale = 0.5;
  held_->synth = std::make_unique<render::Synthesizer>(model, mesh, textures, rig, so);
  held_->geometry.resize(size_t(held_->synth->sample_count()));
  // Batches sized for every sample visible at once: growing them when more come into view (the
  // jaw opens) reallocated and page-faulted megabytes inside a frame, doubling its fit time.
  for (auto& L : levels_)
    for (Batch& bt : L->batch) bt.reserve(held_->synth->sample_count() / L->stride + 1);
  const int nv = mesh.vertex_count();
  for (int i = 0; i < nv; ++i) pivot_in_head_ += mesh.vertex_mean.segment<3>(3 * i);
  if (nv) pivot_in_head_ /= nv;
  // Vertex normals of the mean mesh, each triangle's facing away from a point 60 mm behind the
  // face's centre (the face is a shell around it; the mesh's winding is not relied on).
  normals_.assign(size_t(3 * nv), 0.f);
  const Eigen::Vector3d behind = pivot_in_head_ - Eigen::Vector3d(60, 0, 0);
  for (const auto& tri : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertex_mean.segment<3>(3 * tri[0]);
    const Eigen::Vector3d b = mesh.vertex_mean.segment<3>(3 * tri[1]);
    const Eigen::Vector3d c = mesh.vertex_mean.segment<3>(3 * tri[2]);
    Eigen::Vector3d n = (b - a).cross(c - a);  // area-weighted
    if (n.dot((a + b + c) / 3 - behind) < 0) n = -n;
    for (int j = 0; j < 3; ++j)
      for (int e = 0; e < 3; ++e) normals_[size_t(3 * tri[j] + e)] += float(n[e]);
  }
  for (int i = 0; i < nv; ++i) {
    Eigen::Map<Eigen::Vector3f> n(normals_.data() + 3 * i);
    if (n.norm() > 0) n.normalize();
  }
  cur_ = std::make_unique<Normal>();
  cand_ = std::make_unique<Normal>();
}

FrameFitter::~FrameFitter() = default;

void FrameFitter::set_frame(const cv::Mat& bgr) {
  // Into the levels' own images, allocation-free once warm: cvtColor and convertTo reuse their
  // destination; the pyramid and gradients are tracker/image_pyramid.hpp's (OpenCV's pyrDown
  // and Sobel build their filters on every call).
  if (bgr.channels() == 3)
    cv::cvtColor(bgr, grey8_, cv::COLOR_BGR2GRAY);
  else
    bgr.copyTo(grey8_);
  for (size_t l = 0; l < levels_.size(); ++l) {
    Level& L = *levels_[l];
    if (l == 0)
      grey8_.convertTo(L.grey, CV_32F);
    else
      pyr_down(levels_[l - 1]->grey, &L.grey);
    sobel_3x3(L.grey, &L.gx, &L.gy);
  }
}

void FrameFitter::synthesise(const FitState& s) {
  Held& h = *held_;
  h.synth->run(s.params, s.camera_from_head, &h.out);
  h.valid = true;
  h.at = s;
  const float art_sw = float(std::sqrt(options_.articulated_weight));  // kWt holds sqrt
  for (int v = 0; v < 2; ++v) {
    const auto& samples = h.out.view[v].samples;
    for (auto& L : levels_) {
      Batch& bt = L->batch[size_t(v)];
      bt.reserve(int(samples.size() / size_t(L->stride)) + 1);  // no-op: sized at construction
      bt.n = 0;
    }
    if (v == render::kMirror && !rig_.has_mirror()) continue;  // monocular: no mirror samples
    const Eigen::Matrix3f Rc = s.camera_from_head.linear().cast<float>();
    const Eigen::Vector3f centre =
        render::ViewCamera::of(rig_, v, s.camera_from_head).centre_in_head;
    const float facing = float(options_.facing_power);
    const int terms = shade_terms(options_.illumination);
    Eigen::Vector3d basis_sum = Eigen::Vector3d::Zero();
    for (size_t i = 0; i < samples.size(); ++i) {
      const render::Sample& sm = samples[i];
      SampleGeometry& g = h.geometry[size_t(sm.index)];
      if (!g.ready) {
        const auto& tri = mesh_.triangles[size_t(sm.triangle)];
        std::fill(std::begin(g.x0), std::end(g.x0), 0.f);
        std::fill(std::begin(g.B), std::end(g.B), 0.f);
        for (int j = 0; j < 3; ++j) {
          const size_t k = size_t(tri[j]);
          for (int e = 0; e < 18; ++e) g.B[e] += sm.bary[j] * basis_[k * 18 + size_t(e)];
          for (int e = 0; e < 3; ++e) g.x0[e] += sm.bary[j] * mean_[k * 3 + size_t(e)];
        }
        float m = 0;
        for (int e = 0; e < 18; ++e) m = std::max(m, std::abs(g.B[e]));
        g.rigid = m < 1e-3f ? 1.f : 0.f;  // mm per SD: no vertex of the triangle moves
        Eigen::Map<Eigen::Vector3f> n(g.normal);
        n.setZero();
        for (int j = 0; j < 3; ++j)
          n += sm.bary[j] * Eigen::Map<const Eigen::Vector3f>(normals_.data() + 3 * tri[j]);
        if (n.norm() > 0) n.normalize();
        g.ready = true;
      }
      Batch& bt = levels_[0]->batch[size_t(v)];
      const size_t at = size_t(bt.n++), cap = size_t(bt.cap);
      for (int e = 0; e < 3; ++e) bt.f[size_t(kX0 + e) * cap + at] = g.x0[e];
      for (int e = 0; e < 18; ++e) bt.f[size_t(kB + e) * cap + at] = g.B[e];
      bt.f[size_t(kGrey) * cap + at] = sm.grey;
      float wt = g.rigid > 0 ? 1.f : art_sw;
      float wf = 1;  // kWt holds the weight's square root
      if (facing > 0)
        wf = facing_weight(Eigen::Map<const Eigen::Vector3f>(g.normal), centre - sm.x_in_head,
                           facing);
      bt.f[size_t(kWt) * cap + at] = wt * std::sqrt(wf);
      bt.f[size_t(kArt) * cap + at] = 1.f - g.rigid;
      Eigen::Vector3f b = Eigen::Vector3f::Zero();
      if (terms == 3) b = Rc * Eigen::Map<const Eigen::Vector3f>(g.normal);
      if (terms == 2) b.head<2>() = sm.px / kIllumUnitPx;
      for (int e = 0; e < 3; ++e) bt.f[size_t(kShade + e) * cap + at] = b[e];
      basis_sum += b.cast<double>();
    }
    // Centred on the view's mean basis.
    Batch& fine0 = levels_[0]->batch[size_t(v)];
    Eigen::Vector3f mean = Eigen::Vector3f::Zero();
    if (fine0.n) mean = (basis_sum / double(fine0.n)).cast<float>();
    h.basis_mean[size_t(v)] = mean;
    for (int e = 0; e < 3; ++e) {
      float* b = fine0.at(kShade + e);
      for (int j = 0; j < fine0.n; ++j) b[j] -= mean[e];
    }
    // Coarser levels: every stride-th sample of the finest, field by field.
    const Batch& fine = levels_[0]->batch[size_t(v)];
    for (size_t l = 1; l < levels_.size(); ++l) {
      Batch& bt = levels_[l]->batch[size_t(v)];
      const size_t stride = size_t(levels_[l]->stride);
      bt.n = int((size_t(fine.n) + stride - 1) / stride);
      for (int e = 0; e < kHeld; ++e) {
        const float* src = fine.f.data() + size_t(e) * size_t(fine.cap);
        float* dst = bt.at(e);
        for (int j = 0; j < bt.n; ++j) dst[j] = src[size_t(j) * stride];
      }
    }
  }
}

void FrameFitter::accumulate(int level, const FitState& s, Normal* n, bool need_jacobian,
                             bool illum_sums) {
  Level& L = *levels_[level];
  n->H.setZero();
  n->b.setZero();
  n->n = {0, 0};
  for (auto& v : n->sums) v.fill(0);
  for (auto& v : n->illum) v.fill(0);
  const Eigen::Matrix3f R = s.camera_from_head.linear().cast<float>();
  const Eigen::Vector3f t = s.camera_from_head.translation().cast<float>();
  // Rotations turn about the face's centre (well conditioned against translations).
  const Eigen::Vector3f pivot = (s.camera_from_head * pivot_in_head_).cast<float>();
  const float sc = L.scale;
  const float c = float(options_.huber_delta);
  const int W = L.grey.cols, H = L.grey.rows;
  double rho_sum = 0, art_count = 0, art_weight = 0;
  for (int v = 0; v < 2; ++v) {
    if (v == render::kMirror && !rig_.has_mirror()) continue;  // monocular: n[1] stays 0
    Batch& bt = L.batch[size_t(v)];
    // Between syntheses the visible samples and their colours are held; only their geometry
    // follows the state (x_head is linear in p, the projection is re-evaluated).
    const render::ViewCamera cam = render::ViewCamera::of(rig_, v, s.camera_from_head);
    ProjectArgs pa;
    for (int k = 0; k < 6; ++k) pa.p[k] = float(s.params[k]);
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) pa.Rv[3 * r + k] = cam.R(r, k);
      pa.tv[r] = cam.t[r];
    }
    pa.fx = cam.fx, pa.fy = cam.fy, pa.cx = cam.cx, pa.cy = cam.cy;
    pa.k1 = cam.dist[0], pa.k2 = cam.dist[1], pa.p1 = cam.dist[2], pa.p2 = cam.dist[3];
    pa.k3 = cam.dist[4];
    pa.scale = sc;
    project_batch(&bt, pa, need_jacobian);
    // The view's rectangle (pixel centres), in level pixels, and the image interior.
    const float cx0 = std::max((float(cam.clip.x0) - 0.5f) * sc, 0.f);
    const float cx1 = std::min((float(cam.clip.x1) - 0.5f) * sc, float(W - 1));
    const float cy0 = std::max((float(cam.clip.y0) - 0.5f) * sc, 0.f);
    const float cy1 = std::min((float(cam.clip.y1) - 0.5f) * sc, float(H - 1));
    const float g = float(s.gain[v]), o = float(s.offset[v]);
    const float c0 = float(s.shade[v][0]), c1 = float(s.shade[v][1]), c2 = float(s.shade[v][2]);
    const float* __restrict sb0 = bt.at(kShade);
    const float* __restrict sb1 = bt.at(kShade + 1);
    const float* __restrict sb2 = bt.at(kShade + 2);
    std::array<double, 20> il{};
    const float* __restrict pu = bt.at(kPx);
    const float* __restrict pv = bt.at(kPx + 1);
    const float* __restrict ok = bt.at(kOk);
    const float* __restrict grey = bt.at(kGrey);
    const float* __restrict wts = bt.at(kWt);
    const float* __restrict art = bt.at(kArt);
    float* __restrict gxs = bt.at(kGx);
    float* __restrict gys = bt.at(kGx + 1);
    float* __restrict sws = bt.at(kSw);
    float* __restrict res = bt.res();
    const size_t gstep = L.grey.step1(), xstep = L.gx.step1(), ystep = L.gy.step1();
    const float* I0 = L.grey.ptr<float>();
    const float* X0 = L.gx.ptr<float>();
    const float* Y0 = L.gy.ptr<float>();
    // The shading entries of the closed-form illumination's sums: all 0 without a shading basis
    // (the gain + offset default), whose entries the plain sums give (filled below).
    const bool shade_sums = illum_sums && shade_terms(options_.illumination) > 0;
    // Sums in double: the closed-form gain and the SSE difference nearly equal sums.
    double s0 = 0, s1 = 0, s2 = 0, s3 = 0, s4 = 0, s5 = 0, rho = 0, n_art = 0, w_art = 0;
    int count = 0;
    for (int i = 0; i < bt.n; ++i) {
      const float u = pu[i], w = pv[i];
      if (!(ok[i] > 1e-3f && u >= cx0 && u < cx1 && w >= cy0 && w < cy1)) {
        gxs[i] = gys[i] = sws[i] = res[i] = 0;
        continue;
      }
      const int x0 = int(u), y0 = int(w);
      const float fa = u - float(x0), fb = w - float(y0);
      const float w00 = (1 - fa) * (1 - fb), w01 = fa * (1 - fb), w10 = (1 - fa) * fb,
                  w11 = fa * fb;
      auto bil = [&](const float* m, size_t step) {
        const float* r0 = m + size_t(y0) * step + size_t(x0);
        const float* r1 = r0 + step;
        return w00 * r0[0] + w01 * r0[1] + w10 * r1[0] + w11 * r1[1];
      };
      const float I = bil(I0, gstep);
      const float sg = grey[i];
      const float r = I - (sg * (g + c0 * sb0[i] + c1 * sb1[i] + c2 * sb2[i]) + o);
      ++count;
      s0 += sg, s1 += double(sg) * sg, s2 += I, s3 += double(sg) * I, s4 += double(I) * I;
      s5 += double(r) * r;
      if (shade_sums) {
        const double a2 = double(sg) * sb0[i], a3 = double(sg) * sb1[i], a4 = double(sg) * sb2[i];
        il[2] += sg * a2, il[3] += sg * a3, il[4] += sg * a4;
        il[6] += a2, il[7] += a3, il[8] += a4;
        il[9] += a2 * a2, il[10] += a2 * a3, il[11] += a2 * a4;
        il[12] += a3 * a3, il[13] += a3 * a4, il[14] += a4 * a4;
        il[17] += a2 * I, il[18] += a3 * I, il[19] += a4 * I;
      }
      const float ar = std::abs(r);
      const float wt = wts[i];  // sqrt of the sample's weight
      rho += wt * wt * (ar <= c ? 0.5f * r * r : c * (ar - 0.5f * c));
      n_art += art[i];
      w_art += art[i] * wt * wt;
      if (!need_jacobian) continue;
      const float sw = wt * (ar <= c ? 1.f : std::sqrt(c / ar));  // sqrt(Huber weight · weight)
      gxs[i] = sw * sc * bil(X0, xstep);
      gys[i] = sw * sc * bil(Y0, ystep);
      sws[i] = sw;
      res[i] = sw * r;
    }
    n->n[v] = count;
    n->sums[v] = {s0, s1, s2, s3, s4, s5};
    if (illum_sums) {  // the entries the plain sums already hold
      il[0] = s1, il[1] = s0, il[5] = count, il[15] = s3, il[16] = s2;
      n->illum[v] = il;
    }
    rho_sum += rho;
    art_count += n_art;
    art_weight += w_art;
    if (!need_jacobian || count == 0) continue;
    JacobianArgs ja;
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) ja.Rv[3 * r + k] = cam.R(r, k), ja.R[3 * r + k] = R(r, k);
      ja.tp[r] = t[r] - pivot[r];
    }
    // Only the columns of the unknowns in the step: 14 with gain + offset (the default), not 17
    // of which 3 are zero — the JᵀJ product is ~(14/17)² of the work.
    const int terms = hold_shading_ ? 0 : shade_terms(options_.illumination);
    jacobian_batch(&bt, ja, terms);
    const int gi = kGain + kIllum * v;
    if (terms == 3)
      add_normal<kGeomCols + 5>(&bt, gi, &n->H, &n->b);
    else if (terms == 2)
      add_normal<kGeomCols + 4>(&bt, gi, &n->H, &n->b);
    else
      add_normal<kGeomCols + 2>(&bt, gi, &n->H, &n->b);
  }
  const int total = n->n[0] + n->n[1];
  if (total < std::max(20, options_.min_samples / 4)) {
    n->cost = kInf;
    return;
  }
  // The finest level's own prior only below coarser levels (a one-level fit, e.g. seed's, has
  // no coarse level to hold it: it keeps param_prior).
  const bool finest = level == 0 && levels_.size() > 1;
  const double mu = finest && options_.param_prior_finest >= 0 ? options_.param_prior_finest
                                                               : options_.param_prior;
  // Normalised by (the articulated samples' mean weight × samples): the parameters' data term
  // and prior keep the balance they have with every weight 1 (only articulated samples depend on
  // the parameters).
  const double norm = double(total) * (art_count > 0 ? art_weight / art_count : 1.0);
  n->cost = rho_sum / norm + 0.5 * mu * s.params.squaredNorm();
  if (need_jacobian) {
    n->H /= norm;
    n->b /= norm;
    n->H.topLeftCorner<6, 6>().diagonal().array() += mu;
    n->b.head<6>() += mu * s.params;
    // Shading terms not in the basis, or held: their equations are δ = 0.
    const int free_terms = hold_shading_ ? 0 : shade_terms(options_.illumination);
    if (free_terms < 3) {
      for (int v = 0; v < 2; ++v)
        for (int k = kGain + kIllum * v + 2 + free_terms; k < kGain + kIllum * (v + 1); ++k) {
          n->H.row(k).setZero();
          n->H.col(k).setZero();
          n->H(k, k) = 1;
          n->b[k] = 0;
        }
    }
  }
}

void fitter_detail::fill_stats(const std::array<int, 2>& n, const std::array<double, 2>& sse,
                               FitStats* st) {
  for (int v = 0; v < 2; ++v) {
    st->samples[v] = n[v];
    st->rms_view[v] = n[v] ? std::sqrt(sse[v] / n[v]) : 0;
  }
  const int total = n[0] + n[1];
  st->rms = total ? std::sqrt((sse[0] + sse[1]) / total) : 0;
}

double FrameFitter::solve_illumination(const Normal& n, int v, FitState* s, bool bounded) const {
  FitState scratch;
  FitState& x = s ? *s : scratch;
  double sse = 0;
  Vec5 il;
  const int terms = hold_shading_ ? 0 : shade_terms(options_.illumination);
  bounded = bounded && !seed_free_gain_;
  const double lo = bounded ? kSeedGainLo : 0, hi = bounded ? kSeedGainHi : kInf;
  if ((terms > 0 || bounded) && closed_form_illumination(n.illum[size_t(v)], n.sums[size_t(v)][4],
                                                         terms, lo, hi, &il, &sse)) {
    x.gain[v] = il[0], x.offset[v] = il[1];
    for (int k = 0; k < 3; ++k) x.shade[v][k] = il[2 + k];
    return sse;
  }
  closed_form_gain(n.sums[size_t(v)], n.n[size_t(v)], &x.gain[v], &x.offset[v], &sse);
  x.shade[v] = {0, 0, 0};
  return sse;
}

FitStats FrameFitter::evaluate(FitState* s, bool solve_gain) {
  synthesise(*s);
  accumulate(0, *s, cur_.get(), false, solve_gain);
  FitStats st;
  std::array<double, 2> sse{};
  for (int v = 0; v < 2; ++v)
    sse[v] = solve_gain ? solve_illumination(*cur_, v, s) : cur_->sums[v][5];
  fill_stats(cur_->n, sse, &st);
  st.iterations = 1;
  st.syntheses = 1;
  return st;
}

double FrameFitter::coarse_cost(const FitState& s, int level) {
  level = std::clamp(level, 0, levels() - 1);
  synthesise(s);
  accumulate(level, s, cand_.get(), false, true);
  const int total = cand_->n[0] + cand_->n[1];
  if (total < std::max(20, options_.min_samples >> (2 * level))) return kInf;
  // Gain and offset only: free shading terms absorb part of a candidate's misalignment and
  // ranked a pose 12° off first on the fixture's first frame (as fit_gn's hold_shading).
  hold_shading_ = true;
  double sse = 0;
  for (int v = 0; v < 2; ++v) sse += solve_illumination(*cand_, v, nullptr);
  hold_shading_ = false;
  return std::sqrt(sse / total);
}

double FrameFitter::robust_cost(const FitState& s, int level,
                                Eigen::Matrix<double, kUnknowns, 1>* gradient) {
  synthesise(s);
  accumulate(std::clamp(level, 0, levels() - 1), s, cand_.get(), gradient != nullptr);
  if (gradient) *gradient = cand_->b;
  return cand_->cost;
}

double FrameFitter::seed_cost(FitState* s, int* evals) {
  ++*evals;
  synthesise(*s);
  accumulate(0, *s, cand_.get(), false, true);
  const int total = cand_->n[0] + cand_->n[1];
  if (total < options_.min_samples) return kInf;
  double sse = 0;
  for (int v = 0; v < 2; ++v) sse += solve_illumination(*cand_, v, s, true);
  return std::sqrt(sse / total);
}

}  // namespace mother::tracker
