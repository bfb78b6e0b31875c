#include "capture/v4l2_controls.hpp"

#include <linux/videodev2.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>

namespace mother::capture {
namespace {

std::string hex_id(uint32_t id) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%08x", id);
  return buf;
}

const char* type_name(uint32_t type) {
  switch (type) {
    case V4L2_CTRL_TYPE_INTEGER:
      return "int";
    case V4L2_CTRL_TYPE_BOOLEAN:
      return "bool";
    case V4L2_CTRL_TYPE_MENU:
    case V4L2_CTRL_TYPE_INTEGER_MENU:
      return "menu";
    case V4L2_CTRL_TYPE_BUTTON:
      return "button";
    case V4L2_CTRL_TYPE_INTEGER64:
      return "int64";
    case V4L2_CTRL_TYPE_BITMASK:
      return "bitmask";
    case V4L2_CTRL_TYPE_STRING:
      return "string";
    default:
      return "other";
  }
}

// Controls whose value decides whether a manual one is active; set these first.
bool is_auto_control(uint32_t id) {
  switch (id) {
    case V4L2_CID_EXPOSURE_AUTO:
    case V4L2_CID_EXPOSURE_AUTO_PRIORITY:
    case V4L2_CID_AUTO_WHITE_BALANCE:
    case V4L2_CID_AUTO_N_PRESET_WHITE_BALANCE:
    case V4L2_CID_FOCUS_AUTO:
    case V4L2_CID_AUTOGAIN:
    case V4L2_CID_HUE_AUTO:
    case V4L2_CID_AUTOBRIGHTNESS:
    case V4L2_CID_ISO_SENSITIVITY_AUTO:
      return true;
    default:
      return false;
  }
}

// Fills one description from QUERYCTRL's answer; false for entries users cannot set or read.
bool describe(V4l2Sys* sys, int fd, const std::string& device, const v4l2_queryctrl& qc,
              ControlDescription* d) {
  if (qc.flags & V4L2_CTRL_FLAG_DISABLED) return false;
  if (qc.type == V4L2_CTRL_TYPE_CTRL_CLASS) return false;
  if (qc.type >= V4L2_CTRL_COMPOUND_TYPES) return false;  // arrays and structs: not for users
  d->id = qc.id;
  d->name = normalize_control_name(
      std::string(reinterpret_cast<const char*>(qc.name), strnlen((const char*)qc.name, 32)));
  d->type = type_name(qc.type);
  d->minimum = qc.minimum;
  d->maximum = qc.maximum;
  d->step = qc.step;
  d->default_value = qc.default_value;
  d->read_only = qc.flags & V4L2_CTRL_FLAG_READ_ONLY;
  d->inactive = qc.flags & V4L2_CTRL_FLAG_INACTIVE;
  d->value = qc.default_value;
  if (!(qc.flags & V4L2_CTRL_FLAG_WRITE_ONLY) && qc.type != V4L2_CTRL_TYPE_BUTTON &&
      qc.type != V4L2_CTRL_TYPE_STRING) {
    int64_t v = 0;
    // Some drivers refuse to read inactive controls; the default is then the best we know.
    if (get_v4l2_control(sys, fd, device, qc.id, &v).ok()) d->value = v;
  } else {
    d->value = 0;
  }
  if ((qc.type == V4L2_CTRL_TYPE_MENU || qc.type == V4L2_CTRL_TYPE_INTEGER_MENU) &&
      qc.maximum >= 0 && qc.maximum < 256) {
    d->menu.assign(size_t(qc.maximum) + 1, std::string());
    for (int64_t i = std::max<int64_t>(qc.minimum, 0); i <= qc.maximum; ++i) {
      v4l2_querymenu qm{};
      qm.id = qc.id;
      qm.index = uint32_t(i);
      if (v4l2_xioctl(sys, fd, VIDIOC_QUERYMENU, &qm) < 0) continue;  // gap in the menu
      if (qc.type == V4L2_CTRL_TYPE_MENU)
        d->menu[size_t(i)] = std::string(reinterpret_cast<const char*>(qm.name),
                                         strnlen((const char*)qm.name, sizeof qm.name));
      else
        d->menu[size_t(i)] = std::to_string(static_cast<long long>(qm.value));
    }
  }
  return true;
}

const ControlDescription* find_by_id(const std::vector<ControlDescription>& cs, uint32_t id) {
  for (const auto& c : cs)
    if (c.id == id) return &c;
  return nullptr;
}

}  // namespace

std::string normalize_control_name(const std::string& driver_name) {
  std::string out;
  bool pending_sep = false;
  for (char ch : driver_name) {
    unsigned char c = static_cast<unsigned char>(ch);
    if (std::isalnum(c)) {
      if (pending_sep && !out.empty()) out += '_';
      pending_sep = false;
      out += char(std::tolower(c));
    } else {
      pending_sep = true;
    }
  }
  return out;
}

Status query_v4l2_controls(V4l2Sys* sys, int fd, const std::string& device,
                           std::vector<ControlDescription>* out) {
  v4l2_queryctrl qc{};
  qc.id = V4L2_CTRL_FLAG_NEXT_CTRL;
  bool any = false;
  while (v4l2_xioctl(sys, fd, VIDIOC_QUERYCTRL, &qc) == 0) {
    any = true;
    ControlDescription d;
    if (describe(sys, fd, device, qc, &d)) out->push_back(std::move(d));
    qc.id |= V4L2_CTRL_FLAG_NEXT_CTRL;
  }
  int err = errno;
  if (any || err == EINVAL) {
    if (any) return Status::Ok();
    // Old drivers without NEXT_CTRL: probe the user and camera classes one id at a time.
    auto probe = [&](uint32_t first, uint32_t last) {
      for (uint32_t id = first; id < last; ++id) {
        v4l2_queryctrl q{};
        q.id = id;
        if (v4l2_xioctl(sys, fd, VIDIOC_QUERYCTRL, &q) < 0) continue;
        ControlDescription d;
        if (describe(sys, fd, device, q, &d)) out->push_back(std::move(d));
      }
    };
    probe(V4L2_CID_BASE, V4L2_CID_LASTP1);
    probe(V4L2_CID_CAMERA_CLASS_BASE, V4L2_CID_CAMERA_CLASS_BASE + 40);
    return Status::Ok();
  }
  if (err == ENOTTY) return Status::Ok();  // no controls at all
  return Status::Errno(err, device + ": VIDIOC_QUERYCTRL");
}

Status get_v4l2_control(V4l2Sys* sys, int fd, const std::string& device, uint32_t id,
                        int64_t* value) {
  v4l2_control c{};
  c.id = id;
  if (v4l2_xioctl(sys, fd, VIDIOC_G_CTRL, &c) == 0) {
    *value = c.value;
    return Status::Ok();
  }
  int err = errno;
  // 64-bit controls are only reachable through the extended API.
  v4l2_ext_control ec{};
  ec.id = id;
  v4l2_ext_controls ecs{};
  ecs.which = V4L2_CTRL_WHICH_CUR_VAL;
  ecs.count = 1;
  ecs.controls = &ec;
  if (v4l2_xioctl(sys, fd, VIDIOC_G_EXT_CTRLS, &ecs) == 0) {
    *value = ec.value64;
    return Status::Ok();
  }
  return Status::Errno(err, device + ": VIDIOC_G_CTRL " + hex_id(id));
}

Status set_v4l2_control(V4l2Sys* sys, int fd, const std::string& device, uint32_t id,
                        int64_t value) {
  if (value >= INT32_MIN && value <= INT32_MAX) {
    v4l2_control c{};
    c.id = id;
    c.value = int32_t(value);
    if (v4l2_xioctl(sys, fd, VIDIOC_S_CTRL, &c) == 0) return Status::Ok();
    return Status::Errno(errno, device + ": VIDIOC_S_CTRL " + hex_id(id) + " = " +
                                    std::to_string(static_cast<long long>(value)));
  }
  v4l2_ext_control ec{};
  ec.id = id;
  ec.value64 = value;
  v4l2_ext_controls ecs{};
  ecs.which = V4L2_CTRL_WHICH_CUR_VAL;
  ecs.count = 1;
  ecs.controls = &ec;
  if (v4l2_xioctl(sys, fd, VIDIOC_S_EXT_CTRLS, &ecs) == 0) return Status::Ok();
  return Status::Errno(errno, device + ": VIDIOC_S_EXT_CTRLS " + hex_id(id) + " = " +
                                  std::to_string(static_cast<long long>(value)));
}

Status lock_v4l2_auto_controls(V4l2Sys* sys, int fd, const std::string& device,
                               std::vector<std::string>* changed) {
  std::vector<ControlDescription> cs;
  Status s = query_v4l2_controls(sys, fd, device, &cs);
  if (!s.ok()) return s;
  struct Pair {
    uint32_t automatic;
    int64_t manual_value;  // value of the automatic control meaning "manual"
    uint32_t manual;       // the value it governs, kept across the switch
  };
  const Pair pairs[] = {
      {V4L2_CID_EXPOSURE_AUTO, V4L2_EXPOSURE_MANUAL, V4L2_CID_EXPOSURE_ABSOLUTE},
      {V4L2_CID_AUTO_WHITE_BALANCE, 0, V4L2_CID_WHITE_BALANCE_TEMPERATURE},
      {V4L2_CID_FOCUS_AUTO, 0, V4L2_CID_FOCUS_ABSOLUTE},
  };
  for (const Pair& p : pairs) {
    const ControlDescription* a = find_by_id(cs, p.automatic);
    if (!a || a->read_only) continue;
    const ControlDescription* m = find_by_id(cs, p.manual);
    int64_t kept = 0;
    bool have_kept = m && !m->read_only && get_v4l2_control(sys, fd, device, m->id, &kept).ok();
    if (a->value != p.manual_value) {
      s = set_v4l2_control(sys, fd, device, a->id, p.manual_value);
      if (!s.ok()) return Status::Error(s.code, s.message + " (switching " + a->name + " off)");
      if (changed) changed->push_back(a->name + "=" + std::to_string((long long)p.manual_value));
    }
    if (have_kept) {
      kept = std::clamp(kept, m->minimum, m->maximum);
      s = set_v4l2_control(sys, fd, device, m->id, kept);
      if (!s.ok()) return Status::Error(s.code, s.message + " (keeping " + m->name + ")");
      if (changed) changed->push_back(m->name + "=" + std::to_string((long long)kept));
    }
  }
  return Status::Ok();
}

Status apply_v4l2_controls(V4l2Sys* sys, int fd, const std::string& device,
                           const std::map<std::string, int64_t>& controls) {
  if (controls.empty()) return Status::Ok();
  std::vector<ControlDescription> cs;
  Status s = query_v4l2_controls(sys, fd, device, &cs);
  if (!s.ok()) return s;
  std::vector<std::pair<const ControlDescription*, int64_t>> todo;
  for (const auto& [name, value] : controls) {
    const ControlDescription* found = nullptr;
    for (const auto& c : cs)
      if (c.name == name) found = &c;
    if (!found) {
      std::string avail;
      for (const auto& c : cs) {
        if (!avail.empty()) avail += ", ";
        avail += c.name;
      }
      return Status::Error(Status::kBadInput,
                           device + ": unknown control '" + name +
                               "'; available: " + (avail.empty() ? "(none)" : avail));
    }
    todo.emplace_back(found, value);
  }
  std::stable_partition(todo.begin(), todo.end(),
                        [](const auto& t) { return is_auto_control(t.first->id); });
  for (const auto& [c, value] : todo) {
    if (c->read_only)
      return Status::Error(Status::kBadInput, device + ": control '" + c->name + "' is read-only");
    s = set_v4l2_control(sys, fd, device, c->id, value);
    if (s.ok()) continue;
    std::string why = device + ": cannot set " + c->name + " to " +
                      std::to_string((long long)value) + ": " + std::strerror(s.code);
    if (s.code == EACCES)
      why += " (the control is inactive: switch its automatic mode off first, e.g. lock_exposure)";
    else if (s.code == ERANGE || s.code == EINVAL)
      why += " (range " + std::to_string((long long)c->minimum) + ".." +
             std::to_string((long long)c->maximum) + ")";
    return Status::Error(s.code, why);
  }
  return Status::Ok();
}

}  // namespace mother::capture
