// model/points_json.hpp — internal to model/: the JSON readers points.json, the bead reference
// and the evaluation's truth loader share. Errors name the file.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "capture/status.hpp"
#include "model/points.hpp"

namespace mother::model {

capture::Status read_json(const std::string& path, nlohmann::json* j);
bool json_mat(const nlohmann::json& j, Eigen::Matrix4d* m);  // 4×4 row-major
bool json_points(const nlohmann::json& j, PointSet* ps);     // 64 × ([x,y,z] | null)

}  // namespace mother::model
