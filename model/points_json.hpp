// model/points_json.hpp — internal to model/: the JSON readers points.json, the bead reference
// and the evaluation's truth loader share. Errors name the file; the checked readers below name
// the key too.
//
// Contract of the checked readers (j_*): each reads one value at `key` (a dotted path used only
// for the message, e.g. "rig.K") and throws JsonKeyError("'rig.K' must be ...") when the value
// is missing, of the wrong type, not finite, out of range or of the wrong size; the loader
// catches it and returns kBadInput "FILE: 'key' must be ...". No index is read unchecked.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "base/files.hpp"
#include "model/points.hpp"

namespace mother::model {

inline base::Status read_json(const std::string& path, nlohmann::json* j) {
  return base::read_json_file(path, j);
}
bool json_mat(const nlohmann::json& j, Eigen::Matrix4d* m);  // 4×4 row-major, finite
bool json_points(const nlohmann::json& j, PointSet* ps);     // 64 × ([x,y,z] | null), finite

// A damaged value: what() is one line naming the key.
struct JsonKeyError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The member `key` of object `j` (`name` is its dotted path, for messages).
inline const nlohmann::json& j_at(const nlohmann::json& j, const char* key,
                                  const std::string& name) {
  if (!j.is_object()) throw JsonKeyError("'" + name + "' is missing (its parent is not an object)");
  const auto it = j.find(key);
  if (it == j.end()) throw JsonKeyError("'" + name + "' is missing");
  return *it;
}
// An array of exactly `n` entries (n < 0: any size).
inline const nlohmann::json& j_array(const nlohmann::json& j, const std::string& name, int n) {
  if (!j.is_array()) throw JsonKeyError("'" + name + "' must be an array");
  if (n >= 0 && j.size() != size_t(n))
    throw JsonKeyError("'" + name + "' must have " + std::to_string(n) + " entries, has " +
                       std::to_string(j.size()));
  return j;
}
// A finite number.
inline double j_number(const nlohmann::json& j, const std::string& name) {
  if (!j.is_number()) throw JsonKeyError("'" + name + "' must be a number");
  const double v = j.get<double>();
  if (!std::isfinite(v)) throw JsonKeyError("'" + name + "' must be a finite number");
  return v;
}
// An integer in [lo, hi].
inline int j_int(const nlohmann::json& j, const std::string& name, long lo, long hi) {
  if (!j.is_number_integer()) throw JsonKeyError("'" + name + "' must be an integer");
  const long long v = j.get<long long>();
  if (v < lo || v > hi)
    throw JsonKeyError("'" + name + "' must be in [" + std::to_string(lo) + ", " +
                       std::to_string(hi) + "], is " + std::to_string(v));
  return int(v);
}
// `n` finite numbers into out[0..n).
inline void j_numbers(const nlohmann::json& j, const std::string& name, int n, double* out) {
  j_array(j, name, n);
  for (int i = 0; i < n; ++i) out[i] = j_number(j[size_t(i)], name + "[" + std::to_string(i) + "]");
}
// `n` booleans.
inline std::vector<bool> j_bools(const nlohmann::json& j, const std::string& name, int n) {
  j_array(j, name, n);
  std::vector<bool> v;
  for (size_t i = 0; i < j.size(); ++i) {
    if (!j[i].is_boolean())
      throw JsonKeyError("'" + name + "[" + std::to_string(i) + "]' must be true or false");
    v.push_back(j[i].get<bool>());
  }
  return v;
}
// A 4×4 row-major matrix of finite numbers.
inline Eigen::Matrix4d j_mat4(const nlohmann::json& j, const std::string& name) {
  Eigen::Matrix4d m;
  j_array(j, name, 4);
  for (int r = 0; r < 4; ++r) {
    const std::string row = name + "[" + std::to_string(r) + "]";
    double v[4];
    j_numbers(j[size_t(r)], row, 4, v);
    for (int c = 0; c < 4; ++c) m(r, c) = v[c];
  }
  return m;
}
// `count` points, each [x, y, z] of finite numbers or null (absent) when `nullable`.
template <typename Set>
void j_points3(const nlohmann::json& j, const std::string& name, int count, bool nullable,
               Set&& set) {
  j_array(j, name, count);
  for (int i = 0; i < count; ++i) {
    const nlohmann::json& p = j[size_t(i)];
    if (nullable && p.is_null()) continue;
    double v[3];
    j_numbers(p, name + "[" + std::to_string(i) + "]", 3, v);
    set(i, Eigen::Vector3d(v[0], v[1], v[2]));
  }
}

}  // namespace mother::model
