// The fake V4L2 device's controls: a small uvcvideo-like set with the kernel's names, flags and
// error codes (VIDIOC_QUERYCTRL / QUERYMENU / G_CTRL / S_CTRL).
#include <linux/videodev2.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "capture/fake_v4l2_impl.hpp"

namespace mother::capture {
namespace {

int fail(int err) {
  errno = err;
  return -1;
}

}  // namespace

void FakeV4l2Device::Impl::init_controls() {
  auto make = [](uint32_t id, uint32_t type, const char* name, int32_t min, int32_t max,
                 int32_t step, int32_t def, int64_t value, uint32_t flags = 0) {
    Control c;
    c.q.id = id;
    c.q.type = type;
    std::strncpy(reinterpret_cast<char*>(c.q.name), name, sizeof c.q.name - 1);
    c.q.minimum = min;
    c.q.maximum = max;
    c.q.step = step;
    c.q.default_value = def;
    c.q.flags = flags;
    c.value = value;
    return c;
  };
  const uint32_t cls = V4L2_CTRL_FLAG_READ_ONLY | V4L2_CTRL_FLAG_WRITE_ONLY;
  controls.push_back(
      make(V4L2_CID_USER_CLASS, V4L2_CTRL_TYPE_CTRL_CLASS, "User Controls", 0, 0, 0, 0, 0, cls));
  controls.push_back(
      make(V4L2_CID_BRIGHTNESS, V4L2_CTRL_TYPE_INTEGER, "Brightness", 0, 255, 1, 128, 128));
  controls.push_back(make(V4L2_CID_AUTO_WHITE_BALANCE, V4L2_CTRL_TYPE_BOOLEAN,
                          "White Balance, Automatic", 0, 1, 1, 1, 1, V4L2_CTRL_FLAG_UPDATE));
  controls.push_back(make(V4L2_CID_WHITE_BALANCE_TEMPERATURE, V4L2_CTRL_TYPE_INTEGER,
                          "White Balance Temperature", 2800, 6500, 10, 4600, 4600));
  controls.push_back(make(V4L2_CID_CAMERA_CLASS, V4L2_CTRL_TYPE_CTRL_CLASS, "Camera Controls", 0, 0,
                          0, 0, 0, cls));
  auto exposure =
      make(V4L2_CID_EXPOSURE_AUTO, V4L2_CTRL_TYPE_MENU, "Auto Exposure", 0, 3, 1,
           V4L2_EXPOSURE_APERTURE_PRIORITY, V4L2_EXPOSURE_APERTURE_PRIORITY, V4L2_CTRL_FLAG_UPDATE);
  // uvcvideo offers only the modes the camera has: the others are gaps in the menu.
  exposure.menu = {"", "Manual Mode", "", "Aperture Priority Mode"};
  controls.push_back(exposure);
  // As if auto exposure had settled on 156 (15.6 ms), away from the default.
  controls.push_back(make(V4L2_CID_EXPOSURE_ABSOLUTE, V4L2_CTRL_TYPE_INTEGER,
                          "Exposure Time, Absolute", 3, 2047, 1, 250, 156));
  controls.push_back(
      make(V4L2_CID_FOCUS_ABSOLUTE, V4L2_CTRL_TYPE_INTEGER, "Focus, Absolute", 0, 250, 5, 0, 30));
  controls.push_back(make(V4L2_CID_FOCUS_AUTO, V4L2_CTRL_TYPE_BOOLEAN,
                          "Focus, Automatic Continuous", 0, 1, 1, 1, 1, V4L2_CTRL_FLAG_UPDATE));
  std::sort(controls.begin(), controls.end(),
            [](const Control& a, const Control& b) { return a.q.id < b.q.id; });
  update_inactive();
}

FakeV4l2Device::Impl::Control* FakeV4l2Device::Impl::find_control(uint32_t id) {
  for (auto& c : controls)
    if (c.q.id == id) return &c;
  return nullptr;
}

const FakeV4l2Device::Impl::Control* FakeV4l2Device::Impl::find_control(uint32_t id) const {
  for (const auto& c : controls)
    if (c.q.id == id) return &c;
  return nullptr;
}

void FakeV4l2Device::Impl::update_inactive() {
  auto set_inactive = [&](uint32_t id, bool inactive) {
    if (Control* c = find_control(id)) {
      if (inactive)
        c->q.flags |= V4L2_CTRL_FLAG_INACTIVE;
      else
        c->q.flags &= ~V4L2_CTRL_FLAG_INACTIVE;
    }
  };
  const Control* ae = find_control(V4L2_CID_EXPOSURE_AUTO);
  const Control* awb = find_control(V4L2_CID_AUTO_WHITE_BALANCE);
  const Control* af = find_control(V4L2_CID_FOCUS_AUTO);
  set_inactive(V4L2_CID_EXPOSURE_ABSOLUTE, ae && ae->value != V4L2_EXPOSURE_MANUAL);
  set_inactive(V4L2_CID_WHITE_BALANCE_TEMPERATURE, awb && awb->value != 0);
  set_inactive(V4L2_CID_FOCUS_ABSOLUTE, af && af->value != 0);
}

int FakeV4l2Device::Impl::queryctrl(v4l2_queryctrl* q) {
  const uint32_t next_flags = V4L2_CTRL_FLAG_NEXT_CTRL | V4L2_CTRL_FLAG_NEXT_COMPOUND;
  const Control* found = nullptr;
  if (q->id & next_flags) {
    uint32_t after = q->id & ~next_flags;
    for (const auto& c : controls)
      if (c.q.id > after) {
        found = &c;
        break;
      }
  } else {
    found = find_control(q->id);
  }
  if (!found) return fail(EINVAL);
  *q = found->q;
  return 0;
}

int FakeV4l2Device::Impl::querymenu(v4l2_querymenu* m) {
  const Control* c = find_control(m->id);
  if (!c || c->q.type != V4L2_CTRL_TYPE_MENU) return fail(EINVAL);
  if (int64_t(m->index) < c->q.minimum || int64_t(m->index) > c->q.maximum ||
      m->index >= c->menu.size() || c->menu[m->index].empty())
    return fail(EINVAL);
  uint32_t id = m->id, index = m->index;
  std::memset(m, 0, sizeof *m);
  m->id = id;
  m->index = index;
  std::strncpy(reinterpret_cast<char*>(m->name), c->menu[index].c_str(), sizeof m->name - 1);
  return 0;
}

int FakeV4l2Device::Impl::g_ctrl(v4l2_control* ctl) {
  const Control* c = find_control(ctl->id);
  if (!c) return fail(EINVAL);
  if (c->q.flags & V4L2_CTRL_FLAG_WRITE_ONLY) return fail(EACCES);
  ctl->value = int32_t(c->value);
  return 0;
}

int FakeV4l2Device::Impl::s_ctrl(v4l2_control* ctl) {
  Control* c = find_control(ctl->id);
  if (!c) return fail(EINVAL);
  if (c->q.flags & (V4L2_CTRL_FLAG_READ_ONLY | V4L2_CTRL_FLAG_INACTIVE)) return fail(EACCES);
  int64_t v = ctl->value;
  if (v < c->q.minimum || v > c->q.maximum) return fail(ERANGE);
  if (c->q.type == V4L2_CTRL_TYPE_MENU) {
    if (size_t(v) >= c->menu.size() || c->menu[size_t(v)].empty()) return fail(EINVAL);
  } else if (c->q.step > 1) {
    // Like the kernel's control framework: round to the nearest step from the minimum.
    int64_t steps = (v - c->q.minimum + c->q.step / 2) / c->q.step;
    v = std::min<int64_t>(c->q.minimum + steps * c->q.step, c->q.maximum);
  }
  c->value = v;
  ctl->value = int32_t(v);
  update_inactive();
  return 0;
}

}  // namespace mother::capture
