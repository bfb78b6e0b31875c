#include "tracker/segments.hpp"

#include <fstream>
#include <regex>

namespace mother::tracker {

capture::Status load_segments(const std::string& path, std::vector<PhonemeSegment>* out,
                              double* fps) {
  std::ifstream f(path);
  if (!f) return capture::Status::Error(ENOENT, path + ": cannot open the labels");
  out->clear();
  static const std::regex item(
      R"re(^\s*-\s*\{\s*name:\s*"?([^",}]*)"?\s*,\s*first_frame:\s*(-?\d+)\s*,\s*last_frame:\s*(-?\d+))re");
  static const std::regex rate(R"(^fps:\s*([0-9.]+))");
  std::string line;
  bool in_segments = false;
  std::smatch m;
  while (std::getline(f, line)) {
    if (std::regex_search(line, m, rate)) *fps = std::stod(m[1].str());
    if (!line.empty() && line[0] != ' ' && line[0] != '-' && line[0] != '#')
      in_segments = line.rfind("segments:", 0) == 0;
    if (in_segments && std::regex_search(line, m, item))
      out->push_back({m[1].str(), std::stoi(m[2].str()), std::stoi(m[3].str())});
  }
  if (out->empty())
    return capture::Status::Error(capture::Status::kBadInput, path + ": no segments");
  return capture::Status::Ok();
}

}  // namespace mother::tracker
