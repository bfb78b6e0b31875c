#include "model/points.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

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
  if (!j.is_array() || j.size() != 4) return false;
  for (int r = 0; r < 4; ++r) {
    if (!j[r].is_array() || j[r].size() != 4) return false;
    for (int c = 0; c < 4; ++c) (*m)(r, c) = j[r][c].get<double>();
  }
  return true;
}

bool json_points(const json& j, PointSet* ps) {
  if (!j.is_array() || j.size() != kPoints) return false;
  for (int i = 0; i < kPoints; ++i) {
    if (j[i].is_null()) continue;
    if (!j[i].is_array() || j[i].size() != 3) return false;
    ps->set(i, {j[i][0].get<double>(), j[i][1].get<double>(), j[i][2].get<double>()});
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
    if (!j.contains("frames") || !j["frames"].is_array())
      return bad(path + ": no 'frames' array (not a points file?)");
    if (j.contains("point_names") &&
        j["point_names"].get<std::vector<std::string>>() != point_names())
      return bad(path + ": point_names differ from B01..B32 L01..L30 UT LT");
    if (j.contains("rigid")) pf.rigid = j["rigid"].get<std::vector<bool>>();
    if (pf.rigid.size() != kPoints) return bad(path + ": 'rigid' must have 64 entries");
    for (const json& fr : j["frames"]) {
      MeasuredFrame f;
      f.index = fr.at("index").get<int>();
      if (fr.contains("label") && fr["label"].is_string()) f.label = fr["label"];
      if (!json_points(fr.at("points_in_head"), &f.points))
        return bad(path + ": frame " + std::to_string(f.index) + ": points_in_head must be 64 x 3");
      if (fr.contains("camera_from_head") && !fr["camera_from_head"].is_null()) {
        Eigen::Matrix4d m;
        if (!json_mat(fr["camera_from_head"], &m))
          return bad(path + ": frame " + std::to_string(f.index) + ": bad camera_from_head");
        f.camera_from_head = m;
      }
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
  std::vector<std::pair<int, int>> ranges;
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
    ranges.push_back({s.first_frame, s.last_frame});
  }
  std::sort(ranges.begin(), ranges.end());
  for (size_t i = 1; i < ranges.size(); ++i)
    if (ranges[i].first <= ranges[i - 1].second) return fail("segments overlap");
  return true;
}

Status load_labels(const std::string& path, Labels* out, bool unique_names) {
  Labels l;
  try {
    YAML::Node root = YAML::LoadFile(path);
    if (root["scene"]) l.scene = root["scene"].as<std::string>();
    if (root["fps"]) l.fps = root["fps"].as<double>();
    if (root["frames"]) l.frames = root["frames"].as<int>();
    const YAML::Node segs = root["segments"];
    if (!segs || !segs.IsSequence()) return bad(path + ": no 'segments' list (not a labels file?)");
    for (const YAML::Node& n : segs) {
      Segment s;
      s.name = n["name"].as<std::string>();
      s.first_frame = n["first_frame"].as<int>();
      s.last_frame = n["last_frame"].as<int>();
      if (n["center"]) s.center = n["center"].as<int>();
      l.segments.push_back(s);
    }
  } catch (const YAML::BadFile&) {
    return Status::Errno(ENOENT, path + ": cannot open");
  } catch (const std::exception& e) {
    return bad(path + ": " + e.what());
  }
  std::string why;
  if (!l.check(&why, unique_names)) return bad(path + ": inconsistent labels: " + why);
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
