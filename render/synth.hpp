// render/synth.hpp — CPU synthesis of the textured face in both views of the rig, for the
// tracker (analysis-by-synthesis) and for `mother resynth`. No OpenGL: runs in the tracker thread.
//
//   render::FaceMesh mesh = render::FaceMesh::from_model(model);     // once
//   render::TextureSet tex;  render::TextureSet::load(model_path, &tex);  // <model>.textures/
//   render::SynthOptions opt;  opt.textures = 5;
//   render::Synthesizer synth(model, mesh, tex, rig, opt);
//   render::Synthesis out;                                            // reuse across calls
//   synth.run(params, camera_from_head, &out);                        // allocation-free once warm
//   // out.view[render::kDirect].bgr / .mask: the synthetic face over the frame (images on)
//   // out.view[v].samples: surface samples visible in view v with their synthetic colour,
//   //   full-frame pixel and d(pixel)/d(head-frame position) — what a Gauss–Newton fit needs.
//
// Model of the image (paper §4): I(M) = Σᵢ αᵢ(M) · S(M, [Mᵢ, Tᵢ]) — each of the textures Tᵢ,
// captured on training mesh Mᵢ, is laid onto the current mesh M triangle by triangle (morphing,
// perspective-correct, bilinear), and the results are blended with αᵢ = exp(−kᵢ d(M, Mᵢ))
// normalised to sum 1 (the paper does not normalise; we do, so brightness does not drift).
//
// Samples: a fixed set of barycentric points per mesh triangle (spacing chosen on the mean
// posture, `sample_spacing_px`), so the same physical surface point keeps its index from call to
// call and from frame to frame; a sample is reported in a view only where its triangle faces the
// view and the sample is not occluded (z-buffer at `zbuffer_scale` of the view).
// The mirror view is the camera's image of the reflected face (Rig::reflect): the derivative
// d_px_d_x includes the reflection. A rig without a mirror (calib::Rig::has_mirror() false)
// gets the direct view only: view[kMirror] has no samples (and, with images, an all-zero
// picture and mask), and its pass is skipped.
//
// Pitfalls: pixels are full-frame pixels of the unflipped frame, like calib::Rig. The derivative
// is with respect to the sample's position in the *head* frame; chain it with the mesh basis for
// parameters (FaceMesh::vertex_basis) and with camera_from_head for the pose. Colours are BGR
// 0–255 floats; `grey` is 0.114 B + 0.587 G + 0.299 R (OpenCV's weights).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "calib/rig.hpp"
#include "model/face_model.hpp"
#include "render/face_mesh.hpp"
#include "render/texture.hpp"

namespace mother::render {

enum ViewIndex { kDirect = 0, kMirror = 1 };

struct SynthOptions {
  int textures = 5;                // 1: the neutral texture only (paper Fig. 3a); 5: blended (3b)
  bool images = true;              // rasterise full synthetic images + masks (resynth, display);
                                   // false: samples only (tracker inner loop, much faster)
  double sample_spacing_px = 2.0;  // distance between surface samples on the mean posture in the
                                   // direct view, pixels (> 0); smaller = more samples, slower
  double zbuffer_scale = 0.5;      // resolution of the occlusion test relative to the view (0–1]
  bool other_view = false;         // texture a triangle a texture did not see in this view from
                                   // its other view (the avatar's look, as OpenGL draws it);
                                   // false for the tracker (the other view is lit differently)
  bool check(std::string* why) const;
};

struct Sample {
  int index = 0;                        // stable id of the surface sample (triangle-major)
  int triangle = 0;                     // index into FaceMesh::triangles
  Eigen::Vector3f bary{1, 0, 0};        // barycentric weights of the triangle's 3 vertices
  Eigen::Vector2f px{0, 0};             // full-frame pixel in this view
  Eigen::Matrix<float, 2, 3> d_px_d_x;  // d(px)/d(x_in_head) at this sample
  Eigen::Vector3f x_in_head{0, 0, 0};   // the sample's 3D position, head frame, mm
  Eigen::Vector3f bgr{0, 0, 0};         // synthetic colour (blended textures), 0–255
  float grey = 0;                       // synthetic grey level, 0–255
};

struct ViewSynthesis {
  cv::Mat bgr;                  // CV_8UC3 frame-sized synthesis (only when images = true)
  cv::Mat mask;                 // CV_8U frame-sized, 255 where the face covers the pixel
  cv::Rect roi;                 // bounding box of the mask in the frame
  std::vector<Sample> samples;  // visible samples (capacity kept across calls)
};

struct Synthesis {
  std::array<ViewSynthesis, 2> view;  // [kDirect], [kMirror]
  std::vector<float> alpha;           // blending weight of each texture used (sums to 1)
};

class Synthesizer {
 public:
  // The model, mesh, textures and rig must outlive the synthesizer.
  Synthesizer(const model::FaceModel& model, const FaceMesh& mesh, const TextureSet& textures,
              const calib::Rig& rig, const SynthOptions& options);
  ~Synthesizer();
  Synthesizer(const Synthesizer&) = delete;
  Synthesizer& operator=(const Synthesizer&) = delete;

  // Synthesises both views for the posture `params` at `camera_from_head` (mm).
  void run(const model::Params& params, const Eigen::Isometry3d& camera_from_head, Synthesis* out);

  const SynthOptions& options() const { return options_; }
  int sample_count() const;  // surface samples in all (visible or not)

 private:
  struct Impl;
  SynthOptions options_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mother::render
