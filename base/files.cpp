#include "base/files.hpp"

#include <fstream>

namespace mother::base {

Status read_json_file(const std::string& path, nlohmann::json* out) {
  std::ifstream f(path);
  if (!f) return Status::Errno(ENOENT, path + ": cannot open");
  try {
    *out = nlohmann::json::parse(f);
  } catch (const std::exception& e) {
    return Status::Error(Status::kBadInput, path + ": not valid JSON: " + e.what());
  }
  return Status::Ok();
}

Status read_yaml_file(const std::string& path, YAML::Node* out) {
  std::ifstream f(path);
  if (!f) return Status::Errno(ENOENT, path + ": cannot open");
  try {
    *out = YAML::Load(f);
  } catch (const YAML::Exception& e) {
    return Status::Error(Status::kBadInput, path + ": not valid YAML: " + e.what());
  }
  return Status::Ok();
}

}  // namespace mother::base
