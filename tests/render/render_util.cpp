#include "tests/render/render_util.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "model/build.hpp"
#include "model/eval_truth.hpp"
#include "render/raster.hpp"

namespace mother::render::testing {

const model::TruthFrame& Corpus::truth_of(int posture) const {
  return *truth.frame(model.postures[size_t(posture)].frame);
}

Eigen::Isometry3d Corpus::pose_of(int posture) const {
  return Eigen::Isometry3d(truth_of(posture).camera_from_head);
}

CaptureFrame Corpus::capture_frame(int posture) const {
  CaptureFrame f;
  f.posture = posture;
  f.bgr = frames[size_t(posture)];
  f.camera_from_head = pose_of(posture);
  f.points = truth_of(posture).points;
  return f;
}

double sample_rms(const cv::Mat& frame, const Synthesis& s, int* count) {
  double e = 0;
  int n = 0;
  for (const ViewSynthesis& v : s.view)
    for (const Sample& smp : v.samples) {
      const Eigen::Vector3f c =
          bilinear_bgr(frame.data, frame.step, frame.cols, frame.rows, smp.px.x(), smp.px.y());
      const double g = 0.114 * c[0] + 0.587 * c[1] + 0.299 * c[2];
      e += (g - smp.grey) * (g - smp.grey);
      ++n;
    }
  if (count) *count = n;
  return n ? std::sqrt(e / n) : 0;
}

const Corpus& corpus() {
  static Corpus* c = [] {
    auto* c = new Corpus;
    const std::string dir = std::string(MOTHER_SOURCE_DIR) + "/fixtures/";
    auto die = [](const std::string& m) {
      std::fprintf(stderr, "render tests: %s\n", m.c_str());
      std::abort();
    };
    base::Status s = model::load_truth(dir + "corpus.truth.json", &c->truth);
    if (!s.ok()) die(s.message);
    model::Labels labels;
    s = model::load_labels(dir + "corpus.labels.yaml", &labels);
    if (!s.ok()) die(s.message);
    model::PointsFile pf;
    pf.rigid = c->truth.rigid;
    for (const model::TruthFrame& f : c->truth.frames)
      pf.frames.push_back({f.index, "", f.points, f.camera_from_head});
    std::vector<model::Posture> postures;
    std::string why;
    if (!model::select_postures(pf, &labels, &postures, &why)) die(why);
    model::BuildOptions opt;
    opt.leave_one_out = false;
    model::BuildReport report;
    if (!model::build_model(postures, pf.rigid, opt, &c->model, &report, &why)) die(why);
    c->mesh = FaceMesh::from_model(c->model);
    std::vector<int> idx;
    for (const auto& p : c->model.postures) idx.push_back(p.frame);
    s = read_frames(dir + "corpus.mkv", idx, &c->frames);
    if (!s.ok()) die(s.message);
    return c;
  }();
  return *c;
}

ColourCounts count_bead_and_makeup(const cv::Mat& bgr, const cv::Mat& face) {
  ColourCounts n;
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols; ++x) {
      if (!face.at<uint8_t>(y, x)) continue;
      ++n.face;
      const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
      const int b = p[0], g = p[1], r = p[2], sum = b + g + r;
      n.green += g - r > 40 && g - b > 40;
      n.blue += sum >= 90 && double(b - std::max(r, g)) / sum >= 0.12;
    }
  return n;
}

}  // namespace mother::render::testing
