#include "sim/webcam_yaml.hpp"

#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include "capture/frame.hpp"

namespace mother::sim {
namespace {

struct Bad : std::runtime_error {
  std::string key;
  Bad(std::string k, const std::string& what) : std::runtime_error(what), key(std::move(k)) {}
};

std::string str(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

// A mapping whose keys are checked, with typed, range-checked reads.
class Block {
 public:
  Block(const YAML::Node& n, std::string path, std::set<std::string> allowed)
      : n_(n), path_(std::move(path)) {
    if (!n_.IsMap()) throw Bad(path_, "expected a mapping");
    for (auto it = n_.begin(); it != n_.end(); ++it) {
      const std::string k = it->first.as<std::string>();
      if (!allowed.count(k)) throw Bad(path_ + "." + k, "unknown key");
    }
  }
  bool has(const char* k) const { return bool(n_[k]); }
  template <typename T>
  T as(const char* k) const {
    try {
      return n_[k].as<T>();
    } catch (const YAML::Exception&) {
      throw Bad(path_ + "." + k, "wrong type");
    }
  }
  template <typename T>
  void num(const char* k, double lo, double hi, T* out) const {
    if (!has(k)) return;
    const double v = as<double>(k);
    if (!(v >= lo && v <= hi))
      throw Bad(path_ + "." + k, str(v) + " not in " + str(lo) + ".." + str(hi));
    if (std::is_integral_v<T> && v != std::floor(v))
      throw Bad(path_ + "." + k, "expected a whole number");
    *out = T(v);
  }
  void flag(const char* k, bool* out) const {
    if (has(k)) *out = as<bool>(k);
  }
  template <typename T>
  void triple(const char* k, double lo, double hi, std::array<T, 3>* out) const {
    if (!has(k)) return;
    const YAML::Node a = n_[k];
    if (!a.IsSequence() || a.size() != 3) throw Bad(path_ + "." + k, "expected 3 numbers");
    for (int i = 0; i < 3; ++i) {
      double v = 0;
      try {
        v = a[i].as<double>();
      } catch (const YAML::Exception&) {
        throw Bad(path_ + "." + k, "expected 3 numbers");
      }
      if (!(v >= lo && v <= hi))
        throw Bad(path_ + "." + k, str(v) + " not in " + str(lo) + ".." + str(hi));
      (*out)[i] = T(v);
    }
  }

 private:
  YAML::Node n_;
  std::string path_;
};

std::string preset_of(const YAML::Node& root) {
  const YAML::Node c = root["camera"];
  if (!c) return "webcam";
  if (!c.IsMap()) throw Bad("camera", "expected a mapping");
  if (!c["preset"]) return "webcam";
  try {
    return c["preset"].as<std::string>();
  } catch (const YAML::Exception&) {
    throw Bad("camera.preset", "wrong type");
  }
}

void parse(const YAML::Node& root, Rig* rig, OccluderOptions* occ) {
  if (const YAML::Node c = root["camera"]) {
    Block b(c, "camera",
            {"preset",       "seed",        "light_scale",    "exposure_ms",   "gain",
             "ae_drift",     "ae_period_s", "flicker_hz",     "flicker_depth", "electrons_at_white",
             "read_noise_e", "prnu",        "dsnu_e",         "wb_gain",       "vignetting",
             "defocus_px",   "sharpen",     "motion_step_px", "max_subframes", "rolling_shutter_ms",
             "jpeg_quality", "format",      "mirror"});
    // The mirror is the rig's, not the sensor's: it stays with any preset (clean included).
    b.flag("mirror", &rig->mirror.enabled);
    WebcamOptions& o = rig->webcam;
    if (b.has("seed")) {
      const double v = b.as<double>("seed");
      if (!(v >= 1 && v <= 9.2e18)) throw Bad("camera.seed", str(v) + " not in 1..2^63");
      o.seed = b.as<uint64_t>("seed");
    }
    b.num("light_scale", 0.02, 4, &o.light_scale);
    b.num("exposure_ms", 0.1, 1000, &o.exposure_ms);
    b.num("gain", 1, 16, &o.gain);
    b.num("ae_drift", 0, 0.3, &o.ae_drift);
    b.num("ae_period_s", 1, 120, &o.ae_period_s);
    b.num("flicker_hz", 0, 60, &o.flicker_hz);
    if (!(o.flicker_hz == 0 || o.flicker_hz == 50 || o.flicker_hz == 60))
      throw Bad("camera.flicker_hz", str(o.flicker_hz) + " is not 0, 50 or 60");
    b.num("flicker_depth", 0, 1, &o.flicker_depth);
    b.num("electrons_at_white", 100, 100000, &o.electrons_at_white);
    b.num("read_noise_e", 0, 50, &o.read_noise_e);
    b.num("prnu", 0, 0.1, &o.prnu);
    b.num("dsnu_e", 0, 50, &o.dsnu_e);
    b.triple("wb_gain", 0.5, 2, &o.wb_gain);
    b.num("vignetting", 0, 0.8, &o.vignetting);
    b.num("defocus_px", 0, 4, &o.defocus_px);
    b.num("sharpen", 0, 2, &o.sharpen);
    b.num("motion_step_px", 0.2, 5, &o.motion_step_px);
    b.num("max_subframes", 1, 15, &o.max_subframes);
    b.num("rolling_shutter_ms", 0, 1000, &o.rolling_shutter_ms);
    if (b.has("jpeg_quality")) {
      b.num("jpeg_quality", 50, 95, &o.jpeg_quality);
      rig->sensor.jpeg_quality = o.jpeg_quality;
    }
    if (b.has("format")) {
      const std::string f = b.as<std::string>("format");
      const uint32_t cc = capture::fourcc_from_string(f);
      if (cc != capture::kFourccMJPG && cc != capture::kFourccYUYV)
        throw Bad("camera.format", "'" + f + "' is not MJPG or YUYV");
      rig->sensor.fourcc = cc;
      o.yuyv = cc == capture::kFourccYUYV;
    }
  }
  if (const YAML::Node r = root["room"]) {
    Block b(r, "room", {"enabled", "seed", "door", "shelf", "window", "window_light", "paint"});
    RoomOptions& o = rig->room;
    o.enabled = true;
    b.flag("enabled", &o.enabled);
    if (b.has("seed")) o.seed = b.as<uint64_t>("seed");
    b.flag("door", &o.door);
    b.flag("shelf", &o.shelf);
    b.flag("window", &o.window);
    b.num("window_light", 0, 3, &o.window_light);
    b.triple("paint", 0, 1, &o.paint);
  }
  if (const YAML::Node g = root["gloss"]) {
    Block b(g, "gloss", {"enabled", "skin_sheen", "wet_gloss", "wet_power"});
    GlossOptions& o = rig->gloss;
    o.enabled = true;
    b.flag("enabled", &o.enabled);
    b.num("skin_sheen", 0, 10, &o.skin_sheen);
    b.num("wet_gloss", 0, 3, &o.wet_gloss);
    b.num("wet_power", 1, 16, &o.wet_power);
  }
  if (const YAML::Node p = root["paper"]) {
    Block b(p, "paper", {"enabled", "texture", "gloss", "printer_blur_mm", "bend_mm"});
    PaperOptions& o = rig->paper;
    o.enabled = true;
    b.flag("enabled", &o.enabled);
    b.num("texture", 0, 0.2, &o.texture);
    b.num("gloss", 0, 1, &o.gloss);
    b.num("printer_blur_mm", 0, 0.5, &o.printer_blur_mm);
    b.num("bend_mm", 0, 3, &o.bend_mm);
  }
  if (const YAML::Node n = root["occluder"]) {
    Block b(n, "occluder", {"enabled", "first_frame", "frames", "distance_mm", "skin"});
    occ->enabled = true;
    b.flag("enabled", &occ->enabled);
    b.num("first_frame", 0, 1e6, &occ->first_frame);
    b.num("frames", 1, 10000, &occ->frames);
    b.num("distance_mm", 10, 200, &occ->distance_mm);
    b.triple("skin", 0, 1, &occ->skin);
  }
}

}  // namespace

bool apply_camera_preset(const YAML::Node& root, Rig* rig, std::string* key, std::string* what) {
  try {
    const std::string name = preset_of(root);
    WebcamOptions o;
    if (!WebcamOptions::preset_options(name, &o))
      throw Bad("camera.preset", "'" + name + "' is not clean, webcam, low_light or motion");
    rig->webcam = o;
    rig->room.enabled = rig->gloss.enabled = rig->paper.enabled = o.enabled;
    if (o.enabled) {
      rig->sensor.jpeg_quality = o.jpeg_quality;
      if (o.yuyv) rig->sensor.fourcc = capture::kFourccYUYV;
    }
    return true;
  } catch (const Bad& e) {
    *key = e.key;
    *what = e.what();
    return false;
  }
}

bool parse_camera_blocks(const YAML::Node& root, Rig* rig, OccluderOptions* occluder,
                         std::string* key, std::string* what) {
  try {
    parse(root, rig, occluder);
    return true;
  } catch (const Bad& e) {
    *key = e.key;
    *what = e.what();
    return false;
  }
}

}  // namespace mother::sim
