// capture/devices.hpp — what cameras this machine has (for `mother devices`).
//
//   std::vector<DeviceDescription> devs;
//   Status s = list_v4l2_devices(&devs);        // appends; none present is Ok with nothing added
//   s = list_libcamera_devices(&devs);
//
// Pitfalls: a device node that cannot be opened (EBUSY, EACCES) is listed with `error` set, not
// skipped: users need to see why their camera is unusable. Metadata-only nodes (uvcvideo creates
// two per camera) are skipped.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "base/status.hpp"

namespace mother::capture {

using base::Status;  // the one error type of every room (base/status.hpp)

struct FrameSizeDescription {
  int width = 0, height = 0;
  std::vector<double> fps;  // discrete frame rates (for stepwise/continuous: min and max)
};

struct FormatDescription {
  uint32_t fourcc = 0;
  std::string description;  // driver's text, e.g. "Motion-JPEG"
  std::vector<FrameSizeDescription> sizes;
};

struct ControlDescription {
  uint32_t id = 0;          // V4L2 CID or libcamera control id
  std::string name;         // normalised: lower-case, '_' for spaces ("exposure_time_absolute")
  std::string type;         // "int", "bool", "menu", "button", "int64", "float"
  int64_t minimum = 0, maximum = 0, step = 0, default_value = 0, value = 0;
  std::vector<std::string> menu;  // menu entries by index (empty strings for gaps)
  bool read_only = false, inactive = false;
};

struct DeviceDescription {
  std::string backend;      // "v4l2" or "libcamera"
  std::string spec;         // what to pass to --source, e.g. "v4l2:/dev/video0"
  std::string name;         // card / model name
  std::string bus;          // bus info or libcamera location
  std::string driver;
  std::string error;        // non-empty when the device could not be queried, and why
  std::vector<FormatDescription> formats;
  std::vector<ControlDescription> controls;
};

Status list_v4l2_devices(std::vector<DeviceDescription>* out);
// Without libcamera support compiled in, or with no cameras, appends nothing and returns Ok.
Status list_libcamera_devices(std::vector<DeviceDescription>* out);

}  // namespace mother::capture
