#include "sim/truth.hpp"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "sim/speaker_params.hpp"

namespace mother::sim {
namespace {

using json = nlohmann::json;

double round_to(double v, double q) {
  const double r = std::round(v * q) / q;
  return r == 0 ? 0.0 : r;  // no "-0"
}

json matrix(const Eigen::Matrix4d& m) {
  json a = json::array();
  for (int r = 0; r < 4; ++r) {
    json row = json::array();
    for (int c = 0; c < 4; ++c) row.push_back(round_to(m(r, c), c < 3 && r < 3 ? 1e8 : 1e5));
    a.push_back(row);
  }
  return a;
}

json pixels(const std::vector<std::optional<Eigen::Vector2d>>& px) {
  json a = json::array();
  for (const auto& p : px)
    a.push_back(p ? json::array({round_to(p->x(), 1e4), round_to(p->y(), 1e4)}) : json(nullptr));
  return a;
}

}  // namespace

TruthWriter::TruthWriter(const Rig& rig, const std::string& scene, uint64_t seed,
                         std::optional<Eigen::Matrix4d> target_from_head)
    : rig_(rig), scene_(scene), seed_(seed), target_from_head_(target_from_head) {
  rig_.update();
}

void TruthWriter::set_speaker(const Speaker& s) {
  names_ = s.names();
  rigid_ = s.rigid();
  described_ = s.described();
  speaker_id_ = s.options().id;
  beads_count_ = s.bead_count();
  bead_diameter_mm_ = s.options().bead_diameter_mm;
  speaker_fields_ = s.params().fields();
  beads_visible_ = s.options().beads;
  lip_makeup_ = s.options().lip_makeup;
  natural_lip_rgb_ = s.params().natural_lip_rgb;
}

void TruthWriter::add(const TruthFrame& f) { frames_.push_back(f); }

std::string TruthWriter::to_json() const {
  json j;
  j["scene"] = scene_;
  j["seed"] = seed_;
  j["fps"] = rig_.fps;
  j["units"] = "mm; pixels are full-frame, OpenCV convention (integer = pixel centre)";
  j["head_frame"] = kHeadFrameDoc;
  const CameraModel& c = rig_.camera;
  json rig;
  rig["image_size"] = {c.width, c.height};
  rig["K"] = {{c.fx, 0.0, c.cx}, {0.0, c.fy, c.cy}, {0.0, 0.0, 1.0}};
  rig["dist"] = {c.k1, c.k2, c.p1, c.p2, c.k3};
  if (!rig_.has_mirror()) {
    // Monocular: the whole frame (or the scene's rectangle) is the direct view; no mirror.
    rig["split"] = {{"direct", {rig_.direct.x, rig_.direct.y, rig_.direct.w, rig_.direct.h}},
                    {"mirror", nullptr}};
    rig["mirror"] = nullptr;
  } else {
    rig["split"] = {
        {"direct", {rig_.direct.x, rig_.direct.y, rig_.direct.w, rig_.direct.h}},
        {"mirror",
         {rig_.mirror_view.x, rig_.mirror_view.y, rig_.mirror_view.w, rig_.mirror_view.h}}};
    rig["mirror"] = {
        {"normal", {rig_.mirror_normal.x(), rig_.mirror_normal.y(), rig_.mirror_normal.z()}},
        {"distance_mm", rig_.mirror_distance},
        {"angle_deg", rig_.mirror.angle_deg},
        {"reflectance", rig_.mirror.reflectance},
        {"center_mm", {rig_.mirror_center.x(), rig_.mirror_center.y(), rig_.mirror_center.z()}},
        {"size_mm", {rig_.mirror.width_mm, rig_.mirror.height_mm}}};
  }
  rig["fps"] = rig_.fps;
  j["rig"] = rig;
  j["point_names"] = names_;
  j["rigid"] = rigid_;
  // Only when false, so the truths of beaded, made-up speakers keep their bytes.
  if (!beads_visible_) j["beads_visible"] = false;
  if (!lip_makeup_) {
    j["lip_makeup"] = false;
    j["natural_lip_rgb"] = {round_to(natural_lip_rgb_.x(), 1e5),
                            round_to(natural_lip_rgb_.y(), 1e5),
                            round_to(natural_lip_rgb_.z(), 1e5)};
  }
  if (described_) {
    json sp;
    sp["id"] = speaker_id_;
    sp["beads_count"] = beads_count_;
    sp["bead_diameter_mm"] = round_to(bead_diameter_mm_, 1e4);
    for (const auto& [key, value] : speaker_fields_) {  // "group.sub.name" → nested objects
      json* at = &sp;
      size_t from = 0;
      for (size_t dot; (dot = key.find('.', from)) != std::string::npos; from = dot + 1)
        at = &(*at)[key.substr(from, dot - from)];
      (*at)[key.substr(from)] = round_to(value, 1e5);
    }
    j["speaker"] = sp;
  }
  j["articulator_names"] = Articulators::names();
  if (target_from_head_) j["target_from_head"] = matrix(*target_from_head_);
  json frames = json::array();
  const auto& names = Articulators::names();
  for (const TruthFrame& f : frames_) {
    json fr;
    fr["index"] = f.index;
    fr["sequence"] = f.sequence;
    fr["timestamp_us"] = f.timestamp_us;
    fr["phoneme"] = f.phoneme ? json(*f.phoneme) : json(nullptr);
    json art = json::object();
    const std::vector<float> v = f.articulators.values();
    for (size_t k = 0; k < names.size() && k < v.size(); ++k) art[names[k]] = round_to(v[k], 1e5);
    fr["articulators"] = art;
    fr["camera_from_head"] = matrix(f.camera_from_head);
    if (f.camera_from_target) fr["camera_from_target"] = matrix(*f.camera_from_target);
    json pts = json::array();
    for (const auto& p : f.points_in_head)
      pts.push_back({round_to(p.x(), 1e4), round_to(p.y(), 1e4), round_to(p.z(), 1e4)});
    fr["points_in_head"] = pts;
    fr["points_px"] = {{"direct", pixels(f.direct)}, {"mirror", pixels(f.mirror)}};
    if (f.hidden) {
      json h = json::array();
      for (int i : *f.hidden) h.push_back(names_[size_t(i)]);
      fr["hidden"] = h;
    }
    frames.push_back(fr);
  }
  j["frames"] = frames;
  return j.dump();
}

bool write_text(const std::string& path, const std::string& text, std::string* why) {
  std::ofstream f(path, std::ios::binary);
  f << text;
  f.close();
  if (!f) {
    if (why) *why = path + ": cannot write";
    return false;
  }
  return true;
}

bool TruthWriter::write(const std::string& path, std::string* why) const {
  return write_text(path, to_json() + "\n", why);
}

std::string labels_to_yaml(const std::string& scene, double fps, int frames,
                           const std::vector<LabelSegment>& segments,
                           const std::vector<LabelSegment>& words) {
  std::ostringstream o;
  o << "# Labels of a simulated recording (mother sim). Frame ranges are inclusive frame indices\n"
       "# (= recording order; sequence numbers equal indices). segments: phonemes (espeak-ng\n"
       "# French mnemonics, '_' = rest) or postures; center = the labelled central frame.\n"
       "# words: the utterance's words (VCV stimuli) when the script is an utterance.\n";
  o << "scene: " << scene << "\nfps: " << fps << "\nframes: " << frames << "\nsegments:\n";
  auto emit = [&](const LabelSegment& s) {
    o << "  - {name: \"" << s.name << "\", first_frame: " << s.first_frame
      << ", last_frame: " << s.last_frame;
    if (s.center >= 0) o << ", center: " << s.center;
    o << "}\n";
  };
  if (segments.empty()) o.seekp(-1, std::ios_base::cur), o << " []\n";
  for (const auto& s : segments) emit(s);
  o << "words:" << (words.empty() ? " []" : "") << "\n";
  for (const auto& s : words) emit(s);
  return o.str();
}

}  // namespace mother::sim
