// model/points_json.hpp — internal to model/: the JSON readers points.json, the bead reference
// and the evaluation's truth loader share. Errors name the file.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "base/files.hpp"
#include "model/points.hpp"

namespace mother::model {

inline base::Status read_json(const std::string& path, nlohmann::json* j) {
  return base::read_json_file(path, j);
}
bool json_mat(const nlohmann::json& j, Eigen::Matrix4d* m);  // 4×4 row-major
bool json_points(const nlohmann::json& j, PointSet* ps);     // 64 × ([x,y,z] | null)

}  // namespace mother::model
