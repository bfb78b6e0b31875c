// Built instead of capture/libcamera_*.cpp when CMake found no libcamera (pkg-config libcamera):
// the libcamera backend then reports itself missing, and enumeration finds nothing.
#include "capture/devices.hpp"
#include "capture/libcamera_source.hpp"

namespace mother::capture {

Status open_libcamera_source(const std::string& id, const SourceOptions& options,
                             std::unique_ptr<FrameSource>* out) {
  return Status::Error(Status::kUnsupported,
                       "libcamera:" + id +
                           ": mother was built without libcamera (install libcamera-dev and "
                           "re-run cmake), use a v4l2: source instead");
}

Status list_libcamera_devices(std::vector<DeviceDescription>* out) { return Status::Ok(); }

}  // namespace mother::capture
