#include "render/blend.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mother::render {
namespace {

constexpr double kLogMin = -9.2103, kLogMax = 2.302585;  // log 1e-4, log 10

// Σ_t d(M_t, Σ_j α_j(M_t) M_j) / N for k = exp(logk).
double criterion(const std::vector<std::vector<Eigen::Vector3f>>& train,
                 const std::vector<std::vector<double>>& dist, const TextureSet& set,
                 const std::vector<double>& logk) {
  const int n = int(set.textures.size());
  std::vector<double> k(static_cast<size_t>(n), 0);
  for (int j = 0; j < n; ++j)
    k[size_t(j)] = std::exp(std::clamp(logk[size_t(j)], kLogMin, kLogMax));
  std::vector<float> a(static_cast<size_t>(n));
  std::vector<Eigen::Vector3f> blend(static_cast<size_t>(model::kPoints));
  double sum = 0;
  for (size_t t = 0; t < train.size(); ++t) {
    blend_weights_from(dist[t].data(), k.data(), n, a.data());
    for (int p = 0; p < model::kPoints; ++p) {
      Eigen::Vector3f x = Eigen::Vector3f::Zero();
      for (int j = 0; j < n; ++j) x += a[size_t(j)] * set.textures[size_t(j)].vertices[size_t(p)];
      blend[size_t(p)] = x;
    }
    sum += mesh_distance(train[t], blend);
  }
  return sum / double(std::max<size_t>(1, train.size()));
}

}  // namespace

double mesh_distance(const std::vector<Eigen::Vector3f>& a, const std::vector<Eigen::Vector3f>& b) {
  double s = 0;
  const size_t n = std::min({a.size(), b.size(), size_t(model::kPoints)});
  for (size_t i = 0; i < n; ++i) s += double((a[i] - b[i]).squaredNorm());
  return std::sqrt(s);
}

void blend_weights_from(const double* d, const double* k, int count, float* alpha) {
  if (count <= 1) {
    if (count == 1) alpha[0] = 1;
    return;
  }
  double lo = std::numeric_limits<double>::infinity();
  for (int i = 0; i < count; ++i) lo = std::min(lo, k[i] * d[i]);
  double sum = 0;
  for (int i = 0; i < count; ++i) sum += std::exp(-(k[i] * d[i] - lo));
  for (int i = 0; i < count; ++i) alpha[i] = float(std::exp(-(k[i] * d[i] - lo)) / sum);
}

void blend_weights(const TextureSet& set, int count, const std::vector<Eigen::Vector3f>& v,
                   std::vector<float>* alpha) {
  count = std::min<int>(count, int(set.textures.size()));
  alpha->resize(size_t(std::max(count, 0)));
  if (count <= 1) {
    if (count == 1) (*alpha)[0] = 1;
    return;
  }
  double d[16], k[16];
  count = std::min(count, 16);
  for (int i = 0; i < count; ++i) {
    d[i] = mesh_distance(v, set.textures[size_t(i)].vertices);
    k[i] = i < int(set.k.size()) ? set.k[size_t(i)] : 0.1;
  }
  blend_weights_from(d, k, count, alpha->data());
}

double fit_blending(const model::FaceModel& model, const FaceMesh& mesh, TextureSet* set) {
  const int n = int(set->textures.size());
  std::vector<std::vector<Eigen::Vector3f>> train;
  for (const model::PostureRecord& p : model.postures) {
    std::vector<Eigen::Vector3f> v;
    mesh.vertices(p.params, &v);
    v.resize(size_t(model::kPoints));
    train.push_back(std::move(v));
  }
  std::vector<std::vector<double>> dist(train.size(), std::vector<double>(size_t(n)));
  double median_d = 0;
  std::vector<double> all;
  for (size_t t = 0; t < train.size(); ++t)
    for (int j = 0; j < n; ++j) {
      dist[t][size_t(j)] = mesh_distance(train[t], set->textures[size_t(j)].vertices);
      all.push_back(dist[t][size_t(j)]);
    }
  if (!all.empty()) {
    std::nth_element(all.begin(), all.begin() + all.size() / 2, all.end());
    median_d = all[all.size() / 2];
  }
  const double k0 = median_d > 0 ? 1 / median_d : 0.1;
  if (n <= 1) {
    set->k.assign(size_t(n), k0);
    set->blend_fit_error_mm = criterion(train, dist, *set, std::vector<double>(size_t(n), 0));
    return set->blend_fit_error_mm;
  }
  // Nelder–Mead on log k, restarted once from the best point.
  auto f = [&](const std::vector<double>& x) { return criterion(train, dist, *set, x); };
  std::vector<double> best(static_cast<size_t>(n), std::log(k0));
  double fbest = f(best);
  for (int restart = 0; restart < 3; ++restart) {
    std::vector<std::vector<double>> s(static_cast<size_t>(n + 1), best);
    for (int j = 0; j < n; ++j) s[size_t(j + 1)][size_t(j)] += 1.0;
    std::vector<double> fs(static_cast<size_t>(n + 1));
    for (int i = 0; i <= n; ++i) fs[size_t(i)] = f(s[size_t(i)]);
    for (int it = 0; it < 400; ++it) {
      std::vector<int> order(static_cast<size_t>(n + 1));
      for (int i = 0; i <= n; ++i) order[size_t(i)] = i;
      std::sort(order.begin(), order.end(),
                [&](int a, int b) { return fs[size_t(a)] < fs[size_t(b)]; });
      const int lo = order[0], hi = order[size_t(n)], nh = order[size_t(n - 1)];
      if (fs[size_t(hi)] - fs[size_t(lo)] < 1e-7) break;
      std::vector<double> c(static_cast<size_t>(n), 0);
      for (int i = 0; i <= n; ++i)
        if (i != hi)
          for (int j = 0; j < n; ++j) c[size_t(j)] += s[size_t(i)][size_t(j)] / n;
      auto along = [&](double t) {
        std::vector<double> x(static_cast<size_t>(n));
        for (int j = 0; j < n; ++j)
          x[size_t(j)] = c[size_t(j)] + t * (s[size_t(hi)][size_t(j)] - c[size_t(j)]);
        return x;
      };
      std::vector<double> xr = along(-1);
      const double fr = f(xr);
      if (fr < fs[size_t(lo)]) {
        std::vector<double> xe = along(-2);
        const double fe = f(xe);
        if (fe < fr)
          s[size_t(hi)] = xe, fs[size_t(hi)] = fe;
        else
          s[size_t(hi)] = xr, fs[size_t(hi)] = fr;
      } else if (fr < fs[size_t(nh)]) {
        s[size_t(hi)] = xr, fs[size_t(hi)] = fr;
      } else {
        std::vector<double> xc = along(fr < fs[size_t(hi)] ? -0.5 : 0.5);
        const double fc = f(xc);
        if (fc < std::min(fr, fs[size_t(hi)])) {
          s[size_t(hi)] = xc, fs[size_t(hi)] = fc;
        } else {
          for (int i = 0; i <= n; ++i)
            if (i != lo) {
              for (int j = 0; j < n; ++j)
                s[size_t(i)][size_t(j)] =
                    0.5 * (s[size_t(i)][size_t(j)] + s[size_t(lo)][size_t(j)]);
              fs[size_t(i)] = f(s[size_t(i)]);
            }
        }
      }
    }
    for (int i = 0; i <= n; ++i)
      if (fs[size_t(i)] < fbest) fbest = fs[size_t(i)], best = s[size_t(i)];
  }
  set->k.resize(size_t(n));
  for (int j = 0; j < n; ++j)
    set->k[size_t(j)] = std::exp(std::clamp(best[size_t(j)], kLogMin, kLogMax));
  set->blend_fit_error_mm = fbest;
  return fbest;
}

}  // namespace mother::render
