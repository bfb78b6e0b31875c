// list_libcamera_devices (what libcamera sees, for `mother devices`) and the libcamera helpers it
// shares with LibcameraSource: the process-wide CameraManager, format and control-name mapping.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <memory>
#include <mutex>

#include "capture/devices.hpp"
#include "capture/frame.hpp"
#include "capture/libcamera_compat.hpp"
#include "capture/libcamera_source.hpp"

namespace mother::capture {

namespace lc = libcamera;

Status shared_libcamera_manager(std::shared_ptr<lc::CameraManager>* out) {
  static std::mutex mu;
  // Destroyed at exit after its last user (sources hold their own reference).
  static std::shared_ptr<lc::CameraManager> manager;
  std::lock_guard lock(mu);
  if (!manager) {
    compat::quiet_libcamera_logs();
    auto m = std::make_shared<lc::CameraManager>();
    int ret = m->start();
    if (ret < 0) return Status::Errno(-ret, "libcamera: starting the camera manager");
    manager = std::move(m);
  }
  *out = manager;
  return Status::Ok();
}

namespace {

struct FormatPair {
  uint32_t ours;
  lc::PixelFormat theirs;
};
const FormatPair kFormats[] = {
    {kFourccMJPG, lc::formats::MJPEG}, {kFourccYUYV, lc::formats::YUYV},
    {kFourccNV12, lc::formats::NV12},  {kFourccBGR3, lc::formats::RGB888},
    {kFourccGREY, lc::formats::R8},
};

}  // namespace

uint32_t libcamera_fourcc_from_fourcc(uint32_t fourcc) {
  for (const FormatPair& p : kFormats)
    if (p.ours == fourcc) return p.theirs.fourcc();
  return 0;
}

uint32_t fourcc_from_libcamera_fourcc(uint32_t drm_fourcc, uint64_t modifier) {
  if (modifier != 0) return 0;  // tiled/compressed layouts
  for (const FormatPair& p : kFormats)
    if (p.theirs.fourcc() == drm_fourcc) return p.ours;
  return 0;
}

std::string normalise_libcamera_control_name(const std::string& in) {
  auto upper = [](char c) { return std::isupper(static_cast<unsigned char>(c)) != 0; };
  auto lower_or_digit = [](char c) {
    return std::islower(static_cast<unsigned char>(c)) ||
           std::isdigit(static_cast<unsigned char>(c));
  };
  std::string out;
  for (size_t i = 0; i < in.size(); ++i) {
    char c = in[i];
    if (upper(c) && i > 0) {
      bool word_start = lower_or_digit(in[i - 1]);
      bool acronym_end = upper(in[i - 1]) && i + 1 < in.size() &&
                         std::islower(static_cast<unsigned char>(in[i + 1]));
      if (word_start || acronym_end) out += '_';
    }
    out += char(std::tolower(static_cast<unsigned char>(c)));
  }
  return out;
}

Status parse_libcamera_control_name(const std::string& name, LibcameraControlName* out) {
  static const std::string kMilli = "_milli";
  auto find = [](const std::string& n) -> const lc::ControlId* {
    for (const auto& [id, cid] : compat::known_controls())
      if (normalise_libcamera_control_name(cid->name()) == n) return cid;
    return nullptr;
  };
  double scale = 1;
  const lc::ControlId* cid = find(name);
  if (!cid && name.size() > kMilli.size() &&
      name.compare(name.size() - kMilli.size(), kMilli.size(), kMilli) == 0) {
    cid = find(name.substr(0, name.size() - kMilli.size()));
    scale = 0.001;
  }
  if (!cid)
    return Status::Error(Status::kBadInput, "control '" + name +
                                                "': libcamera has no such control (names are "
                                                "lower-case with '_', e.g. exposure_time)");
  std::string type = compat::control_type_name(*cid);
  if (scale != 1 && type != "float")
    return Status::Error(Status::kBadInput, "control '" + name + "': '_milli' applies to float " +
                                                "controls only; " + cid->name() + " is " + type);
  *out = {cid->id(), cid->name(), type, scale};
  return Status::Ok();
}

namespace {

int64_t as_int(const lc::ControlValue& v) {
  auto x = compat::control_value_number(v);
  return x ? int64_t(std::llround(*x)) : 0;
}

// libcamera does not tie frame rates to sizes: the camera-wide FrameDurationLimits range (µs)
// gives the slowest and fastest rate, which we attach to every size.
std::vector<double> frame_rates(const lc::Camera& camera) {
  const lc::ControlInfoMap& info = camera.controls();
  auto it = info.find(lc::controls::FrameDurationLimits.id());
  if (it == info.end()) return {};
  auto shortest = compat::control_value_number(it->second.min());
  auto longest = compat::control_value_number(it->second.max());
  std::vector<double> fps;
  if (longest && *longest > 0) fps.push_back(1e6 / *longest);
  if (shortest && *shortest > 0 && (!longest || *shortest != *longest))
    fps.push_back(1e6 / *shortest);
  return fps;
}

void describe_formats(lc::Camera& camera, DeviceDescription* d) {
  auto config = compat::generate_configuration(camera, lc::StreamRole::Viewfinder);
  if (!config || config->empty()) {
    d->error = "libcamera offers no viewfinder stream for this camera";
    return;
  }
  const std::vector<double> fps = frame_rates(camera);
  const lc::StreamFormats& formats = config->at(0).formats();
  for (const lc::PixelFormat& pf : formats.pixelformats()) {
    FormatDescription f;
    const uint32_t ours = fourcc_from_libcamera_fourcc(pf.fourcc(), pf.modifier());
    // Formats mother cannot decode are still listed (under libcamera's own fourcc) so that users
    // see what the camera offers.
    f.fourcc = ours != 0 ? ours : pf.fourcc();
    f.description = pf.toString() + (ours != 0 ? "" : " (not supported by mother)");
    std::vector<lc::Size> sizes = formats.sizes(pf);
    if (sizes.empty()) {  // continuous range: report its ends
      lc::SizeRange range = formats.range(pf);
      sizes = {range.min};
      if (range.max != range.min) sizes.push_back(range.max);
    }
    for (const lc::Size& s : sizes) {
      if (s.width == 0 || s.height == 0) continue;
      f.sizes.push_back({int(s.width), int(s.height), fps});
    }
    d->formats.push_back(std::move(f));
  }
}

void describe_controls(const lc::Camera& camera, DeviceDescription* d) {
  for (const auto& [id, info] : camera.controls()) {
    ControlDescription c;
    c.id = id->id();
    c.name = normalise_libcamera_control_name(id->name());
    c.type = compat::control_type_name(*id);
    c.minimum = as_int(info.min());
    c.maximum = as_int(info.max());
    c.default_value = as_int(info.def());
    if (c.type == "bool") {
      c.minimum = 0;
      c.maximum = 1;
    }
    if (c.type == "int" || c.type == "int64" || c.type == "byte") c.step = 1;
    // libcamera cannot read a control back before streaming: the default is the best guess.
    c.value = c.default_value;
    d->controls.push_back(std::move(c));
  }
  std::sort(
      d->controls.begin(), d->controls.end(),
      [](const ControlDescription& a, const ControlDescription& b) { return a.name < b.name; });
}

}  // namespace

Status list_libcamera_devices(std::vector<DeviceDescription>* out) {
  std::shared_ptr<lc::CameraManager> manager;
  Status s = shared_libcamera_manager(&manager);
  if (!s.ok()) return s;
  for (const std::shared_ptr<lc::Camera>& camera : manager->cameras()) {
    DeviceDescription d;
    d.backend = "libcamera";
    d.spec = "libcamera:" + camera->id();
    d.name = compat::camera_model(*camera);
    if (d.name.empty()) d.name = camera->id();
    d.bus = compat::camera_location(*camera);
    d.driver = "libcamera " + lc::CameraManager::version();
    describe_formats(*camera, &d);
    describe_controls(*camera, &d);
    out->push_back(std::move(d));
  }
  return Status::Ok();
}

}  // namespace mother::capture
