// tests/tracker/tracker_fixture_util.hpp — the tracker's inputs made from the bundled fixtures,
// once per test process: the model from the corpus truth (the truth-derived model), the true
// rig, textures captured on the corpus frames at their true poses, and the mesh.
//
//   const tracker_test::Inputs& in = tracker_test::inputs();   // builds on first use (~seconds)
//   tracker::FrameTracker trk(in.model, in.mesh, in.textures, in.rig, opt);
//   cv::Mat bgr = tracker_test::fixture_frame("apa-ipi-upu.mkv", 22);
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "calib/rig.hpp"
#include "model/eval_truth.hpp"
#include "model/face_model.hpp"
#include "model/points.hpp"
#include "render/face_mesh.hpp"
#include "render/texture.hpp"
#include "tracker/segments.hpp"

namespace tracker_test {

struct Inputs {
  mother::model::FaceModel model;
  mother::render::FaceMesh mesh;
  mother::render::TextureSet textures;
  mother::calib::Rig rig;
  mother::model::Truth apa_truth;                             // fixtures/apa-ipi-upu.truth.json
  std::vector<mother::tracker::PhonemeSegment> apa_segments;  // its labels
};

std::string fixture(const std::string& name);  // MOTHER_SOURCE_DIR/fixtures/name
const Inputs& inputs();                        // aborts the test run on failure
// Truth frame i of the apa-ipi-upu fixture (a test failure, and frame 0, if there is none).
const mother::model::TruthFrame& truth_frame(int i);
// Decoded frames of a fixture recording (cached per file).
const std::vector<cv::Mat>& fixture_frames(const std::string& name);

}  // namespace tracker_test
