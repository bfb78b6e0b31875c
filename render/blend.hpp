// render/blend.hpp — the paper's blending weights (§3.2): αᵢ(M) = exp(−kᵢ d(M, Mᵢ)), and the
// fit of the kᵢ over the training meshes.
//
//   std::vector<float> alpha;
//   render::blend_weights(set, 5, vertices, &alpha);   // sums to 1; allocation-free once sized
//   double err = render::fit_blending(model, mesh, &set);   // sets set.k, set.blend_fit_error_mm
//
// d(M, Mᵢ) is the Euclidean distance between all 64 points of the two meshes (the 192 stacked
// coordinates, mm; the interpolated lip vertices are left out, they would weigh the lips 5
// times). The paper does not normalise the αᵢ; we do (Σαᵢ = 1, computed with the smallest
// kᵢdᵢ subtracted so nothing underflows), so that a posture far from every texture is not
// darkened. Fit: kᵢ = argmin Σ_{training postures t} d(M_t, Σⱼ αⱼ(M_t) Mⱼ) — the training
// meshes are the model's meshes at the postures' parameters — by Nelder–Mead on log kᵢ,
// kᵢ ∈ [1e-4, 10] /mm.
// Pitfalls: with one texture α = 1 whatever k; the criterion is flat in a kᵢ whose texture
// never matters, so its value only means "this texture is used that sharply".
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "model/face_model.hpp"
#include "render/face_mesh.hpp"
#include "render/texture.hpp"

namespace mother::render {

// Over the first 64 vertices (the model's points).
double mesh_distance(const std::vector<Eigen::Vector3f>& a, const std::vector<Eigen::Vector3f>& b);

// Weights of the first `count` textures of `set` for the mesh `vertices` (count ≤ size; 1 → {1}).
// set.k must have at least `count` entries when count > 1.
void blend_weights(const TextureSet& set, int count, const std::vector<Eigen::Vector3f>& vertices,
                   std::vector<float>* alpha);

// Same weights from distances (d[i], mm) and sharpness k[i].
void blend_weights_from(const double* d, const double* k, int count, float* alpha);

// Fits set->k for all its textures; returns (and stores) the criterion's mean per posture, mm.
double fit_blending(const model::FaceModel& model, const FaceMesh& mesh, TextureSet* set);

}  // namespace mother::render
