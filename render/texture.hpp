// render/texture.hpp — textures captured on training meshes (paper §4), keyed to the mesh so
// they can be laid onto any other mesh, and the file that stores them next to the model.
//
//   std::vector<int> picks = render::pick_extremes(model, 5);  // farthest-point selection
//   render::TextureSet set;
//   base::Status s = render::capture_textures(model, mesh, rig, frames, picks, &set);
//   render::fit_blending(model, mesh, &set);   // kᵢ by the paper's criterion
//   s = set.save("model.yaml");                // writes model.textures/ (PNGs + textures.yaml)
//   s = render::TextureSet::load("model.yaml", &set);
//
// A texture is a training frame's pixels around the face in each view plus, for every mesh
// vertex, where that vertex was in the frame (its texture coordinate), and which triangles were
// visible in each view: morphing maps each triangle of the target mesh to the same triangle of
// the source mesh in the texture image.
//
// Pitfalls: texture coordinates are pixels of the stored crop (not normalised); a triangle not
// visible in a view at capture time has no texture there (blending skips that texture for it,
// and the synthesis leaves out a triangle no texture saw in that view).
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "base/status.hpp"
#include "calib/rig.hpp"
#include "model/face_model.hpp"
#include "render/face_mesh.hpp"

namespace mother::render {

struct ViewTexture {
  cv::Mat bgr;                         // CV_8UC3 crop of the training frame around the face
  cv::Point origin{0, 0};              // crop's top-left corner in the full frame, pixels
  std::vector<Eigen::Vector2f> uv;     // per vertex: pixel in `bgr` (NaN when not projected)
  std::vector<float> inv_depth;        // per vertex: 1/z in the (virtual) camera, for
                                       // perspective-correct morphing
  std::vector<uint8_t> triangle_seen;  // per triangle: 1 when visible at capture time
};

struct Texture {
  std::string posture;                           // training posture name
  int frame = -1;                                // frame index in the corpus recording
  model::Params params = model::Params::Zero();  // the posture's parameters
  std::vector<Eigen::Vector3f> vertices;         // the source mesh Mᵢ (head frame, mm)
  std::array<ViewTexture, 2> views;              // [direct], [mirror]
  Eigen::Matrix4d camera_from_head = Eigen::Matrix4d::Identity();  // the frame's head pose
};

struct TextureSet {
  std::vector<Texture> textures;  // textures[0] is the neutral one (closest to the mean)
  std::vector<double> k;          // blending sharpness kᵢ per texture, 1/mm
  double blend_fit_error_mm = 0;  // the criterion's value at the fitted kᵢ (mean over postures)

  // Stored next to the model: "<dir>/<stem>.textures/textures.yaml" + one PNG per texture view.
  base::Status save(const std::string& model_path) const;
  static base::Status load(const std::string& model_path, TextureSet* set);

  // Colours of the mouth parts measured on the textures' frames (BGR 0–255; render/parts.hpp
  // defaults until measured), applied by MouthParts::set_colours.
  Eigen::Vector3f teeth_bgr{175, 200, 212}, gums_bgr{105, 110, 175}, mouth_bgr{14, 12, 36};
  // The rig the textures were captured with (saved as rig.yaml beside them), so pictures of
  // the model (`mother model show`) can be rendered without one.
  calib::Rig rig;
  bool has_rig = false;
};

// "<dir>/<stem>.textures" for "<dir>/<stem>.yaml".
std::string textures_dir(const std::string& model_path);

// Farthest-point selection of `count` training postures (indices into model.postures) on the
// model meshes of their parameters, starting from the posture nearest the mean (the neutral
// one), with d = mesh_distance. count is clamped to the number of postures.
// usable (empty: all): postures that may be picked, e.g. those whose frame has a head pose.
std::vector<int> pick_extremes(const model::FaceModel& model, int count,
                               const std::vector<bool>& usable = {});

// One training frame to capture a texture from.
struct CaptureFrame {
  int posture = -1;  // index into model.postures
  cv::Mat bgr;       // the decoded full frame, CV_8UC3
  Eigen::Isometry3d camera_from_head = Eigen::Isometry3d::Identity();
  model::PointSet points;  // measured (or truth) points of the frame, head frame;
                           // missing ones are taken from the model's fit
};

// Captures one texture per frame (in order: frames[0] becomes textures[0]) in both views:
// the crop around the projected mesh, per-vertex uv and 1/z, and per-triangle visibility
// (facing the view, inside its split rectangle, not hidden by the face or the mouth parts).
// Also measures the parts' colours from the frames. Leaves k / blend_fit_error_mm unset (call
// fit_blending). kBadInput when a frame is empty or a posture index is out of range.
base::Status capture_textures(const model::FaceModel& model, const FaceMesh& mesh,
                              const calib::Rig& rig, const std::vector<CaptureFrame>& frames,
                              TextureSet* set);

// Decodes the frames with the given indices (any order) from a recording, via capture/'s
// replay source. kBadInput naming the file when one is missing.
base::Status read_frames(const std::string& path, const std::vector<int>& indices,
                         std::vector<cv::Mat>* bgr);

}  // namespace mother::render
