#include "tests/tracker/tracker_fixture_util.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>

#include "capture/decode.hpp"
#include "capture/source.hpp"
#include "model/eval_truth.hpp"
#include "model/build.hpp"
#include "render/blend.hpp"

namespace tracker_test {

using namespace mother;

std::string fixture(const std::string& name) {
  return std::string(MOTHER_SOURCE_DIR) + "/fixtures/" + name;
}

namespace {
[[noreturn]] void die(const std::string& why) {
  std::cerr << "tracker fixture: " << why << "\n";
  std::abort();
}

std::unique_ptr<Inputs> make_inputs() {
  auto in = std::make_unique<Inputs>();
  model::Truth corpus;
  base::Status s = model::load_truth(fixture("corpus.truth.json"), &corpus);
  if (!s.ok()) die(s.message);
  model::Labels labels;
  if (!(s = model::load_labels(fixture("corpus.labels.yaml"), &labels)).ok()) die(s.message);
  model::PointsFile pf;
  pf.rigid = corpus.rigid;
  for (const model::TruthFrame& f : corpus.frames)
    pf.frames.push_back({f.index, "", f.points, f.camera_from_head});
  std::vector<model::Posture> postures;
  std::string why;
  if (!model::select_postures(pf, &labels, &postures, &why)) die(why);
  model::BuildOptions bo;
  bo.leave_one_out = false;
  model::BuildReport rep;
  if (!model::build_model(postures, pf.rigid, bo, &in->model, &rep, &why)) die(why);
  in->rig = corpus.rig;
  in->mesh = render::FaceMesh::from_model(in->model);
  const std::vector<int> picks = render::pick_extremes(in->model, 5);
  std::vector<int> frames;
  for (int p : picks) frames.push_back(in->model.postures[size_t(p)].frame);
  std::vector<cv::Mat> bgr;
  if (!(s = render::read_frames(fixture("corpus.mkv"), frames, &bgr)).ok()) die(s.message);
  std::vector<render::CaptureFrame> cf;
  for (size_t i = 0; i < picks.size(); ++i) {
    const model::TruthFrame* t = corpus.frame(frames[i]);
    if (!t) die("corpus truth lacks frame " + std::to_string(frames[i]));
    render::CaptureFrame c;
    c.posture = picks[i];
    c.bgr = bgr[i];
    c.camera_from_head.matrix() = t->camera_from_head;
    c.points = t->points;
    cf.push_back(c);
  }
  if (!(s = render::capture_textures(in->model, in->mesh, in->rig, cf, &in->textures)).ok())
    die(s.message);
  render::fit_blending(in->model, in->mesh, &in->textures);
  if (!(s = model::load_truth(fixture("apa-ipi-upu.truth.json"), &in->apa_truth)).ok())
    die(s.message);
  double fps = 25;
  if (!(s = tracker::load_segments(fixture("apa-ipi-upu.labels.yaml"), &in->apa_segments, &fps))
           .ok())
    die(s.message);
  return in;
}
}  // namespace

const Inputs& inputs() {
  static std::once_flag once;
  static std::unique_ptr<Inputs> in;
  std::call_once(once, [] { in = make_inputs(); });
  return *in;
}

const std::vector<cv::Mat>& fixture_frames(const std::string& name) {
  static std::mutex mu;
  static std::map<std::string, std::vector<cv::Mat>> cache;
  std::lock_guard<std::mutex> lock(mu);
  auto it = cache.find(name);
  if (it != cache.end()) return it->second;
  std::vector<cv::Mat>& out = cache[name];
  std::unique_ptr<capture::FrameSource> src;
  base::Status s = capture::open_source("file:" + fixture(name), {}, &src);
  if (!s.ok() || !(s = src->start()).ok()) die(s.message);
  capture::Decoder dec;
  capture::Frame f;
  while ((s = src->next(&f, 1000)).ok() || s.is_timeout()) {
    if (!s.ok()) continue;
    cv::Mat bgr;
    if (dec.to_bgr(f, &bgr).ok()) out.push_back(bgr.clone());
  }
  src->stop();
  return out;
}

const mother::model::TruthFrame& truth_frame(int i) {
  const mother::model::TruthFrame* t = inputs().apa_truth.frame(i);
  EXPECT_NE(t, nullptr) << "apa-ipi-upu truth has no frame " << i;
  return t ? *t : *inputs().apa_truth.frame(0);
}

}  // namespace tracker_test
