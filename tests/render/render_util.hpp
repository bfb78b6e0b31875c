// tests/render/render_util.hpp — the corpus fixture for render tests, loaded once per process:
// the truth-derived model (as `mother build-model fixtures/corpus.truth.json` makes it), its
// mesh, the truth rig, the truth frames and the decoded frames of the 34 labelled postures.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "model/eval_truth.hpp"
#include "model/face_model.hpp"
#include "model/points.hpp"
#include "render/face_mesh.hpp"
#include "render/synth.hpp"
#include "render/texture.hpp"

namespace mother::render::testing {

struct Corpus {
  model::FaceModel model;
  FaceMesh mesh;
  model::Truth truth;           // rig + frames
  std::vector<cv::Mat> frames;  // decoded, one per model posture (same order)
  const model::TruthFrame& truth_of(int posture) const;
  Eigen::Isometry3d pose_of(int posture) const;
  CaptureFrame capture_frame(int posture) const;
};

const Corpus& corpus();  // aborts the test binary when the fixture is missing

// Grey RMS (0–255) between the frame (bilinear at each sample's pixel) and the samples of
// both views of a synthesis; *count receives the number of samples.
double sample_rms(const cv::Mat& frame_bgr, const Synthesis& s, int* count = nullptr);

// The avatar's colour checks: bead-green pixels (G more than 40 levels above both R and B) and
// make-up-blue ones (blueness (b − max(r,g))/(r+g+b) ≥ 0.12, on pixels bright enough for the
// ratio to mean something: r+g+b ≥ 90), among the non-zero pixels of `face` (CV_8U).
struct ColourCounts {
  int face = 0, green = 0, blue = 0;
};
ColourCounts count_bead_and_makeup(const cv::Mat& bgr, const cv::Mat& face);

}  // namespace mother::render::testing
