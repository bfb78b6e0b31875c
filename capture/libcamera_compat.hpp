// capture/libcamera_compat.hpp — the one place that knows which libcamera version we build
// against. Internal to capture/libcamera_*.cpp; includes libcamera's headers.
//
// libcamera has no stable API before 1.0 and each minor release breaks something. Debian 12 ships
// 0.0.3, which is what this code is built and tested with; the branches for later releases follow
// their release notes and are compiled only there:
//   - 0.1 turned generateConfiguration(const StreamRoles&) into generateConfiguration(Span):
//     a braced list compiles with both, so we only ever pass one.
//   - 0.2 replaced CameraConfiguration::transform with ::orientation.
//   - 0.5 removed AeEnable: auto exposure is ExposureTimeMode / AnalogueGainMode.
//   - ControlId only learnt whether a control is an array in later releases: we keep our own list.
//
//   auto config = compat::generate_configuration(*camera, libcamera::StreamRole::Viewfinder);
//   compat::set_no_transform(config.get());
//   compat::set_auto_exposure(&list, camera->controls(), false);
//
// Pitfall: anything added here must compile against 0.0.3 (the only version we can test); keep
// the #if branches small and obviously equivalent.
// Threads: thin wrappers with no state of their own; libcamera's rules apply to its objects.
#pragma once

#include <libcamera/libcamera.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <sstream>
#include <string>

#define MOTHER_LIBCAMERA_AT_LEAST(major, minor) \
  (LIBCAMERA_VERSION_MAJOR > (major) ||         \
   (LIBCAMERA_VERSION_MAJOR == (major) && LIBCAMERA_VERSION_MINOR >= (minor)))

namespace mother::capture::compat {

// "0.0.3", from the headers we compiled against.
inline std::string header_version() {
  return std::to_string(LIBCAMERA_VERSION_MAJOR) + "." + std::to_string(LIBCAMERA_VERSION_MINOR) +
         "." + std::to_string(LIBCAMERA_VERSION_PATCH);
}

// libcamera logs INFO/WARN lines to stderr when the CameraManager starts (e.g. "No IPA found"),
// which would pollute `mother devices` and every capture. Its logger reads LIBCAMERA_LOG_LEVELS
// once, when first used, so this must run before the first CameraManager is constructed. A value
// the user set in the environment wins (overwrite = 0), so debugging stays possible.
inline void quiet_libcamera_logs() { setenv("LIBCAMERA_LOG_LEVELS", "*:ERROR", 0); }

// One stream configuration for `role`. Braced list: StreamRoles (vector) on 0.0.x, Span on ≥ 0.1.
inline std::unique_ptr<libcamera::CameraConfiguration> generate_configuration(
    libcamera::Camera& camera, libcamera::StreamRole role) {
  return camera.generateConfiguration({role});
}

// Ask for the sensor's native orientation (no flips): the mirror geometry assumes raw images.
inline void set_no_transform(libcamera::CameraConfiguration* config) {
#if MOTHER_LIBCAMERA_AT_LEAST(0, 2)
  config->orientation = libcamera::Orientation::Rotate0;
#else
  config->transform = libcamera::Transform::Identity;
#endif
}

// What validate() left of the orientation request, for SourceInfo tags.
inline std::string transform_string(const libcamera::CameraConfiguration& config) {
#if MOTHER_LIBCAMERA_AT_LEAST(0, 2)
  std::ostringstream s;
  s << config.orientation;
  return s.str();
#else
  return libcamera::transformToString(config.transform);
#endif
}

inline bool has_control(const libcamera::ControlInfoMap& info, const libcamera::ControlId& id) {
  return info.find(id.id()) != info.end();
}

// Switches auto exposure (and auto gain) on or off where the camera supports it. Returns false
// when the camera has no such control.
inline bool set_auto_exposure(libcamera::ControlList* list, const libcamera::ControlInfoMap& info,
                              bool on) {
  namespace c = libcamera::controls;
#if MOTHER_LIBCAMERA_AT_LEAST(0, 5)
  bool any = false;
  if (has_control(info, c::ExposureTimeMode)) {
    list->set(c::ExposureTimeMode, on ? c::ExposureTimeModeAuto : c::ExposureTimeModeManual);
    any = true;
  }
  if (has_control(info, c::AnalogueGainMode)) {
    list->set(c::AnalogueGainMode, on ? c::AnalogueGainModeAuto : c::AnalogueGainModeManual);
    any = true;
  }
  return any;
#else
  if (!has_control(info, c::AeEnable)) return false;
  list->set(c::AeEnable, on);
  return true;
#endif
}

// The names that switch auto exposure, as SourceOptions::controls spells them.
inline bool is_auto_exposure_control_name(const std::string& normalised) {
#if MOTHER_LIBCAMERA_AT_LEAST(0, 5)
  return normalised == "exposure_time_mode" || normalised == "analogue_gain_mode";
#else
  return normalised == "ae_enable";
#endif
}

// libcamera's table of every control it defines (id → ControlId), for resolving names.
inline const libcamera::ControlIdMap& known_controls() { return libcamera::controls::controls; }

// Whether a control takes an array. 0.0.3's ControlId only knows the element type, so the
// array controls are listed here (vendor arrays of later versions are not settable by name).
inline bool is_array_control(unsigned int id) {
  namespace c = libcamera::controls;
  return id == c::ColourGains.id() || id == c::SensorBlackLevels.id() ||
         id == c::ColourCorrectionMatrix.id() || id == c::FrameDurationLimits.id() ||
         id == c::AfWindows.id();
}

// "bool", "int", "int64", "float", "string", "rectangle", "size", "byte"; "array" for arrays.
inline std::string control_type_name(const libcamera::ControlId& id) {
  if (is_array_control(id.id())) return "array";
  switch (id.type()) {
    case libcamera::ControlTypeBool:
      return "bool";
    case libcamera::ControlTypeByte:
      return "byte";
    case libcamera::ControlTypeInteger32:
      return "int";
    case libcamera::ControlTypeInteger64:
      return "int64";
    case libcamera::ControlTypeFloat:
      return "float";
    case libcamera::ControlTypeString:
      return "string";
    case libcamera::ControlTypeRectangle:
      return "rectangle";
    case libcamera::ControlTypeSize:
      return "size";
    default:  // types added after 0.0.3 (unsigned, point)
      return "other";
  }
}

// A numeric ControlValue (first element of an array) as a double; nullopt for none/non-numeric.
inline std::optional<double> control_value_number(const libcamera::ControlValue& v) {
  if (v.isNone() || v.numElements() == 0) return std::nullopt;
  auto data = v.data();
  auto first = [&](auto tag) {
    using T = decltype(tag);
    T x;
    std::memcpy(&x, data.data(), sizeof(T));
    return double(x);
  };
  switch (v.type()) {
    case libcamera::ControlTypeBool:
      return first(bool{});
    case libcamera::ControlTypeByte:
      return first(uint8_t{});
    case libcamera::ControlTypeInteger32:
      return first(int32_t{});
    case libcamera::ControlTypeInteger64:
      return first(int64_t{});
    case libcamera::ControlTypeFloat:
      return first(float{});
    default:
      return std::nullopt;
  }
}

// Camera properties. get() returns std::optional since 0.0.1.
inline std::string camera_model(const libcamera::Camera& camera) {
  auto model = camera.properties().get(libcamera::properties::Model);
  return model ? *model : std::string();
}

// "front", "back", "external", or "" when the pipeline does not say.
inline std::string camera_location(const libcamera::Camera& camera) {
  namespace p = libcamera::properties;
  auto loc = camera.properties().get(p::Location);
  if (!loc) return {};
  switch (*loc) {
    case p::CameraLocationFront:
      return "front";
    case p::CameraLocationBack:
      return "back";
    case p::CameraLocationExternal:
      return "external";
    default:
      return "location " + std::to_string(*loc);
  }
}

// Request metadata: start-of-exposure time of the first line, CLOCK_BOOTTIME nanoseconds.
inline std::optional<int64_t> sensor_timestamp_ns(const libcamera::ControlList& metadata) {
  return metadata.get(libcamera::controls::SensorTimestamp);
}

// What auto exposure / white balance last chose, from request metadata.
struct ExposureState {
  std::optional<int32_t> exposure_us;
  std::optional<float> analogue_gain;
  std::optional<float> red_gain, blue_gain;
  std::optional<float> lens_position;  // dioptres
};
inline ExposureState exposure_state(const libcamera::ControlList& metadata) {
  namespace c = libcamera::controls;
  ExposureState s;
  s.exposure_us = metadata.get(c::ExposureTime);
  s.analogue_gain = metadata.get(c::AnalogueGain);
  if (auto gains = metadata.get(c::ColourGains)) {
    s.red_gain = (*gains)[0];
    s.blue_gain = (*gains)[1];
  }
  s.lens_position = metadata.get(c::LensPosition);
  return s;
}

}  // namespace mother::capture::compat
