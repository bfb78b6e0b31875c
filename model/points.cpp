#include "model/points.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <tuple>

#include "base/files.hpp"
#include "model/points_json.hpp"

namespace mother::model {
namespace {

using json = nlohmann::json;
using base::Status;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Status bad(const std::string& m) { return Status::Error(Status::kBadInput, m); }

json mat_json(const Eigen::Matrix4d& m) {
  json a = json::array();
  for (int r = 0; r < 4; ++r) a.push_back({m(r, 0), m(r, 1), m(r, 2), m(r, 3)});
  return a;
}

}  // namespace

bool json_mat(const json& j, Eigen::Matrix4d* m) {
  try {
    *m = j_mat4(j, "m");
  } catch (const std::exception&) {
    return false;
  }
  return true;
}

bool json_points(const json& j, PointSet* ps) {
  try {
    PointSet p;
    j_points3(j, "points", kPoints, true, [&](int i, const Eigen::Vector3d& x) { p.set(i, x); });
    *ps = p;
  } catch (const std::exception&) {
    return false;
  }
  return true;
}

const std::vector<std::string>& point_names() {
  static const std::vector<std::string> n = [] {
    std::vector<std::string> v;
    char buf[8];
    for (int i = 1; i <= kBeads; ++i) std::snprintf(buf, sizeof buf, "B%02d", i), v.push_back(buf);
    for (int i = 1; i <= kLipPoints; ++i)
      std::snprintf(buf, sizeof buf, "L%02d", i), v.push_back(buf);
    v.push_back("UT");
    v.push_back("LT");
    return v;
  }();
  return n;
}

int point_index(const std::string& name) {
  const auto& n = point_names();
  for (int i = 0; i < kPoints; ++i)
    if (n[i] == name) return i;
  return -1;
}

PointGroup point_group(int i) {
  return i < kFirstLip ? PointGroup::kBead : i < kUT ? PointGroup::kLip : PointGroup::kIncisor;
}

int PointSet::count_valid() const {
  int c = 0;
  for (bool v : valid) c += v;
  return c;
}

int PointSet::count_valid(PointGroup g) const {
  int c = 0;
  for (int i = 0; i < kPoints; ++i) c += valid[i] && point_group(i) == g;
  return c;
}

Eigen::VectorXd PointSet::flat() const {
  Eigen::VectorXd v(kDims);
  for (int i = 0; i < kPoints; ++i)
    v.segment<3>(3 * i) = valid[i] ? x[i] : Eigen::Vector3d::Constant(kNaN);
  return v;
}

PointSet PointSet::from_flat(const Eigen::VectorXd& v) {
  PointSet p;
  for (int i = 0; i < kPoints; ++i) {
    Eigen::Vector3d q = v.segment<3>(3 * i);
    if (q.allFinite()) p.set(i, q);
  }
  return p;
}

Status save_points(const std::string& path, const PointsFile& pf) {
  json j;
  j["format"] = "mother-points-1";
  j["units"] = "mm, head (occlusal) frame: origin upper incisors, +x forward, +y left, +z up";
  j["point_names"] = point_names();
  j["rigid"] = pf.rigid;
  json frames = json::array();
  for (const MeasuredFrame& f : pf.frames) {
    json fr;
    fr["index"] = f.index;
    fr["label"] = f.label.empty() ? json(nullptr) : json(f.label);
    json pts = json::array();
    for (int i = 0; i < kPoints; ++i) {
      const Eigen::Vector3d& p = f.points.x[i];
      pts.push_back(f.points.valid[i] ? json::array({p.x(), p.y(), p.z()}) : json(nullptr));
    }
    fr["points_in_head"] = pts;
    fr["camera_from_head"] = f.camera_from_head ? mat_json(*f.camera_from_head) : json(nullptr);
    frames.push_back(fr);
  }
  j["frames"] = frames;
  std::ofstream o(path);
  o << j.dump(1) << "\n";
  o.close();
  if (!o) return Status::Errno(EIO, path + ": cannot write");
  return Status::Ok();
}

namespace {
std::string beside(const std::string& model_path, const std::string& suffix) {
  std::string stem = model_path;
  const size_t slash = stem.find_last_of('/');
  const size_t dot = stem.find_last_of('.');
  if (dot != std::string::npos && (slash == std::string::npos || dot > slash)) stem.resize(dot);
  return stem + suffix;
}
}  // namespace

std::string points_path_of(const std::string& model_path) {
  return beside(model_path, ".points.json");
}
std::string beads_path_of(const std::string& model_path) {
  return beside(model_path, ".beads.json");
}

Status load_points(const std::string& path, PointsFile* out) {
  json j;
  Status s = read_json(path, &j);
  if (!s.ok()) return s;
  PointsFile pf;
  try {
    if (!j.is_object() || !j.contains("frames"))
      return bad(path + ": 'frames' is missing (not a points file?)");
    const json& frames = j_array(j["frames"], "frames", -1);
    if (j.contains("point_names")) {
      const json& n = j_array(j["point_names"], "point_names", kPoints);
      for (int i = 0; i < kPoints; ++i)
        if (!n[size_t(i)].is_string() || n[size_t(i)].get<std::string>() != point_names()[i])
          return bad(path + ": 'point_names' differ from B01..B32 L01..L30 UT LT (entry " +
                     std::to_string(i) + ")");
    }
    if (j.contains("rigid")) pf.rigid = j_bools(j["rigid"], "rigid", kPoints);
    if (pf.rigid.size() != kPoints) return bad(path + ": 'rigid' must have 64 entries");
    std::set<int> seen;
    for (size_t k = 0; k < frames.size(); ++k) {
      const json& fr = frames[k];
      const std::string at = "frames[" + std::to_string(k) + "]";
      MeasuredFrame f;
      f.index = j_int(j_at(fr, "index", at + ".index"), at + ".index", 0,
                      std::numeric_limits<int>::max());
      if (!seen.insert(f.index).second)
        return bad(path + ": '" + at + ".index' " + std::to_string(f.index) + " is repeated");
      if (fr.contains("label") && !fr["label"].is_null()) {
        if (!fr["label"].is_string()) return bad(path + ": '" + at + ".label' must be a string");
        f.label = fr["label"];
      }
      j_points3(j_at(fr, "points_in_head", at + ".points_in_head"), at + ".points_in_head", kPoints,
                true, [&](int i, const Eigen::Vector3d& x) { f.points.set(i, x); });
      if (fr.contains("camera_from_head") && !fr["camera_from_head"].is_null())
        f.camera_from_head = j_mat4(fr["camera_from_head"], at + ".camera_from_head");
      pf.frames.push_back(std::move(f));
    }
  } catch (const std::exception& e) {
    return bad(path + ": " + e.what());
  }
  *out = std::move(pf);
  return Status::Ok();
}

bool Labels::check(std::string* why, bool unique_names) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  std::set<std::string> names;
  std::vector<std::tuple<int, int, std::string>> ranges;
  for (const Segment& s : segments) {
    if (s.name.empty()) return fail("a segment has no name");
    if (s.first_frame < 0 || s.last_frame < s.first_frame)
      return fail("segment '" + s.name + "': bad frame range");
    if (frames > 0 && s.last_frame >= frames)
      return fail("segment '" + s.name + "': ends after the last frame");
    if (s.center >= 0 && (s.center < s.first_frame || s.center > s.last_frame))
      return fail("segment '" + s.name + "': center outside its range");
    if (unique_names && !names.insert(s.name).second)
      return fail("posture '" + s.name + "' labelled twice");
    ranges.emplace_back(s.first_frame, s.last_frame, s.name);
  }
  std::sort(ranges.begin(), ranges.end());
  for (size_t i = 1; i < ranges.size(); ++i)
    if (std::get<0>(ranges[i]) <= std::get<1>(ranges[i - 1]))
      return fail("segments overlap ('" + std::get<2>(ranges[i - 1]) + "' ends at frame " +
                  std::to_string(std::get<1>(ranges[i - 1])) + ", '" + std::get<2>(ranges[i]) +
                  "' starts at " + std::to_string(std::get<0>(ranges[i])) + ")");
  return true;
}

namespace {

// Labels YAML values: each throws JsonKeyError naming the key (caught by load_labels).
int yaml_int(const YAML::Node& n, const std::string& key, int lo, int hi) {
  if (!n) throw JsonKeyError("'" + key + "' is missing");
  int v = 0;
  if (!n.IsScalar() || !YAML::convert<int>::decode(n, v))
    throw JsonKeyError("'" + key + "' must be an integer");
  if (v < lo || v > hi)
    throw JsonKeyError("'" + key + "' must be in [" + std::to_string(lo) + ", " +
                       std::to_string(hi) + "], is " + std::to_string(v));
  return v;
}

// A posture or phoneme name: espeak-ng French mnemonics (speech/frontend.hpp's table) and '_'.
bool is_posture_name(const std::string& s) {
  static const std::string kLetters = "aAEeiWYyOou@jwHpbmtdnkgNfvszSZrRxhl_~^-";
  if (s.empty() || s.size() > 64) return false;
  for (char c : s)
    if (kLetters.find(c) == std::string::npos) return false;
  return true;
}

}  // namespace

Status load_labels(const std::string& path, Labels* out, bool unique_names) {
  Labels l;
  YAML::Node root;
  if (Status s = base::read_yaml_file(path, &root); !s.ok()) return s;
  try {
    if (!root.IsMap()) return bad(path + ": 'segments' is missing (not a labels file?)");
    if (root["scene"]) {
      if (!root["scene"].IsScalar()) return bad(path + ": 'scene' must be a string");
      l.scene = root["scene"].as<std::string>();
    }
    if (root["fps"]) {
      double fps = 0;
      if (!root["fps"].IsScalar() || !YAML::convert<double>::decode(root["fps"], fps))
        return bad(path + ": 'fps' must be a number");
      if (!(std::isfinite(fps) && fps > 0 && fps <= 10000))
        return bad(path + ": 'fps' must be a finite number in (0, 10000]");
      l.fps = fps;
    }
    constexpr int kMaxFrame = 100000000;
    if (root["frames"]) l.frames = yaml_int(root["frames"], "frames", 0, kMaxFrame);
    const YAML::Node segs = root["segments"];
    if (!segs || !segs.IsSequence())
      return bad(path + ": 'segments' must be a list (not a labels file?)");
    for (size_t i = 0; i < segs.size(); ++i) {
      const YAML::Node n = segs[i];
      const std::string at = "segments[" + std::to_string(i) + "]";
      if (!n.IsMap()) return bad(path + ": '" + at + "' must be a map {name, first_frame, ...}");
      Segment s;
      if (!n["name"] || !n["name"].IsScalar())
        return bad(path + ": '" + at + ".name' must be a string");
      s.name = n["name"].as<std::string>();
      if (!is_posture_name(s.name))
        return bad(path + ": '" + at + ".name' \"" + s.name +
                   "\" is not a posture name (espeak-ng French mnemonics or '_')");
      s.first_frame = yaml_int(n["first_frame"], at + ".first_frame", 0, kMaxFrame);
      s.last_frame = yaml_int(n["last_frame"], at + ".last_frame", 0, kMaxFrame);
      if (s.last_frame < s.first_frame)
        return bad(path + ": '" + at + ".last_frame' " + std::to_string(s.last_frame) +
                   " is before 'first_frame' " + std::to_string(s.first_frame));
      if (l.frames > 0 && s.last_frame >= l.frames)
        return bad(path + ": '" + at + ".last_frame' " + std::to_string(s.last_frame) +
                   " is past the last frame ('frames' " + std::to_string(l.frames) + ")");
      if (n["center"]) {
        s.center = yaml_int(n["center"], at + ".center", 0, kMaxFrame);
        if (s.center < s.first_frame || s.center > s.last_frame)
          return bad(path + ": '" + at + ".center' " + std::to_string(s.center) +
                     " is outside [first_frame, last_frame]");
      }
      l.segments.push_back(s);
    }
  } catch (const std::exception& e) {
    return bad(path + ": " + e.what());
  }
  std::string why;
  if (!l.check(&why, unique_names)) return bad(path + ": 'segments': inconsistent labels: " + why);
  *out = std::move(l);
  return Status::Ok();
}

Status save_labels(const std::string& path, const Labels& l) {
  std::ostringstream o;
  o << "# Labels of a corpus recording (mother). Frame ranges are inclusive frame indices;\n"
       "# center = the labelled central frame of the posture.\n";
  o << "scene: " << (l.scene.empty() ? "corpus" : l.scene) << "\nfps: " << l.fps
    << "\nframes: " << l.frames << "\nsegments:" << (l.segments.empty() ? " []" : "") << "\n";
  for (const Segment& s : l.segments) {
    o << "  - {name: \"" << s.name << "\", first_frame: " << s.first_frame
      << ", last_frame: " << s.last_frame;
    if (s.center >= 0) o << ", center: " << s.center;
    o << "}\n";
  }
  o << "words: []\n";
  std::ofstream f(path);
  f << o.str();
  f.close();
  if (!f) return Status::Errno(EIO, path + ": cannot write");
  return Status::Ok();
}

double rms_distance(const std::vector<PointSet>& a, const std::vector<PointSet>& b,
                    std::optional<PointGroup> group, int* count) {
  double sum = 0;
  int n = 0;
  for (size_t f = 0; f < a.size() && f < b.size(); ++f)
    for (int i = 0; i < kPoints; ++i) {
      if (!a[f].valid[i] || !b[f].valid[i]) continue;
      if (group && point_group(i) != *group) continue;
      sum += (a[f].x[i] - b[f].x[i]).squaredNorm();
      ++n;
    }
  if (count) *count = n;
  return n ? std::sqrt(sum / n) : 0;
}

int count_misnamed(const PointSet& m, const PointSet& t, double gate_mm) {
  int n = 0;
  for (int b = 0; b < kBeads; ++b)
    n += m.valid[b] && t.valid[b] && (m.x[b] - t.x[b]).norm() > gate_mm;
  return n;
}

}  // namespace mother::model
