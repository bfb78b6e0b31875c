// capture/v4l2_controls.hpp — V4L2 controls: enumerate, read, write, lock the automatic ones.
//
//   std::vector<ControlDescription> ctrls;
//   Status s = query_v4l2_controls(sys, fd, "/dev/video0", &ctrls);   // QUERYCTRL + NEXT_CTRL
//   s = lock_v4l2_auto_controls(sys, fd, "/dev/video0");       // exposure/WB/focus to manual
//   s = apply_v4l2_controls(sys, fd, "/dev/video0", {{"exposure_time_absolute", 120}});
//
// Names are normalised from the driver's text: lower-case, every run of spaces/punctuation
// becomes one '_' ("Exposure Time, Absolute" → "exposure_time_absolute"). The automatic controls
// are found by CID (V4L2_CID_EXPOSURE_AUTO, V4L2_CID_AUTO_WHITE_BALANCE, V4L2_CID_FOCUS_AUTO),
// never by name: their names changed across kernels ("Exposure, Auto" → "Auto Exposure").
//
// Pitfalls: a manual value (exposure time, colour temperature) is inactive while its automatic
// control is on, and drivers refuse to set it (EACCES, V4L2 spec VIDIOC_S_CTRL): switch the
// automatic control off first. apply_v4l2_controls() therefore sets the automatic controls named
// in the map before the others, whatever their alphabetical order. Integer values outside the
// range give ERANGE; menu indices the driver does not offer give EINVAL.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "capture/devices.hpp"
#include "base/status.hpp"
#include "capture/v4l2_sys.hpp"

namespace mother::capture {

using base::Status;  // the one error type of every room (base/status.hpp)

// "White Balance, Automatic" → "white_balance_automatic".
std::string normalize_control_name(const std::string& driver_name);

// All user-visible controls (control classes and disabled controls left out), with current
// values (write-only / button controls read as 0) and menu entries. Appends to *out.
Status query_v4l2_controls(V4l2Sys* sys, int fd, const std::string& device,
                           std::vector<ControlDescription>* out);

Status get_v4l2_control(V4l2Sys* sys, int fd, const std::string& device, uint32_t id,
                        int64_t* value);
Status set_v4l2_control(V4l2Sys* sys, int fd, const std::string& device, uint32_t id,
                        int64_t value);

// Switches auto exposure to V4L2_EXPOSURE_MANUAL, auto white balance and continuous autofocus
// off — each only if the device has it — and writes back the manual values (exposure time,
// white balance temperature, focus) read before the switch, so the picture does not jump.
// *changed (optional) receives "name=value" for each control written.
Status lock_v4l2_auto_controls(V4l2Sys* sys, int fd, const std::string& device,
                               std::vector<std::string>* changed = nullptr);

// Sets controls by normalised name. An unknown name gives kBadInput listing the available ones;
// automatic controls in the map are set first.
Status apply_v4l2_controls(V4l2Sys* sys, int fd, const std::string& device,
                           const std::map<std::string, int64_t>& controls);

}  // namespace mother::capture
