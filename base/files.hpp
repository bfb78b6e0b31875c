// base/files.hpp — reading a whole JSON or YAML file, with errors that name the file.
//
// What: the first step of every loader (rig.yaml, model.yaml, labels, points.json, truth,
// coartic.yaml): open, parse, and turn the parser's exception into a Status whose message
// starts with the path. The loader then checks the keys and values it needs (finite numbers,
// sizes that agree) and names those itself.
//
//   nlohmann::json j;
//   base::Status s = base::read_json_file("model.points.json", &j);
//   if (!s.ok()) return s;   // "model.points.json: not valid JSON: ... at line 3, column 7"
//
// Outputs: *out is left unchanged on failure. A missing or unreadable file is ENOENT (the CLI
// exits 2), a parse error kBadInput. Threads: pure functions, any thread.
// Pitfalls: an empty YAML file parses to a null node, not an error: check the keys.
#pragma once

#include <yaml-cpp/yaml.h>

#include <nlohmann/json.hpp>
#include <string>

#include "base/status.hpp"

namespace mother::base {

Status read_json_file(const std::string& path, nlohmann::json* out);
Status read_yaml_file(const std::string& path, YAML::Node* out);

}  // namespace mother::base
