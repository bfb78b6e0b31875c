// `mother devices [--json] [--backend v4l2|libcamera]`: the cameras this machine has (V4L2 nodes
// and libcamera cameras), each with its formats, sizes, frame rates and controls, and the spec to
// pass as --source. A camera that cannot be queried is listed with the reason.
//
//   $ mother devices
//   v4l2:/dev/video0  HD Pro Webcam C920  (uvcvideo, usb-0000:00:14.0-1)
//     MJPG  Motion-JPEG    640x480 @ 30 24 20 15 10 7.5 5, 1280x720 @ 30 ...
//     control                        type      min     max  step  default  value
//     brightness                     int         0     255     1      128    128
//   $ mother devices --json      # {"devices": [{"backend": "v4l2", "spec": ..., ...}]}
//
// No camera at all is not an error: "no cameras found" (text) or {"devices": []}, exit 0. A
// backend that cannot enumerate (libcamera failing to start) is reported on stderr; the exit
// status is 1 only when every backend failed.
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "apps/command.hpp"
#include "capture/devices.hpp"
#include "capture/frame.hpp"

namespace mother::apps {
namespace {

using namespace mother::capture;

struct DevicesOptions {
  bool json = false;    // machine-readable output on stdout
  std::string backend;  // "", "v4l2" or "libcamera": list only that backend
};

std::string fps_text(double fps) {
  std::ostringstream s;
  s << std::setprecision(4) << fps;
  return s.str();
}

nlohmann::json to_json(const DeviceDescription& d) {
  nlohmann::json formats = nlohmann::json::array();
  for (const FormatDescription& f : d.formats) {
    nlohmann::json sizes = nlohmann::json::array();
    for (const FrameSizeDescription& s : f.sizes)
      sizes.push_back({{"width", s.width}, {"height", s.height}, {"fps", s.fps}});
    formats.push_back({{"fourcc", fourcc_to_string(f.fourcc)},
                       {"description", f.description},
                       {"sizes", std::move(sizes)}});
  }
  nlohmann::json controls = nlohmann::json::array();
  for (const ControlDescription& c : d.controls)
    controls.push_back({{"name", c.name},
                        {"type", c.type},
                        {"min", c.minimum},
                        {"max", c.maximum},
                        {"step", c.step},
                        {"default", c.default_value},
                        {"value", c.value},
                        {"menu", c.menu},
                        {"read_only", c.read_only},
                        {"inactive", c.inactive}});
  return {{"backend", d.backend}, {"spec", d.spec},   {"name", d.name},     {"bus", d.bus},
          {"driver", d.driver},   {"error", d.error}, {"formats", formats}, {"controls", controls}};
}

void print_text(const DeviceDescription& d, std::ostream& out) {
  out << d.spec << "  " << (d.name.empty() ? "(unnamed)" : d.name);
  if (!d.driver.empty() || !d.bus.empty())
    out << "  (" << d.driver << (d.driver.empty() || d.bus.empty() ? "" : ", ") << d.bus << ")";
  out << "\n";
  if (!d.error.empty()) out << "  error: " << d.error << "\n";
  for (const FormatDescription& f : d.formats) {
    out << "  " << fourcc_to_string(f.fourcc) << "  " << std::left << std::setw(14) << f.description
        << std::right;
    for (size_t i = 0; i < f.sizes.size(); ++i) {
      const FrameSizeDescription& s = f.sizes[i];
      out << (i ? ", " : " ") << s.width << "x" << s.height;
      if (!s.fps.empty()) {
        out << " @";
        for (double r : s.fps) out << " " << fps_text(r);
      }
    }
    out << "\n";
  }
  if (d.controls.empty()) return;
  out << "  " << std::left << std::setw(34) << "control" << std::setw(7) << "type" << std::right
      << std::setw(11) << "min" << std::setw(11) << "max" << std::setw(6) << "step" << std::setw(9)
      << "default" << std::setw(9) << "value"
      << "\n";
  for (const ControlDescription& c : d.controls) {
    out << "  " << std::left << std::setw(34) << c.name << std::setw(7) << c.type << std::right
        << std::setw(11) << c.minimum << std::setw(11) << c.maximum << std::setw(6) << c.step
        << std::setw(9) << c.default_value << std::setw(9) << c.value;
    if (c.read_only) out << "  read-only";
    if (c.inactive) out << "  inactive";
    bool any_menu = false;
    for (size_t i = 0; i < c.menu.size(); ++i) {
      if (c.menu[i].empty()) continue;
      out << (any_menu ? ", " : "  ") << i << "=" << c.menu[i];
      any_menu = true;
    }
    out << "\n";
  }
}

int run_devices(const DevicesOptions& o) {
  std::vector<DeviceDescription> devices;
  int tried = 0, failed = 0;
  auto list = [&](const char* name, Status (*fn)(std::vector<DeviceDescription>*)) {
    if (!o.backend.empty() && o.backend != name) return;
    ++tried;
    Status s = fn(&devices);
    if (!s.ok()) {
      ++failed;
      std::cerr << "mother devices: " << name << ": " << s.message << "\n";
    }
  };
  list("v4l2", &list_v4l2_devices);
  list("libcamera", &list_libcamera_devices);

  if (o.json) {
    nlohmann::json all = nlohmann::json::array();
    for (const DeviceDescription& d : devices) all.push_back(to_json(d));
    std::cout << nlohmann::json{{"devices", std::move(all)}}.dump(2) << "\n";
  } else if (devices.empty()) {
    std::cout << "no cameras found\n";
  } else {
    for (size_t i = 0; i < devices.size(); ++i) {
      if (i) std::cout << "\n";
      print_text(devices[i], std::cout);
    }
  }
  return tried > 0 && failed == tried ? 1 : 0;
}

void setup(CLI::App& root, Runner* run) {
  auto* cmd = root.add_subcommand("devices",
                                  "List cameras (V4L2 and libcamera) with formats "
                                  "and controls");
  auto o = std::make_shared<DevicesOptions>();
  cmd->add_flag("--json", o->json, "Print JSON: {\"devices\": [...]}");
  cmd->add_option("--backend", o->backend, "List only this backend")
      ->check(CLI::IsMember({"v4l2", "libcamera"}));
  *run = [o] { return run_devices(*o); };
}
MOTHER_COMMAND(10, setup);

}  // namespace
}  // namespace mother::apps
