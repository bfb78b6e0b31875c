#include "calib/layout.hpp"

#include <yaml-cpp/yaml.h>

#include <Eigen/Dense>
#include <cmath>
#include <filesystem>
#include <set>

namespace mother::calib {

Eigen::Vector3d TagGeometry::center() const {
  return (corners_in_target[0] + corners_in_target[1] + corners_in_target[2] +
          corners_in_target[3]) /
         4;
}

Eigen::Vector3d TagGeometry::normal() const {
  // Corners 0→1 run along tag-image +x, 1→2 along −y. Seen from the front (the side the camera
  // must be on), image x right and y down give a normal into the print: x × y. Outward = −(x × y).
  Eigen::Vector3d x = corners_in_target[1] - corners_in_target[0];
  Eigen::Vector3d y = corners_in_target[1] - corners_in_target[2];
  return -x.cross(y).normalized();
}

const TagGeometry* TargetLayout::find(int id) const {
  for (const TagGeometry& t : tags)
    if (t.id == id) return &t;
  return nullptr;
}

std::vector<TagPlane> TargetLayout::planes(double tol_mm) const {
  std::vector<TagPlane> out;
  std::vector<bool> used(tags.size(), false);
  for (size_t i = 0; i < tags.size(); ++i) {
    if (used[i]) continue;
    const Eigen::Vector3d n = tags[i].normal(), o = tags[i].center();
    TagPlane p;
    for (size_t j = i; j < tags.size(); ++j) {
      if (used[j] || tags[j].normal().dot(n) < 0.9999) continue;
      bool on = true;
      for (const auto& c : tags[j].corners_in_target) on = on && std::abs(n.dot(c - o)) < tol_mm;
      if (!on) continue;
      used[j] = true;
      p.ids.push_back(tags[j].id);
    }
    // Plane axes: x along the first tag's image +x, z outward, y = z × x.
    Eigen::Vector3d x = (tags[i].corners_in_target[1] - tags[i].corners_in_target[0]).normalized();
    Eigen::Vector3d z = n;
    x = (x - z * z.dot(x)).normalized();
    Eigen::Vector3d y = z.cross(x);
    p.target_from_plane.block<3, 1>(0, 0) = x;
    p.target_from_plane.block<3, 1>(0, 1) = y;
    p.target_from_plane.block<3, 1>(0, 2) = z;
    p.target_from_plane.block<3, 1>(0, 3) = o;
    out.push_back(p);
  }
  return out;
}

bool TargetLayout::check(std::string* why) const {
  auto bad = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (family != "tag36h11") return bad("family '" + family + "' is not supported (tag36h11 only)");
  if (tags.empty()) return bad("the layout has no tags");
  if (!(std::isfinite(tag_size_mm) && tag_size_mm >= 0 && tag_size_mm <= kMaxTagMm))
    return bad("'tag_size_mm' must be a positive number of mm up to " +
               std::to_string(int(kMaxTagMm)));
  std::set<int> ids;
  for (const TagGeometry& t : tags) {
    const std::string tag = "tag " + std::to_string(t.id);
    if (t.id < 0 || t.id >= 587)
      return bad("tag id " + std::to_string(t.id) + " is not a tag36h11 id");
    if (!ids.insert(t.id).second) return bad("tag id " + std::to_string(t.id) + " appears twice");
    if (!(std::isfinite(t.size_mm) && t.size_mm > 0 && t.size_mm <= kMaxTagMm))
      return bad(tag + ": 'size_mm' must be a positive number of mm up to " +
                 std::to_string(int(kMaxTagMm)));
    for (const Eigen::Vector3d& c : t.corners_in_target)
      if (!c.allFinite()) return bad(tag + ": 'corners' must be finite numbers");
    // Written so that a NaN fails too.
    for (int k = 0; k < 4; ++k) {
      double e = (t.corners_in_target[(k + 1) % 4] - t.corners_in_target[k]).norm();
      if (!(std::abs(e - t.size_mm) <= 0.01 * t.size_mm + 1e-3))
        return bad(tag + ": edge " + std::to_string(k) + " is " + std::to_string(e) +
                   " mm, not the tag size " + std::to_string(t.size_mm));
    }
    double diag = (t.corners_in_target[2] - t.corners_in_target[0]).norm();
    if (!(std::abs(diag - t.size_mm * std::sqrt(2.0)) <= 0.02 * t.size_mm))
      return bad(tag + ": corners do not form a square");
  }
  if (!target_from_head.allFinite()) return bad("'target_from_head' must be finite numbers");
  Eigen::Matrix3d R = target_from_head.topLeftCorner<3, 3>();
  if (!((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() <= 1e-6) ||
      !(R.determinant() > 0) ||
      !((target_from_head.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() <= 1e-12))
    return bad("'target_from_head' is not a rigid transform (rotation, translation, 0 0 0 1)");
  return true;
}

namespace {

// A finite number at `key` (NaN, ±inf or a non-number are refused, naming the key).
double number(const YAML::Node& n, const std::string& key) {
  double v = 0;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    throw std::runtime_error("'" + key + "' must be a number");
  }
  if (!std::isfinite(v)) throw std::runtime_error("'" + key + "' must be a finite number");
  return v;
}

int integer(const YAML::Node& n, const std::string& key) {
  try {
    return n.as<int>();
  } catch (const YAML::Exception&) {
    throw std::runtime_error("'" + key + "' must be an integer");
  }
}

Eigen::Vector3d vec3(const YAML::Node& n, const std::string& what) {
  if (!n || !n.IsSequence() || n.size() != 3)
    throw std::runtime_error("'" + what + "' must be [x, y, z]");
  return {number(n[0], what), number(n[1], what), number(n[2], what)};
}

Eigen::Matrix4d mat4(const YAML::Node& n, const std::string& what) {
  Eigen::Matrix4d m;
  if (n.IsSequence() && n.size() == 16) {
    for (int i = 0; i < 16; ++i) m(i / 4, i % 4) = number(n[i], what);
  } else if (n.IsSequence() && n.size() == 4) {
    for (int r = 0; r < 4; ++r) {
      if (!n[r].IsSequence() || n[r].size() != 4)
        throw std::runtime_error("'" + what + "' must be 4 rows of 4");
      for (int c = 0; c < 4; ++c) m(r, c) = number(n[r][c], what);
    }
  } else if (n.IsMap() && n["rotation"] && n["translation"]) {
    m.setIdentity();
    const YAML::Node rot = n["rotation"];
    if (!rot.IsSequence() || rot.size() != 3)
      throw std::runtime_error("'" + what + ".rotation' must be 3 rows of 3");
    for (int r = 0; r < 3; ++r) {
      if (!rot[r].IsSequence() || rot[r].size() != 3)
        throw std::runtime_error("'" + what + ".rotation' must be 3 rows of 3");
      for (int c = 0; c < 3; ++c) m(r, c) = number(rot[r][c], what + ".rotation");
    }
    m.block<3, 1>(0, 3) = vec3(n["translation"], what + ".translation");
  } else {
    throw std::runtime_error("'" + what + "' must be a 4x4 matrix (4 rows or 16 numbers)");
  }
  return m;
}

}  // namespace

base::Status TargetLayout::load(const std::string& path, TargetLayout* layout) {
  TargetLayout L;
  L.source = path;
  try {
    if (std::error_code ec; std::filesystem::is_directory(path, ec))  // yaml-cpp leaks on one
      return base::Status::Error(base::Status::kBadInput, path + ": is a directory");
    YAML::Node root = YAML::LoadFile(path);
    if (root["target"] && root["target"].IsMap() && !root["tags"]) root = root["target"];
    if (root["family"]) L.family = root["family"].as<std::string>();
    for (const char* key : {"tag_size_mm", "tag_size"})
      if (root[key]) {
        L.tag_size_mm = number(root[key], key);
        if (!(L.tag_size_mm > 0 && L.tag_size_mm <= kMaxTagMm))
          throw std::runtime_error(std::string("'") + key + "' must be a positive number of mm");
      }
    if (root["target_from_head"])
      L.target_from_head = mat4(root["target_from_head"], "target_from_head");
    const YAML::Node tags = root["tags"];
    if (!tags || !tags.IsSequence())
      return base::Status::Error(base::Status::kBadInput,
                                 path + ": no 'tags' list (not a target layout?)");
    for (size_t i = 0; i < tags.size(); ++i) {
      const YAML::Node t = tags[i];
      const std::string what = "tags[" + std::to_string(i) + "]";
      TagGeometry g;
      if (!t["id"]) throw std::runtime_error(what + " has no id");
      g.id = integer(t["id"], what + ".id");
      g.size_mm = L.tag_size_mm;
      if (t["size_mm"]) {
        g.size_mm = number(t["size_mm"], what + ".size_mm");
        if (!(g.size_mm > 0 && g.size_mm <= kMaxTagMm))
          throw std::runtime_error("'" + what + ".size_mm' must be a positive number of mm");
      }
      if (t["corners"]) {
        const YAML::Node c = t["corners"];
        if (!c.IsSequence() || c.size() != 4) throw std::runtime_error(what + ".corners: 4 points");
        for (int k = 0; k < 4; ++k) g.corners_in_target[k] = vec3(c[k], what + ".corners");
        if (!(g.size_mm > 0)) g.size_mm = (g.corners_in_target[1] - g.corners_in_target[0]).norm();
      } else if (t["center"] && t["x_axis"] && t["y_axis"]) {
        if (!(g.size_mm > 0)) throw std::runtime_error(what + ": no size_mm and no tag_size_mm");
        Eigen::Vector3d c = vec3(t["center"], what + ".center");
        Eigen::Vector3d x = vec3(t["x_axis"], what + ".x_axis").normalized();
        Eigen::Vector3d y = vec3(t["y_axis"], what + ".y_axis").normalized();
        const double h = g.size_mm / 2;
        const double sx[4] = {-1, 1, 1, -1}, sy[4] = {1, 1, -1, -1};  // apriltag p[k]
        for (int k = 0; k < 4; ++k) g.corners_in_target[k] = c + h * (sx[k] * x + sy[k] * y);
      } else {
        throw std::runtime_error(what + " needs 'corners' or 'center' + 'x_axis' + 'y_axis'");
      }
      L.tags.push_back(g);
    }
  } catch (const YAML::BadFile&) {
    return base::Status::Error(base::Status::kBadInput, path + ": cannot read the layout file");
  } catch (const std::exception& e) {
    return base::Status::Error(base::Status::kBadInput, path + ": " + e.what());
  }
  std::string why;
  if (!L.check(&why)) return base::Status::Error(base::Status::kBadInput, path + ": " + why);
  *layout = std::move(L);
  return base::Status::Ok();
}

TargetLayout TargetLayout::grid(int rows, int cols, double tag_mm, double gap_mm, int first_id) {
  TargetLayout L;
  L.tag_size_mm = tag_mm;
  L.source = "grid";
  const double pitch = tag_mm + gap_mm, h = tag_mm / 2;
  const double sx[4] = {-1, 1, 1, -1}, sy[4] = {1, 1, -1, -1};
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      TagGeometry g;
      g.id = first_id + r * cols + c;
      g.size_mm = tag_mm;
      // Target axes = print axes: x right, y down, z into the paper (a camera looks along +z).
      const Eigen::Vector3d ctr(c * pitch + h, r * pitch + h, 0);
      for (int k = 0; k < 4; ++k)
        g.corners_in_target[k] = ctr + Eigen::Vector3d(sx[k] * h, sy[k] * h, 0);
      L.tags.push_back(g);
    }
  return L;
}

}  // namespace mother::calib
