// sim/simulate.hpp — renders a scene into a recording (capture's Matroska), its truth JSON and
// labels YAML: what `mother simulate` runs.
//
//   sim::Scene scene;  sim::load_scene(path, &scene, &why);
//   sim::SimulateOptions o;  o.out = "x.mkv";  o.truth = "x.truth.json";
//   sim::SimulateStats st;
//   if (!sim::simulate(scene, o, &st, &why)) ...;        // why names the file that failed
//
//   sim::FrameSimulator fs(scene);                         // one frame at a time (tests, bench)
//   cv::Mat bgr;  sim::TruthFrame t;
//   fs.render(7, &bgr, &t);
//
// Frame i: sequence i, timestamp_us = start_us + round(i·10⁶/fps); the script and head motion are
// sampled at t = i/fps (sub-frames over the shutter with motion blur; the truth is at t).
// Pitfalls: the same scene and seed give the same bytes (rendering is split by rows, never by a
// thread-count-dependent reduction). Truth visibility uses the depth buffers of the frame's last
// sub-frame render.
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "capture/frame.hpp"
#include "sim/rig_render.hpp"
#include "sim/scene.hpp"
#include "sim/speaker.hpp"
#include "sim/truth.hpp"

namespace mother::sim {

struct SimulateOptions {
  std::string out;          // recording (.mkv); required
  std::string truth;        // truth JSON; empty = none
  std::string labels;       // labels YAML; empty = none (speech scenes only)
  std::string png;          // snapshot PNG path; empty = none
  int snapshot_frame = -1;  // frame written to `png`; -1 = a frame in the middle
  bool progress = false;    // a progress line on stderr
  int threads = 2;          // render threads (the output does not depend on it)
};

struct SimulateStats {
  int frames = 0;
  double seconds = 0;
  double fps = 0;    // rendered frames per second (wall clock)
  size_t bytes = 0;  // payload bytes written
};

class FrameSimulator {
 public:
  explicit FrameSimulator(const Scene& scene, int threads = 2);
  ~FrameSimulator();
  // Renders frame `index` (BGR, noise applied) and fills its truth.
  void render(int index, cv::Mat* bgr, TruthFrame* truth);
  const Scene& scene() const { return scene_; }
  const Rig& rig() const { return renderer_->rig(); }
  const Mesh& head_mesh() const { return head_; }
  const Speaker& speaker() const { return *speaker_; }

 private:
  Scene scene_;
  std::unique_ptr<Speaker> speaker_;
  std::unique_ptr<RigRenderer> renderer_;
  Mesh head_, target_;
  Mesh hand_, scratch_;  // the occluder (sim/occluder.hpp); a pose for motion estimates
  // The webcam's exposure: sub-frame renders planned from the motion (sim/webcam_frame.cpp).
  void expose_webcam(int index, const Lighting& lights);
  PointArray points_;
  Eigen::Matrix4d head_from_target_ = Eigen::Matrix4d::Identity();
};

// BGR 8-bit → packed YUYV (BT.601 limited range, chroma averaged over each pixel pair).
void bgr_to_yuyv(const cv::Mat& bgr, std::vector<uint8_t>* yuyv);
// Encodes one frame's payload (MJPG via cv::imencode at `quality`, or YUYV).
void encode_frame(const cv::Mat& bgr, uint32_t fourcc, int quality, capture::Frame* frame);
// Phoneme / posture / word labels of a scene.
void scene_labels(const Scene& scene, std::vector<LabelSegment>* segments,
                  std::vector<LabelSegment>* words);

bool simulate(const Scene& scene, const SimulateOptions& options, SimulateStats* stats,
              std::string* why);

}  // namespace mother::sim
