#include "sim/simulate.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "capture/recording.hpp"
#include "sim/occluder.hpp"

namespace mother::sim {

FrameSimulator::FrameSimulator(const Scene& scene, int threads) : scene_(scene) {
  speaker_ = std::make_unique<Speaker>(scene_.speaker);
  renderer_ = std::make_unique<RigRenderer>(scene_.rig, threads);
  if (scene_.occluder.enabled) hand_ = build_hand_mesh(scene_.occluder);
  if (scene_.target) {
    target_ = build_target_mesh(scene_.layout, 16, &scene_.rig.paper);
    head_from_target_ = scene_.layout.target_from_head.inverse();
  }
}

FrameSimulator::~FrameSimulator() = default;

void FrameSimulator::render(int index, cv::Mat* bgr, TruthFrame* t) {
  const Scene& s = scene_;
  const Rig& rig = renderer_->rig();
  const Lighting lights = s.lights_at(index);
  const int sub = rig.sensor.blur_subframes;
  renderer_->begin_frame();
  std::vector<SceneObject> objs;
  // Sub-frames: the exposure spans `shutter` of the frame interval, centred on the frame time;
  // the last one is at the centre so the truth (and its depth buffers) belong to time i/fps.
  // The webcam presets plan their own exposure (motion blur, rolling shutter).
  if (rig.webcam.enabled) expose_webcam(index, lights);
  for (int k = 0; k < sub && !rig.webcam.enabled; ++k) {
    const double off = sub == 1 ? 0 : rig.sensor.shutter * ((k + 1.0) / sub - 0.5 - 0.5 / sub);
    const double fi = index + (k == sub - 1 ? 0.0 : off - rig.sensor.shutter * 0.5 / sub);
    const ScriptFrame sf = s.script_at(fi);
    speaker_->pose(sf.articulators, &head_, &points_);
    const Eigen::Matrix4d cfh = s.camera_from_head(fi);
    objs.clear();
    objs.push_back({&head_, cfh, kIdHead});
    if (s.target) objs.push_back({&target_, cfh * head_from_target_, kIdTarget});
    Eigen::Matrix4d hfh;
    if (hand_pose(s.occluder, fi, &hfh)) objs.push_back({&hand_, cfh * hfh, kIdHand});
    renderer_->accumulate(objs, lights, 1.f / sub);
  }
  renderer_->finish(s.seed, uint64_t(index), bgr);
  if (!t) return;
  const ScriptFrame sf = s.script_at(index);
  t->index = index;
  t->sequence = uint64_t(index);
  t->timestamp_us = s.start_us + int64_t(std::llround(index * 1e6 / rig.fps));
  t->phoneme = sf.phoneme;
  t->articulators = sf.articulators;
  t->camera_from_head = s.camera_from_head(index);
  if (s.target) t->camera_from_target = t->camera_from_head * head_from_target_;
  t->points_in_head = points_;
  const double bead_tol = 1.0 + s.speaker.bead_diameter_mm;
  const int points = int(points_.size()), beads = speaker_->bead_count();
  t->direct.resize(points);
  t->mirror.resize(points);
  for (int i = 0; i < points; ++i) {
    const Eigen::Vector3d x =
        (t->camera_from_head * points_[i].cast<double>().homogeneous()).head<3>();
    const double tol = i < beads ? bead_tol : 1.0;
    Eigen::Vector2d px;
    t->direct[i].reset();
    t->mirror[i].reset();
    if (rig.camera.project(x, &px) && rig.direct.contains(px.x(), px.y()) &&
        renderer_->visible_direct(x, tol))
      t->direct[i] = px;
    if (rig.camera.project(rig.reflect(x), &px) && rig.mirror_view.contains(px.x(), px.y()) &&
        renderer_->visible_mirror(x, tol))
      t->mirror[i] = px;
  }
  if (s.occluder.enabled) {
    // The points the hand hides: not seen, and the hand is what their pixel shows in front.
    t->hidden.emplace();
    for (size_t i = 0; i < t->points_in_head.size(); ++i) {
      const Eigen::Vector3d x =
          (t->camera_from_head * t->points_in_head[i].cast<double>().homogeneous()).head<3>();
      Eigen::Vector2d px;
      const bool d = !t->direct[i] && rig.camera.project(x, &px) &&
                     rig.direct.contains(px.x(), px.y()) &&
                     renderer_->covered_by(x, kIdHand, false, 1.0);
      const bool m = !t->mirror[i] && rig.camera.project(rig.reflect(x), &px) &&
                     rig.mirror_view.contains(px.x(), px.y()) &&
                     renderer_->covered_by(x, kIdHand, true, 1.0);
      if (d || m) t->hidden->push_back(int(i));
    }
  }
}

void bgr_to_yuyv(const cv::Mat& bgr, std::vector<uint8_t>* out) {
  const int W = bgr.cols, H = bgr.rows;
  out->resize(size_t(W) * H * 2);
  for (int y = 0; y < H; ++y) {
    const uint8_t* s = bgr.ptr<uint8_t>(y);
    uint8_t* d = out->data() + size_t(y) * W * 2;
    for (int x = 0; x + 1 < W; x += 2) {
      int yy[2], u = 0, v = 0;
      for (int k = 0; k < 2; ++k) {
        const int b = s[3 * (x + k)], g = s[3 * (x + k) + 1], r = s[3 * (x + k) + 2];
        // BT.601 limited range (what cameras send and OpenCV's YUV2BGR_YUYV expects).
        yy[k] = ((66 * r + 129 * g + 25 * b + 128) >> 8) + 16;
        u += -38 * r - 74 * g + 112 * b;
        v += 112 * r - 94 * g - 18 * b;
      }
      d[2 * x] = uint8_t(yy[0]);
      d[2 * x + 1] = uint8_t(std::clamp(((u + 256) >> 9) + 128, 16, 240));
      d[2 * x + 2] = uint8_t(yy[1]);
      d[2 * x + 3] = uint8_t(std::clamp(((v + 256) >> 9) + 128, 16, 240));
    }
  }
}

void encode_frame(const cv::Mat& bgr, uint32_t fourcc, int quality, capture::Frame* f) {
  f->width = bgr.cols;
  f->height = bgr.rows;
  f->corrupt = false;
  if (fourcc == capture::kFourccYUYV) {
    f->fourcc = capture::kFourccYUYV;
    f->stride = bgr.cols * 2;
    bgr_to_yuyv(bgr, &f->payload);
  } else {
    f->fourcc = capture::kFourccMJPG;
    f->stride = 0;
    cv::imencode(".jpg", bgr, f->payload, {cv::IMWRITE_JPEG_QUALITY, quality});
  }
}

void scene_labels(const Scene& s, std::vector<LabelSegment>* segs,
                  std::vector<LabelSegment>* words) {
  segs->clear();
  words->clear();
  const int n = s.frame_count();
  if (!s.postures.empty()) {
    const std::vector<int> st = s.posture_starts();
    for (size_t k = 0; k < s.postures.size(); ++k) {
      const Posture& p = s.postures[k];
      LabelSegment l{p.name, st[k], st[k] + p.frames - 1,
                     p.center ? st[k] + (p.frames - 1) / 2 : -1};
      if (l.first_frame >= n) break;
      l.last_frame = std::min(l.last_frame, n - 1);
      if (l.center >= n) l.center = -1;
      segs->push_back(l);
    }
    return;
  }
  const double fps = s.rig.fps;
  auto frame_range = [&](double a, double b, LabelSegment* l) {
    l->first_frame = int(std::ceil(a * fps - 1e-9));
    l->last_frame = std::min(n - 1, int(std::ceil(b * fps - 1e-9)) - 1);
    return l->last_frame >= l->first_frame && l->first_frame < n;
  };
  for (const PhoneSegment& p : s.segments) {
    LabelSegment l{p.phoneme, 0, 0, -1};
    if (frame_range(p.start_s, p.end_s, &l)) {
      l.center = (l.first_frame + l.last_frame) / 2;
      segs->push_back(l);
    }
  }
  if (s.utterance.empty()) {
    // Explicit phoneme lists: a word is a maximal run of non-pause phonemes.
    for (size_t i = 0; i < s.segments.size();) {
      if (s.segments[i].phoneme == "_") {
        ++i;
        continue;
      }
      size_t j = i;
      std::string name;
      while (j < s.segments.size() && s.segments[j].phoneme != "_") name += s.segments[j++].phoneme;
      LabelSegment l{name, 0, 0, -1};
      if (frame_range(s.segments[i].start_s, s.segments[j - 1].end_s, &l)) {
        l.center = (l.first_frame + l.last_frame) / 2;
        words->push_back(l);
      }
      i = j;
    }
    return;
  }
  // Words: the utterance's space-separated groups, one phoneme per character.
  size_t seg = 0;
  std::string word;
  for (size_t i = 0; i <= s.utterance.size(); ++i) {
    const char c = i < s.utterance.size() ? s.utterance[i] : ' ';
    if (c != ' ') {
      word += c;
      continue;
    }
    if (word.empty()) continue;
    if (seg + word.size() <= s.segments.size() && word.find('_') == std::string::npos) {
      LabelSegment l{word, 0, 0, -1};
      if (frame_range(s.segments[seg].start_s, s.segments[seg + word.size() - 1].end_s, &l)) {
        l.center = (l.first_frame + l.last_frame) / 2;
        words->push_back(l);
      }
    }
    seg += word.size();
    word.clear();
  }
}

bool simulate(const Scene& scene, const SimulateOptions& o, SimulateStats* stats,
              std::string* why) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  FrameSimulator sim(scene, o.threads);
  const Rig& rig = sim.rig();
  const int n = scene.frame_count();
  capture::SourceInfo info;
  info.kind = "sim";
  info.name = scene.path.empty() ? scene.name : scene.path;
  info.description = "mother simulate: virtual rig and speaker";
  info.fourcc = rig.fourcc();
  info.width = rig.camera.width;
  info.height = rig.camera.height;
  info.stride = info.fourcc == capture::kFourccYUYV ? 2 * info.width : 0;
  info.fps = rig.fps;
  info.buffer_count = 0;
  info.tags = {{"scene", scene.name}, {"seed", std::to_string(scene.seed)}, {"simulated", "1"}};
  capture::RecordingWriter writer;
  base::Status st = writer.open(o.out, info);
  if (!st.ok()) {
    if (why) *why = st.message;
    return false;
  }
  std::optional<Eigen::Matrix4d> tfh;
  if (scene.target) tfh = scene.layout.target_from_head;
  TruthWriter truth(rig, scene.name, scene.seed, tfh);
  truth.set_speaker(sim.speaker());
  const int snap = o.snapshot_frame >= 0 ? std::min(o.snapshot_frame, n - 1) : n / 2;
  cv::Mat bgr;
  capture::Frame frame;
  TruthFrame tf;
  size_t bytes = 0;
  for (int i = 0; i < n; ++i) {
    sim.render(i, &bgr, &tf);
    truth.add(tf);
    encode_frame(bgr, rig.fourcc(), rig.sensor.jpeg_quality, &frame);
    frame.sequence = tf.sequence;
    frame.timestamp_us = tf.timestamp_us;
    bytes += frame.payload.size();
    st = writer.write(frame);
    if (!st.ok()) {
      if (why) *why = st.message;
      return false;
    }
    if (!o.png.empty() && i == snap && !cv::imwrite(o.png, bgr)) {
      if (why) *why = o.png + ": cannot write the snapshot";
      return false;
    }
    if (o.progress && (i % 10 == 9 || i == n - 1)) {
      const double s = std::chrono::duration<double>(clock::now() - t0).count();
      std::fprintf(stderr, "\rsimulate %s: frame %d/%d  %.1f fps", scene.name.c_str(), i + 1, n,
                   (i + 1) / s);
      std::fflush(stderr);
    }
  }
  if (o.progress) std::fprintf(stderr, "\n");
  st = writer.close();
  if (!st.ok()) {
    if (why) *why = st.message;
    return false;
  }
  if (!o.truth.empty() && !truth.write(o.truth, why)) return false;
  if (!o.labels.empty()) {
    std::vector<LabelSegment> segs, words;
    scene_labels(scene, &segs, &words);
    if (!write_text(o.labels, labels_to_yaml(scene.name, rig.fps, n, segs, words), why))
      return false;
  }
  if (stats) {
    stats->frames = n;
    stats->seconds = std::chrono::duration<double>(clock::now() - t0).count();
    stats->fps = n / std::max(1e-9, stats->seconds);
    stats->bytes = bytes;
  }
  return true;
}

}  // namespace mother::sim
