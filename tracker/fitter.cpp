#include "tracker/fitter.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "render/raster.hpp"

namespace mother::tracker {

namespace {

constexpr int kN = 16;  // p(6) ω(3) v(3) g_d o_d g_m o_m
constexpr int kOmega = 6, kV = 9, kGain = 12;
using Vec = Eigen::Matrix<double, kN, 1>;
using Mat = Eigen::Matrix<double, kN, kN>;
constexpr double kInf = std::numeric_limits<double>::infinity();
// Motion since the last synthesis beyond which fit_gn synthesises again (SDs, radians, mm):
// frame-to-frame tracking stays below them, a re-initialisation or a fast move does not.
constexpr double kResynthParam = 1.0, kResynthRot = 1.0 * M_PI / 180, kResynthMm = 2.0;

// Bilinear value and gradient at (u, v); false outside the interior.
inline bool sample3(const cv::Mat& I, const cv::Mat& gx, const cv::Mat& gy, float u, float v,
                    float* i, float* ix, float* iy) {
  if (!(u >= 0 && v >= 0 && u < float(I.cols - 1) && v < float(I.rows - 1))) return false;
  const int x0 = int(u), y0 = int(v);
  const float a = u - float(x0), b = v - float(y0);
  const float w00 = (1 - a) * (1 - b), w01 = a * (1 - b), w10 = (1 - a) * b, w11 = a * b;
  auto bil = [&](const cv::Mat& m) {
    const float* r0 = m.ptr<float>(y0) + x0;
    const float* r1 = m.ptr<float>(y0 + 1) + x0;
    return w00 * r0[0] + w01 * r0[1] + w10 * r1[0] + w11 * r1[1];
  };
  *i = bil(I);
  *ix = bil(gx);
  *iy = bil(gy);
  return true;
}

}  // namespace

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

// A visible sample of the last synthesis with its geometry as a linear function of the
// parameters: x_head = x0 + B p (the bary-weighted mesh basis), and its synthetic grey level.
struct HeldSample {
  Eigen::Matrix<float, 3, 6> B;
  Eigen::Vector3f x0;
  float grey;
};

struct FrameFitter::Level {
  std::unique_ptr<render::Synthesizer> synth;
  render::Synthesis out;                        // the last synthesis
  std::array<std::vector<HeldSample>, 2> held;  // its visible samples, per view
  cv::Mat grey, gx, gy;                         // CV_32F
  float scale = 1;                              // level pixels per full-frame pixel
};

// Per-sample Jacobian rows (sqrt-weighted) and weighted residuals of one view: H = JᵀJ by one
// matrix product (blocked, vectorised) instead of a rank update per sample.
struct FrameFitter::Rows {
  Eigen::Matrix<float, Eigen::Dynamic, 14> J;
  Eigen::VectorXf r;
};

struct FrameFitter::Normal {
  Mat H = Mat::Zero();
  Vec b = Vec::Zero();
  double cost = kInf;  // robust mean + prior
  std::array<int, 2> n{0, 0};
  // Per view: Σs, Σs², ΣI, ΣsI, ΣI², Σr² (for closed-form gain/offset and plain RMS).
  std::array<std::array<double, 6>, 2> sums{};
};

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
  const int nlev = options.method == Method::kSeed ? 1 : options.levels;
  for (int l = 0; l < nlev; ++l) {
    auto L = std::make_unique<Level>();
    render::SynthOptions so;
    so.textures = options.textures;
    so.images = false;
    so.sample_spacing_px = options.sample_spacing_px * double(1 << l);
    so.zbuffer_scale = std::max(0.125, 0.5 / double(1 << l));
    L->synth = std::make_unique<render::Synthesizer>(model, mesh, textures, rig, so);
    L->scale = 1.0f / float(1 << l);
    levels_.push_back(std::move(L));
  }
  const int nv = mesh.vertex_count();
  for (int i = 0; i < nv; ++i) pivot_in_head_ += mesh.vertex_mean.segment<3>(3 * i);
  if (nv) pivot_in_head_ /= nv;
  cur_ = std::make_unique<Normal>();
  cand_ = std::make_unique<Normal>();
  rows_ = std::make_unique<Rows>();
}

FrameFitter::~FrameFitter() = default;

void FrameFitter::set_frame(const cv::Mat& bgr) {
  if (bgr.channels() == 3)
    cv::cvtColor(bgr, grey8_, cv::COLOR_BGR2GRAY);
  else
    bgr.copyTo(grey8_);
  for (size_t l = 0; l < levels_.size(); ++l) {
    Level& L = *levels_[l];
    if (l == 0)
      grey8_.convertTo(L.grey, CV_32F);
    else
      cv::pyrDown(levels_[l - 1]->grey, L.grey);
    cv::Sobel(L.grey, L.gx, CV_32F, 1, 0, 3, 1.0 / 8.0);
    cv::Sobel(L.grey, L.gy, CV_32F, 0, 1, 3, 1.0 / 8.0);
  }
}

void FrameFitter::accumulate(int level, const FitState& s, Normal* n, bool need_jacobian,
                             bool resynthesise) {
  Level& L = *levels_[level];
  if (resynthesise) {
    L.synth->run(s.params, s.camera_from_head, &L.out);
    for (int v = 0; v < 2; ++v) {
      const auto& samples = L.out.view[v].samples;
      auto& held = L.held[v];
      held.resize(samples.size());  // capacity kept: allocation-free once warm
      for (size_t i = 0; i < samples.size(); ++i) {
        const render::Sample& sm = samples[i];
        const auto& tri = mesh_.triangles[size_t(sm.triangle)];
        HeldSample& h = held[i];
        h.B.setZero();
        h.x0.setZero();
        for (int j = 0; j < 3; ++j) {
          const size_t k = size_t(tri[j]);
          h.B += sm.bary[j] *
                 Eigen::Map<const Eigen::Matrix<float, 3, 6, Eigen::RowMajor>>(&basis_[k * 18]);
          h.x0 += sm.bary[j] * Eigen::Map<const Eigen::Vector3f>(&mean_[k * 3]);
        }
        h.grey = sm.grey;
      }
    }
  }
  n->H.setZero();
  n->b.setZero();
  n->n = {0, 0};
  for (auto& v : n->sums) v.fill(0);
  Rows& rows = *rows_;
  const Eigen::Matrix<float, 6, 1> p = s.params.cast<float>();
  const Eigen::Matrix3f R = s.camera_from_head.linear().cast<float>();
  const Eigen::Vector3f t = s.camera_from_head.translation().cast<float>();
  // Rotations turn about the face's centre (well conditioned against translations).
  const Eigen::Vector3f pivot = (s.camera_from_head * pivot_in_head_).cast<float>();
  const float sc = L.scale;
  const float c = float(options_.huber_delta);
  double rho_sum = 0;
  for (int v = 0; v < 2; ++v) {
    const auto& held = L.held[v];
    if (need_jacobian && rows.J.rows() < Eigen::Index(held.size())) {
      rows.J.resize(Eigen::Index(held.size()), 14);
      rows.r.resize(Eigen::Index(held.size()));
    }
    // Between syntheses the visible samples and their colours are held; only their geometry
    // follows the state (x_head is linear in p, the projection is re-evaluated).
    const render::ViewCamera cam = render::ViewCamera::of(rig_, v, s.camera_from_head);
    const float g = float(s.gain[v]), o = float(s.offset[v]);
    const float cx0 = float(cam.clip.x0) - 0.5f, cx1 = float(cam.clip.x1) - 0.5f;
    const float cy0 = float(cam.clip.y0) - 0.5f, cy1 = float(cam.clip.y1) - 0.5f;
    auto& sum = n->sums[v];
    int m = 0;
    for (const HeldSample& hs : held) {
      const Eigen::Vector3f x_head = hs.x0 + hs.B * p;
      const Eigen::Vector3f xv = cam.to_view(x_head);
      if (!(xv.z() > 1e-3f)) continue;
      Eigen::Vector2f px;
      Eigen::Matrix<float, 2, 3> Jp;
      cam.project(xv, &px, &Jp);
      if (!(px.x() >= cx0 && px.x() < cx1 && px.y() >= cy0 && px.y() < cy1)) continue;
      float I, Ix, Iy;
      if (!sample3(L.grey, L.gx, L.gy, px.x() * sc, px.y() * sc, &I, &Ix, &Iy)) continue;
      const float sg = hs.grey;
      const float r = I - (g * sg + o);
      ++n->n[v];
      sum[0] += sg, sum[1] += double(sg) * sg, sum[2] += I, sum[3] += double(sg) * I;
      sum[4] += double(I) * I, sum[5] += double(r) * r;
      const float ar = std::abs(r);
      rho_sum += ar <= c ? 0.5f * r * r : c * (ar - 0.5f * c);
      if (!need_jacobian) continue;
      const float sw = ar <= c ? 1.f : std::sqrt(c / ar);  // sqrt of the Huber weight
      // d r / d x_head (row), through the projection (and the mirror's reflection).
      const Eigen::RowVector2f gpx(Ix * sc, Iy * sc);
      const Eigen::RowVector3f gh = (gpx * Jp) * cam.R;
      auto J = rows.J.row(m);
      // Parameters: x_head = x0 + B p.
      const Eigen::Matrix<float, 1, 6> jp = gh * hs.B;
      // Pose: gradient w.r.t. the camera-frame position, then the twist.
      const Eigen::Vector3f a = R * gh.transpose();
      const Eigen::Vector3f xc = R * x_head + t - pivot;
      const Eigen::Vector3f jw = xc.cross(a);
      for (int k = 0; k < 6; ++k) J[k] = sw * jp[k];
      for (int k = 0; k < 3; ++k) J[6 + k] = sw * jw[k], J[9 + k] = sw * a[k];
      J[12] = -sw * sg;
      J[13] = -sw;
      rows.r[m] = sw * r;
      ++m;
    }
    if (!need_jacobian || m == 0) continue;
    const auto Jm = rows.J.topRows(m);
    const Eigen::Matrix<float, 14, 14> H14f = Jm.transpose() * Jm;
    const Eigen::Matrix<float, 14, 1> b14f = Jm.transpose() * rows.r.head(m);
    const Eigen::Matrix<double, 14, 14> H14 = H14f.cast<double>();
    const Eigen::Matrix<double, 14, 1> b14 = b14f.cast<double>();
    // Scatter: geometric block shared, gain/offset block per view.
    const int gi = kGain + 2 * v;
    n->H.topLeftCorner<12, 12>() += H14.topLeftCorner<12, 12>();
    n->H.block<12, 2>(0, gi) += H14.block<12, 2>(0, 12);
    n->H.block<2, 12>(gi, 0) += H14.block<2, 12>(12, 0);
    n->H.block<2, 2>(gi, gi) += H14.block<2, 2>(12, 12);
    n->b.head<12>() += b14.head<12>();
    n->b.segment<2>(gi) += b14.tail<2>();
  }
  const int total = n->n[0] + n->n[1];
  if (total < std::max(20, options_.min_samples / 4)) {
    n->cost = kInf;
    return;
  }
  const double mu = options_.param_prior;
  n->cost = rho_sum / total + 0.5 * mu * s.params.squaredNorm();
  if (need_jacobian) {
    n->H /= double(total);
    n->b /= double(total);
    n->H.topLeftCorner<6, 6>().diagonal().array() += mu;
    n->b.head<6>() += mu * s.params;
  }
}

namespace {
// Gain/offset minimising Σ(I − g s − o)² from the view's sums; the SSE they leave.
void closed_form_gain(const std::array<double, 6>& s, int n, double* g, double* o, double* sse) {
  if (n < 2) {
    *g = 1, *o = 0, *sse = 0;
    return;
  }
  const double det = s[1] * n - s[0] * s[0];
  if (std::abs(det) > 1e-9 * s[1] * n) {
    *g = (s[3] * n - s[0] * s[2]) / det;
    *o = (s[1] * s[2] - s[0] * s[3]) / det;
  } else {
    *g = 1, *o = (s[2] - s[0]) / n;
  }
  const double G = *g, O = *o;
  *sse = std::max(0.0,
                  s[4] - 2 * G * s[3] - 2 * O * s[2] + G * G * s[1] + 2 * G * O * s[0] + n * O * O);
}

void fill_stats(const std::array<int, 2>& n, const std::array<double, 2>& sse, FitStats* st) {
  for (int v = 0; v < 2; ++v) {
    st->samples[v] = n[v];
    st->rms_view[v] = n[v] ? std::sqrt(sse[v] / n[v]) : 0;
  }
  const int total = n[0] + n[1];
  st->rms = total ? std::sqrt((sse[0] + sse[1]) / total) : 0;
}
}  // namespace

FitStats FrameFitter::evaluate(FitState* s, bool solve_gain) {
  accumulate(0, *s, cur_.get(), false);
  FitStats st;
  std::array<double, 2> sse{};
  for (int v = 0; v < 2; ++v) {
    if (solve_gain) {
      closed_form_gain(cur_->sums[v], cur_->n[v], &s->gain[v], &s->offset[v], &sse[v]);
    } else {
      sse[v] = cur_->sums[v][5];
    }
  }
  fill_stats(cur_->n, sse, &st);
  st.iterations = 1;
  return st;
}

double FrameFitter::coarse_cost(const FitState& s, int level) {
  level = std::clamp(level, 0, levels() - 1);
  accumulate(level, s, cand_.get(), false);
  const int total = cand_->n[0] + cand_->n[1];
  if (total < std::max(20, options_.min_samples >> (2 * level))) return kInf;
  double sse = 0;
  for (int v = 0; v < 2; ++v) {
    double g, o, e;
    closed_form_gain(cand_->sums[v], cand_->n[v], &g, &o, &e);
    sse += e;
  }
  return std::sqrt(sse / total);
}

double FrameFitter::robust_cost(const FitState& s, int level,
                                Eigen::Matrix<double, 16, 1>* gradient) {
  accumulate(std::clamp(level, 0, levels() - 1), s, cand_.get(), gradient != nullptr);
  if (gradient) *gradient = cand_->b;
  return cand_->cost;
}

FitStats FrameFitter::fit_gn(FitState* s) {
  FitStats st;
  const double stop_rot = options_.stop_rot_deg * M_PI / 180.0;
  for (int level = levels() - 1; level >= 0; --level) {
    accumulate(level, *s, cur_.get(), true);
    ++st.iterations;
    if (!std::isfinite(cur_->cost)) continue;
    double lambda = 1e-3;
    double moved_p = 0, moved_rot = 0, moved_mm = 0;  // since the level's last synthesis
    for (int it = 0; it < options_.max_iterations; ++it) {
      Mat A = cur_->H;
      A.diagonal() += lambda * cur_->H.diagonal() + Vec::Constant(1e-9);
      const Vec delta = -A.ldlt().solve(cur_->b);
      if (!delta.allFinite()) break;
      FitState c = *s;
      c.params += delta.head<6>();
      c.camera_from_head = apply_twist(delta.segment<3>(kOmega), delta.segment<3>(kV),
                                       s->camera_from_head, s->camera_from_head * pivot_in_head_);
      for (int v = 0; v < 2; ++v) {
        c.gain[v] += delta[kGain + 2 * v];
        c.offset[v] += delta[kGain + 2 * v + 1];
      }
      accumulate(level, c, cand_.get(), true, false);
      ++st.iterations;
      if (cand_->cost < cur_->cost) {
        *s = c;
        std::swap(cur_, cand_);
        lambda = std::max(lambda * 0.3, 1e-7);
        // Far from the last synthesis (a large step, or several), the held visibility and
        // colours go stale (the mouth opens, blending weights move): synthesise again here.
        moved_p += delta.head<6>().cwiseAbs().maxCoeff();
        moved_rot += delta.segment<3>(kOmega).norm();
        moved_mm += delta.segment<3>(kV).norm();
        if (moved_p > kResynthParam || moved_rot > kResynthRot || moved_mm > kResynthMm) {
          accumulate(level, *s, cur_.get(), true, true);
          ++st.iterations;
          moved_p = moved_rot = moved_mm = 0;
        }
        const bool small = delta.head<6>().cwiseAbs().maxCoeff() < options_.stop_param &&
                           delta.segment<3>(kOmega).norm() < stop_rot &&
                           delta.segment<3>(kV).norm() < options_.stop_trans_mm;
        if (small) {
          st.converged = level == 0;
          break;
        }
      } else {
        lambda *= 10;
        if (lambda > 1e4) {
          st.converged = level == 0;
          break;
        }
      }
    }
  }
  // The reported error from a fresh synthesis at the final state (visibility and colours of
  // the state itself), as evaluate() computes the reference errors.
  accumulate(0, *s, cur_.get(), false, true);
  std::array<double, 2> sse{cur_->sums[0][5], cur_->sums[1][5]};
  fill_stats(cur_->n, sse, &st);
  return st;
}

double FrameFitter::seed_cost(FitState* s, int* evals) {
  ++*evals;
  accumulate(0, *s, cand_.get(), false);
  const int total = cand_->n[0] + cand_->n[1];
  if (total < options_.min_samples) return kInf;
  double sse = 0;
  for (int v = 0; v < 2; ++v) {
    double e;
    closed_form_gain(cand_->sums[v], cand_->n[v], &s->gain[v], &s->offset[v], &e);
    sse += e;
  }
  return std::sqrt(sse / total);
}

FitStats FrameFitter::fit_seed(FitState* s) {
  // Scaled coordinates z (12): θ_i = z_i · h_i around the frame's starting state.
  Eigen::Matrix<double, 12, 1> h;
  h.head<6>().setConstant(options_.seed_step_param);
  h.segment<3>(6).setConstant(options_.seed_step_rot_deg * M_PI / 180.0);
  h.segment<3>(9).setConstant(options_.seed_step_trans_mm);
  const FitState start = *s;
  auto state_at = [&](const Eigen::Matrix<double, 12, 1>& z) {
    FitState x = start;
    const Eigen::Matrix<double, 12, 1> th = z.cwiseProduct(h);
    x.params += th.head<6>();
    x.camera_from_head = apply_twist(th.segment<3>(6), th.segment<3>(9), start.camera_from_head,
                                     start.camera_from_head * pivot_in_head_);
    return x;
  };
  int evals = 0;
  Eigen::Matrix<double, 12, 1> z = Eigen::Matrix<double, 12, 1>::Zero(), g;
  FitState best = start;
  double f = seed_cost(&best, &evals);
  double alpha = 1;
  int halvings = 0;
  const int budget = options_.seed_max_evaluations;
  bool converged = false;
  while (evals + 25 <= budget) {
    // Central differences at half the current step.
    const double eps = 0.5 * alpha;
    for (int i = 0; i < 12; ++i) {
      Eigen::Matrix<double, 12, 1> zp = z, zm = z;
      zp[i] += eps, zm[i] -= eps;
      FitState a = state_at(zp), b = state_at(zm);
      const double fp = seed_cost(&a, &evals), fm = seed_cost(&b, &evals);
      g[i] = (std::isfinite(fp) && std::isfinite(fm)) ? (fp - fm) / (2 * eps) : 0;
    }
    const double gn = g.norm();
    bool moved = false;
    if (gn > 0) {
      // Dichotomy along the descent direction: halve until the cost decreases.
      while (evals < budget) {
        const Eigen::Matrix<double, 12, 1> zc = z - (alpha / gn) * g;
        FitState c = state_at(zc);
        const double fc = seed_cost(&c, &evals);
        if (fc < f) {
          z = zc, f = fc, best = c, moved = true;
          break;
        }
        alpha *= 0.5;
        if (++halvings > options_.seed_halvings) break;
      }
    } else {
      alpha *= 0.5;
      ++halvings;
    }
    if (halvings > options_.seed_halvings) {
      converged = true;
      break;
    }
    if (!moved && evals >= budget) break;
  }
  *s = best;
  FitStats st = evaluate(s, false);
  st.iterations = evals + 1;
  st.converged = converged;
  return st;
}

}  // namespace mother::tracker
