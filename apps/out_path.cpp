#include "apps/out_path.hpp"

#include <filesystem>
#include <system_error>

namespace mother::apps {

base::Status check_out_path(const std::string& path, const std::string& flag) {
  if (path.empty()) return base::Status::Ok();
  namespace fs = std::filesystem;
  fs::path p(path);
  while (p.has_filename() == false && p.has_parent_path() && p != p.parent_path())
    p = p.parent_path();  // "dir/" names dir
  const fs::path parent = p.parent_path();
  if (parent.empty()) return base::Status::Ok();  // the current directory
  std::error_code ec;
  const fs::file_status st = fs::status(parent, ec);
  if (!fs::exists(st))
    return base::Status::Error(
        ENOENT, flag + " " + path + ": directory " + parent.string() + " does not exist");
  if (!fs::is_directory(st))
    return base::Status::Error(base::Status::kBadInput,
                               flag + " " + path + ": " + parent.string() + " is not a directory");
  return base::Status::Ok();
}

base::Status check_out_paths(std::initializer_list<OutFlag> outs) {
  for (const OutFlag& o : outs)
    if (base::Status s = check_out_path(o.path, o.flag); !s.ok()) return s;
  return base::Status::Ok();
}

}  // namespace mother::apps
