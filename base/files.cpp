#include "base/files.hpp"

#include <filesystem>
#include <fstream>

namespace mother::base {

namespace {

// A directory opens as a stream and throws on the first read (found by fuzz/fuzz_scene).
bool is_directory(const std::string& path) {
  std::error_code ec;
  return std::filesystem::is_directory(path, ec);
}

}  // namespace

Status read_json_file(const std::string& path, nlohmann::json* out) {
  if (is_directory(path)) return Status::Error(Status::kBadInput, path + ": is a directory");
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
  if (is_directory(path)) return Status::Error(Status::kBadInput, path + ": is a directory");
  std::ifstream f(path);
  if (!f) return Status::Errno(ENOENT, path + ": cannot open");
  try {
    *out = YAML::Load(f);
  } catch (const YAML::Exception& e) {
    return Status::Error(Status::kBadInput, path + ": not valid YAML: " + e.what());
  } catch (const std::exception& e) {
    return Status::Error(Status::kBadInput, path + ": cannot read: " + e.what());
  }
  return Status::Ok();
}

}  // namespace mother::base
