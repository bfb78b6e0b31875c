#include "sim/scene.hpp"

#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include "base/files.hpp"
#include "capture/frame.hpp"
#include "sim/speaker_params.hpp"
#include "sim/webcam_yaml.hpp"

namespace mother::sim {
namespace {

struct ArticField {
  const char* name;
  float Articulators::*field;
};
const ArticField kFields[] = {
    {"jaw_rotation_deg", &Articulators::jaw_rotation_deg},
    {"jaw_forward_mm", &Articulators::jaw_forward_mm},
    {"lip_protrusion_mm", &Articulators::lip_protrusion_mm},
    {"lip_spread", &Articulators::lip_spread},
    {"lip_closure", &Articulators::lip_closure},
    {"lower_lip_raise_mm", &Articulators::lower_lip_raise_mm},
    {"upper_lip_raise_mm", &Articulators::upper_lip_raise_mm},
    {"larynx_mm", &Articulators::larynx_mm},
    {"asymmetry", &Articulators::asymmetry},
    {"cheek_puff", &Articulators::cheek_puff},
    {"blink", &Articulators::blink},
};

// A scene-file error: the dotted key and what is wrong with it.
struct KeyError : std::runtime_error {
  KeyError(const std::string& key, const std::string& what)
      : std::runtime_error("key '" + key + "': " + what) {}
};

// Typed access to a YAML mapping that remembers key paths and rejects unknown keys.
class Map {
 public:
  Map(const YAML::Node& n, std::string path, std::set<std::string> allowed)
      : n_(n), path_(std::move(path)) {
    if (!n_.IsMap()) throw KeyError(path_.empty() ? "(top level)" : path_, "expected a mapping");
    for (auto it = n_.begin(); it != n_.end(); ++it) {
      const std::string k = it->first.as<std::string>();
      if (!allowed.count(k)) throw KeyError(key(k), "unknown key");
    }
  }
  std::string key(const std::string& k) const { return path_.empty() ? k : path_ + "." + k; }
  bool has(const std::string& k) const { return bool(n_[k]); }
  YAML::Node node(const std::string& k) const { return n_[k]; }
  template <typename T>
  void get(const std::string& k, T* out) const {
    if (!n_[k]) return;
    T v;
    try {
      v = n_[k].as<T>();
    } catch (const YAML::Exception&) {
      throw KeyError(key(k), "wrong type");
    }
    if constexpr (std::is_floating_point_v<T>)
      if (!std::isfinite(v)) throw KeyError(key(k), "expected a finite number");
    *out = v;
  }
  template <typename T, size_t N>
  void get_array(const std::string& k, std::array<T, N>* out) const {
    if (!n_[k]) return;
    const YAML::Node a = n_[k];
    if (!a.IsSequence() || a.size() != N)
      throw KeyError(key(k), "expected " + std::to_string(N) + " numbers");
    std::array<T, N> v;
    try {
      for (size_t i = 0; i < N; ++i) v[i] = a[i].as<T>();
    } catch (const YAML::Exception&) {
      throw KeyError(key(k), "expected numbers");
    }
    if constexpr (std::is_floating_point_v<T>)
      for (T x : v)
        if (!std::isfinite(x)) throw KeyError(key(k), "expected finite numbers");
    *out = v;
  }

 private:
  YAML::Node n_;
  std::string path_;
};

Articulators parse_articulators(const YAML::Node& n, const std::string& path, Articulators a = {}) {
  std::set<std::string> names;
  for (const ArticField& f : kFields) names.insert(f.name);
  Map m(n, path, names);
  for (const ArticField& f : kFields) m.get(f.name, &(a.*f.field));
  return a;
}

void parse_light(const Map& parent, const std::string& k, Light* l) {
  if (!parent.has(k)) return;
  Map m(parent.node(k), parent.key(k), {"direction", "color", "intensity"});
  m.get_array("direction", &l->direction);
  m.get_array("color", &l->color);
  m.get("intensity", &l->intensity);
}

void parse_rig(const Map& top, Rig* rig) {
  if (!top.has("rig")) return;
  Map m(top.node("rig"), "rig", {"size", "fps", "K", "dist", "mirror", "split"});
  if (m.has("size")) {
    std::array<int, 2> sz{};
    m.get_array("size", &sz);
    rig->camera = rig->camera.resized(sz[0], sz[1]);
  }
  m.get("fps", &rig->fps);
  if (m.has("K")) {
    const YAML::Node k = m.node("K");
    if (!k.IsSequence() || k.size() != 3) throw KeyError("rig.K", "expected a 3x3 matrix");
    try {
      rig->camera.fx = k[0][0].as<double>();
      rig->camera.cx = k[0][2].as<double>();
      rig->camera.fy = k[1][1].as<double>();
      rig->camera.cy = k[1][2].as<double>();
    } catch (const YAML::Exception&) {
      throw KeyError("rig.K", "expected a 3x3 matrix of numbers");
    }
    for (double v : {rig->camera.fx, rig->camera.cx, rig->camera.fy, rig->camera.cy})
      if (!std::isfinite(v)) throw KeyError("rig.K", "expected finite numbers");
  }
  if (m.has("dist")) {
    std::array<double, 5> d{};
    m.get_array("dist", &d);
    rig->camera.k1 = d[0], rig->camera.k2 = d[1], rig->camera.p1 = d[2], rig->camera.p2 = d[3],
    rig->camera.k3 = d[4];
  }
  if (m.has("mirror")) {
    Map mm(m.node("mirror"), "rig.mirror",
           {"angle_deg", "distance_mm", "width_mm", "height_mm", "inner_edge_u", "reflectance",
            "tint"});
    mm.get("angle_deg", &rig->mirror.angle_deg);
    mm.get("distance_mm", &rig->mirror.distance_mm);
    mm.get("width_mm", &rig->mirror.width_mm);
    mm.get("height_mm", &rig->mirror.height_mm);
    mm.get("inner_edge_u", &rig->mirror.inner_edge_u);
    mm.get("reflectance", &rig->mirror.reflectance);
    mm.get_array("tint", &rig->mirror.tint);
  }
  if (m.has("split")) {
    Map s(m.node("split"), "rig.split", {"direct", "mirror"});
    std::array<int, 4> r{};
    if (s.has("direct")) {
      s.get_array("direct", &r);
      rig->direct = {r[0], r[1], r[2], r[3]};
    }
    if (s.has("mirror")) {
      s.get_array("mirror", &r);
      rig->mirror_view = {r[0], r[1], r[2], r[3]};
    }
  }
}

void parse_script(const Map& top, Scene* s) {
  if (!top.has("motion")) throw KeyError("motion", "missing (utterance, phonemes or postures)");
  Map m(top.node("motion"), "motion", {"utterance", "tempo", "phonemes", "postures"});
  const int kinds = m.has("utterance") + m.has("phonemes") + m.has("postures");
  if (kinds != 1) throw KeyError("motion", "give exactly one of utterance, phonemes, postures");
  if (m.has("utterance")) {
    std::string text;
    double tempo = 1;
    m.get("utterance", &text);
    m.get("tempo", &tempo);
    std::string why;
    if (!(tempo > 0.2 && tempo < 5)) throw KeyError("motion.tempo", "not in 0.2..5");
    if (!parse_utterance(text, tempo, &s->segments, &why)) throw KeyError("motion.utterance", why);
    s->utterance = text;
  } else if (m.has("phonemes")) {
    const YAML::Node p = m.node("phonemes");
    if (!p.IsSequence()) throw KeyError("motion.phonemes", "expected a list of [phoneme, seconds]");
    double t = 0;
    for (size_t i = 0; i < p.size(); ++i) {
      const std::string k = "motion.phonemes[" + std::to_string(i) + "]";
      if (!p[i].IsSequence() || p[i].size() != 2) throw KeyError(k, "expected [phoneme, seconds]");
      PhoneSegment seg;
      double dur = 0;
      try {
        seg.phoneme = p[i][0].as<std::string>();
        dur = p[i][1].as<double>();
      } catch (const YAML::Exception&) {
        throw KeyError(k, "expected [phoneme, seconds]");
      }
      const auto& known = known_phonemes();
      if (std::find(known.begin(), known.end(), seg.phoneme) == known.end())
        throw KeyError(k, "unknown phoneme '" + seg.phoneme + "'");
      if (!(dur > 0.005 && dur < 10)) throw KeyError(k, "duration not in 0.005..10 s");
      seg.start_s = t;
      seg.end_s = t += dur;
      s->segments.push_back(seg);
    }
  } else {
    const YAML::Node p = m.node("postures");
    if (!p.IsSequence() || p.size() == 0) throw KeyError("motion.postures", "expected a list");
    for (size_t i = 0; i < p.size(); ++i) {
      const std::string k = "motion.postures[" + std::to_string(i) + "]";
      Map pm(
          p[i], k,
          {"name", "phoneme", "utterance", "at", "articulators", "frames", "center", "turn_deg"});
      Posture pos;
      pm.get("name", &pos.name);
      pm.get("phoneme", &pos.phoneme);
      pm.get("frames", &pos.frames);
      pm.get("center", &pos.center);
      pm.get("turn_deg", &pos.turn_deg);
      if (!(std::abs(pos.turn_deg) <= 90)) throw KeyError(pm.key("turn_deg"), "not in -90..90");
      if (pos.frames < 1 || pos.frames > 10000) throw KeyError(pm.key("frames"), "not in 1..10000");
      const auto& known = known_phonemes();
      if (pm.has("utterance")) {
        // The posture is the coarticulated articulators at the centre of segment `at`
        // (e.g. the [p] of "apa"): the paper's "central frame" of a VCV.
        std::string text, at;
        pm.get("utterance", &text);
        pm.get("at", &at);
        std::vector<PhoneSegment> segs;
        std::string why;
        if (!parse_utterance(text, 1.0, &segs, &why)) throw KeyError(pm.key("utterance"), why);
        int found = -1;
        for (size_t j = 0; j < segs.size(); ++j)
          if (segs[j].phoneme == at) found = int(j);
        if (found < 0 || at.empty())
          throw KeyError(pm.key("at"), "phoneme '" + at + "' not in the utterance");
        // The middle occurrence for VCV: the consonant is unique; for vowels take the first.
        for (size_t j = 0; j < segs.size(); ++j)
          if (segs[j].phoneme == at) {
            found = int(j);
            break;
          }
        Trajectory tr(segs);
        pos.articulators = tr.at(0.5 * (segs[found].start_s + segs[found].end_s));
        if (pos.phoneme.empty()) pos.phoneme = at;
        if (pos.name.empty()) pos.name = text;
      } else if (!pos.phoneme.empty()) {
        if (std::find(known.begin(), known.end(), pos.phoneme) == known.end())
          throw KeyError(pm.key("phoneme"), "unknown phoneme '" + pos.phoneme + "'");
        pos.articulators = phoneme_target(pos.phoneme);
      }
      if (pm.has("articulators"))
        pos.articulators =
            parse_articulators(pm.node("articulators"), pm.key("articulators"), pos.articulators);
      if (pos.name.empty())
        pos.name = pos.phoneme.empty() ? "posture" + std::to_string(i) : pos.phoneme;
      s->postures.push_back(pos);
    }
  }
}

void parse(const YAML::Node& root, const std::string& path, Scene* s) {
  Map top(root, "",
          {"name", "seed", "frames", "start_us", "rig", "speaker", "lights", "sensor", "head",
           "head_motion", "target", "motion", "camera", "room", "gloss", "paper", "occluder"});
  {
    // The camera preset first: explicit sensor keys below override its defaults.
    std::string key, what;
    if (!apply_camera_preset(root, &s->rig, &key, &what)) throw KeyError(key, what);
  }
  top.get("name", &s->name);
  top.get("seed", &s->seed);
  top.get("frames", &s->frames);
  top.get("start_us", &s->start_us);
  parse_rig(top, &s->rig);
  if (top.has("speaker")) {
    Map m(top.node("speaker"), "speaker",
          {"id", "beads_count", "seed", "bead_diameter_mm", "beads", "lip_makeup", "natural",
           "texture_size", "wrinkle_strength"});
    m.get("id", &s->speaker.id);
    m.get("beads_count", &s->speaker.beads_count);
    if (s->speaker.id < 0) throw KeyError("speaker.id", "must be >= 0");
    if (s->speaker.beads_count < kMinBeads || s->speaker.beads_count > kMaxBeads)
      throw KeyError("speaker.beads_count",
                     "not in " + std::to_string(kMinBeads) + ".." + std::to_string(kMaxBeads));
    m.get("seed", &s->speaker.seed);
    m.get("bead_diameter_mm", &s->speaker.bead_diameter_mm);
    m.get("beads", &s->speaker.beads);
    m.get("lip_makeup", &s->speaker.lip_makeup);
    bool natural = false;
    m.get("natural", &natural);
    if (natural) {
      if (s->speaker.beads && m.has("beads"))
        throw KeyError("speaker.natural", "a natural speaker wears no beads (speaker.beads: true)");
      if (s->speaker.lip_makeup && m.has("lip_makeup"))
        throw KeyError("speaker.natural", "a natural speaker wears no make-up (lip_makeup: true)");
      s->make_natural();
    }
    m.get("texture_size", &s->speaker.texture_size);
    m.get("wrinkle_strength", &s->speaker.wrinkle_strength);
  }
  if (top.has("lights")) {
    Map m(top.node("lights"), "lights", {"ambient", "shininess", "key", "fill", "ramp"});
    m.get("ambient", &s->rig.lights.ambient);
    m.get("shininess", &s->rig.lights.shininess);
    parse_light(m, "key", &s->rig.lights.key);
    parse_light(m, "fill", &s->rig.lights.fill);
    if (m.has("ramp")) {
      Map r(m.node("ramp"), "lights.ramp", {"key_intensity", "first_frame", "last_frame"});
      s->ramp.enabled = true;
      r.get("key_intensity", &s->ramp.key_intensity);
      r.get("first_frame", &s->ramp.first_frame);
      r.get("last_frame", &s->ramp.last_frame);
    }
  }
  if (top.has("sensor")) {
    Map m(top.node("sensor"), "sensor",
          {"noise_sigma", "format", "jpeg_quality", "blur_subframes", "shutter", "exposure",
           "supersample", "optics_blur_px"});
    m.get("noise_sigma", &s->rig.sensor.noise_sigma);
    m.get("jpeg_quality", &s->rig.sensor.jpeg_quality);
    m.get("blur_subframes", &s->rig.sensor.blur_subframes);
    m.get("shutter", &s->rig.sensor.shutter);
    m.get("exposure", &s->rig.sensor.exposure);
    m.get("supersample", &s->rig.sensor.supersample);
    m.get("optics_blur_px", &s->rig.sensor.optics_blur_px);
    if (m.has("format")) {
      std::string f;
      m.get("format", &f);
      s->rig.sensor.fourcc = capture::fourcc_from_string(f);
      if (s->rig.sensor.fourcc != capture::kFourccMJPG &&
          s->rig.sensor.fourcc != capture::kFourccYUYV)
        throw KeyError("sensor.format", "'" + f + "' is not MJPG or YUYV");
    }
  }
  if (top.has("head")) {
    Map m(top.node("head"), "head", {"position_mm", "yaw_deg", "pitch_deg", "roll_deg"});
    std::array<double, 3> p{s->head_position_mm.x(), s->head_position_mm.y(),
                            s->head_position_mm.z()};
    m.get_array("position_mm", &p);
    s->head_position_given = m.has("position_mm");
    s->head_position_mm = Eigen::Vector3d(p[0], p[1], p[2]);
    m.get("yaw_deg", &s->head_yaw_deg);
    m.get("pitch_deg", &s->head_pitch_deg);
    m.get("roll_deg", &s->head_roll_deg);
  }
  if (top.has("head_motion")) {
    Map m(top.node("head_motion"), "head_motion",
          {"scale", "rotation_deg", "translation_mm", "seed"});
    m.get("scale", &s->head_motion.scale);
    m.get_array("rotation_deg", &s->head_motion.rotation_deg);
    m.get_array("translation_mm", &s->head_motion.translation_mm);
    m.get("seed", &s->head_motion.seed);
  }
  if (top.has("target")) {
    const YAML::Node t = top.node("target");
    if (t.IsScalar()) {
      s->target = t.as<bool>();
    } else {
      Map m(t, "target", {"layout", "articulators", "enabled"});
      s->target = true;
      m.get("enabled", &s->target);
      m.get("layout", &s->target_layout);
      if (m.has("articulators"))
        s->target_articulators = parse_articulators(m.node("articulators"), "target.articulators");
    }
    if (s->target) {
      if (s->target_layout.empty()) {
        s->layout = TargetLayout::standard();
      } else {
        namespace fs = std::filesystem;
        fs::path lp(s->target_layout);
        if (lp.is_relative()) lp = fs::path(path).parent_path() / lp;
        s->target_layout = lp.lexically_normal().string();
        std::string why;
        if (!load_layout(s->target_layout, &s->layout, &why)) throw KeyError("target.layout", why);
      }
    }
  }
  {
    std::string key, what;
    if (!parse_camera_blocks(root, &s->rig, &s->occluder, &key, &what)) throw KeyError(key, what);
  }
  if (!s->rig.has_mirror()) s->remove_mirror();
  parse_script(top, s);
}

}  // namespace

bool load_scene(const std::string& path, Scene* out, std::string* why) {
  Scene s;
  s.path = path;
  try {
    YAML::Node root;
    const base::Status st = base::read_yaml_file(path, &root);  // a directory is refused here
    if (!st.ok()) {
      if (why) *why = st.message;
      return false;
    }
    parse(root, path, &s);
  } catch (const KeyError& e) {
    if (why) *why = path + ": " + e.what();
    return false;
  } catch (const YAML::Exception& e) {
    if (why) *why = path + ": " + e.what();
    return false;
  } catch (const std::exception& e) {  // a directory given for the file: ios_failure
    if (why) *why = path + ": cannot read (" + e.what() + ")";
    return false;
  }
  std::string sub;
  if (!s.check(&sub)) {
    if (why) *why = path + ": " + sub;
    return false;
  }
  *out = std::move(s);
  return true;
}

bool Scene::check(std::string* why) const {
  std::ostringstream e;
  std::string sub;
  if (!rig.check(&sub)) e << "rig: " << sub << "; ";
  if (!speaker.check(&sub)) e << "speaker: " << sub << "; ";
  if (frames < 0 || frames > 100000) e << "frames " << frames << " not in 0..100000; ";
  if (segments.empty() && postures.empty() && !target) e << "motion: empty script; ";
  if (!(head_position_mm.z() > 150 && head_position_mm.z() < 3000))
    e << "head.position_mm: z " << head_position_mm.z() << " not in 150..3000; ";
  if (!head_position_mm.allFinite() || !(head_position_mm.head<2>().cwiseAbs().maxCoeff() <= 3000))
    e << "head.position_mm: x, y must be finite and within ±3000 mm; ";
  for (double a : {head_yaw_deg, head_pitch_deg, head_roll_deg})
    if (!(std::abs(a) <= 90)) e << "head: yaw_deg, pitch_deg, roll_deg must be in -90..90; ";
  if (!(head_motion.scale >= 0 && head_motion.scale <= 10)) e << "head_motion.scale not in 0..10; ";
  for (int k = 0; k < 3; ++k) {
    if (!(std::abs(head_motion.rotation_deg[k]) <= 90))
      e << "head_motion.rotation_deg must be in -90..90; ";
    if (!(std::abs(head_motion.translation_mm[k]) <= 500))
      e << "head_motion.translation_mm must be in -500..500; ";
  }
  auto finite = [](const Articulators& a) {
    for (float v : a.values())
      if (!std::isfinite(v)) return false;
    return true;
  };
  if (!finite(target_articulators)) e << "target.articulators must be finite; ";
  for (const Posture& p : postures) {
    if (!finite(p.articulators))
      e << "motion.postures '" << p.name << "': articulators not finite; ";
    if (!(std::abs(p.turn_deg) <= 90)) e << "motion.postures '" << p.name << "': turn_deg; ";
  }
  if (occluder.enabled && !occluder.check(&sub)) e << sub << "; ";
  if (ramp.enabled && (ramp.first_frame < 0 || ramp.last_frame < ramp.first_frame ||
                       ramp.key_intensity < 0 || ramp.key_intensity > 4))
    e << "lights.ramp: needs 0 <= first_frame <= last_frame and key_intensity in 0..4; ";
  if (e.tellp() == 0) return true;
  if (why) *why = e.str().substr(0, e.str().size() - 2);
  return false;
}

void Scene::remove_mirror() {
  rig.mirror.enabled = false;
  rig.direct = {};
  rig.mirror_view = {};
  if (!head_position_given) head_position_mm.x() = 0;
}

int Scene::frame_count() const {
  if (frames > 0) return frames;
  if (!postures.empty()) {
    int n = 0;
    for (const Posture& p : postures) n += p.frames;
    return n;
  }
  if (!segments.empty()) return int(std::ceil(segments.back().end_s * rig.fps)) + 1;
  return 75;
}

std::vector<int> Scene::posture_starts() const {
  std::vector<int> s;
  int n = 0;
  for (const Posture& p : postures) s.push_back(n), n += p.frames;
  return s;
}

ScriptFrame Scene::script_at(double index) const {
  ScriptFrame f;
  if (!postures.empty()) {
    int i = int(std::floor(index)), k = 0;
    for (; k < int(postures.size()) && i >= postures[k].frames; ++k) i -= postures[k].frames;
    if (k >= int(postures.size())) k = int(postures.size()) - 1;  // hold the last one
    f.articulators = postures[k].articulators;
    f.posture = k;
    if (!postures[k].phoneme.empty()) f.phoneme = postures[k].phoneme;
  } else if (!segments.empty()) {
    // Trajectory construction is cheap next to a rendered frame.
    Trajectory tr(segments);
    const double t = frame_time_s(index);
    f.articulators = tr.at(t);
    const std::string ph = tr.phoneme_at(t);
    if (!ph.empty()) f.phoneme = ph;
  }
  if (target) f.articulators = target_articulators;
  // This speaker's habits (how far it moves for what it is asked); none for the base speaker.
  if (speaker.id != 0 && !target)
    f.articulators = apply_habits(SpeakerParams::draw(speaker.id), f.articulators);
  return f;
}

Lighting Scene::lights_at(int index) const {
  Lighting l = rig.lights;
  if (ramp.enabled && index >= ramp.first_frame) {
    const double s =
        ramp.last_frame > ramp.first_frame
            ? std::min(1.0, double(index - ramp.first_frame) / (ramp.last_frame - ramp.first_frame))
            : 1.0;
    l.key.intensity = float(l.key.intensity + s * (ramp.key_intensity - l.key.intensity));
  }
  return l;
}

Eigen::Matrix4d Scene::camera_from_head(double index) const {
  // Base orientation: the speaker looks at the camera (+x_head toward the camera centre, +z_head
  // as close to image-up, −y_camera, as possible).
  const Eigen::Vector3d fwd = (-head_position_mm).normalized();
  Eigen::Vector3d up = Eigen::Vector3d(0, -1, 0);
  up = (up - up.dot(fwd) * fwd).normalized();
  Eigen::Matrix3d base;
  base.col(0) = fwd;
  base.col(2) = up;
  base.col(1) = up.cross(fwd);
  // Smooth random motion: per degree of freedom a sum of three sines, |value| ≤ amplitude.
  double dof[6] = {head_roll_deg, head_pitch_deg, head_yaw_deg, 0, 0, 0};
  // A posture's head turn (Posture::turn_deg): one sine period over its frames, 0 at both ends
  // (the last frame included), so the head is continuous at the posture's boundaries.
  if (!postures.empty()) {
    int start = 0;
    for (const Posture& p : postures) {
      if (index < start + p.frames || &p == &postures.back()) {
        if (p.turn_deg != 0) {
          const double phase = std::clamp((index - start) / std::max(1, p.frames - 1), 0.0, 1.0);
          dof[2] += p.turn_deg * std::sin(2 * M_PI * phase);
        }
        break;
      }
      start += p.frames;
    }
  }
  if (head_motion.scale > 0) {
    uint64_t st = head_motion.seed ? head_motion.seed : seed * 7919 + 17;
    auto rnd = [&st] {
      uint64_t z = (st += 0x9E3779B97F4A7C15ull);
      z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
      z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
      return double((z ^ (z >> 31)) >> 11) / double(1ull << 53);
    };
    const double t = frame_time_s(index);
    for (int k = 0; k < 6; ++k) {
      const double amp = head_motion.scale *
                         (k < 3 ? head_motion.rotation_deg[k] : head_motion.translation_mm[k - 3]);
      const double w[3] = {4 / 7.0, 2 / 7.0, 1 / 7.0};
      double v = 0;
      for (int j = 0; j < 3; ++j) {
        const double f = 0.12 + 0.55 * rnd() * (j + 1) / 2.0;  // Hz: slow sways and faster nods
        const double ph = 2 * M_PI * rnd();
        v += w[j] * std::sin(2 * M_PI * f * t + ph);
      }
      dof[k] += amp * v;
    }
  }
  const double d2r = M_PI / 180;
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(dof[2] * d2r, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(dof[1] * d2r, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(dof[0] * d2r, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  // Rotations pivot about the top of the neck, behind and below the incisors (head frame).
  const Eigen::Vector3d pivot(-75, 0, -70);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = base * R;
  m.topRightCorner<3, 1>() =
      head_position_mm + base * (pivot - R * pivot) + Eigen::Vector3d(dof[3], dof[4], dof[5]);
  return m;
}

}  // namespace mother::sim
