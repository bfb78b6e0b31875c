// list_v4l2_devices() of capture/devices.hpp and the enumeration helpers of v4l2_source.hpp.
#include <dirent.h>
#include <fcntl.h>
#include <linux/videodev2.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <string>

#include "capture/devices.hpp"
#include "capture/v4l2_controls.hpp"
#include "capture/v4l2_source.hpp"

namespace mother::capture {
namespace {

void add_rates(V4l2Sys* sys, int fd, uint32_t fourcc, FrameSizeDescription* size) {
  for (uint32_t k = 0; k < 64; ++k) {
    v4l2_frmivalenum fi{};
    fi.index = k;
    fi.pixel_format = fourcc;
    fi.width = uint32_t(size->width);
    fi.height = uint32_t(size->height);
    if (v4l2_xioctl(sys, fd, VIDIOC_ENUM_FRAMEINTERVALS, &fi) < 0) return;
    if (fi.type == V4L2_FRMIVAL_TYPE_DISCRETE) {
      if (fi.discrete.numerator > 0)
        size->fps.push_back(double(fi.discrete.denominator) / fi.discrete.numerator);
      continue;
    }
    // Stepwise / continuous: the slowest and the fastest rate.
    if (fi.stepwise.max.numerator > 0)
      size->fps.push_back(double(fi.stepwise.max.denominator) / fi.stepwise.max.numerator);
    if (fi.stepwise.min.numerator > 0)
      size->fps.push_back(double(fi.stepwise.min.denominator) / fi.stepwise.min.numerator);
    return;
  }
}

// "video12" → 12; -1 for anything else.
int video_index(const char* name) {
  if (std::strncmp(name, "video", 5) != 0 || name[5] == '\0') return -1;
  int n = 0;
  for (const char* p = name + 5; *p; ++p) {
    if (*p < '0' || *p > '9' || n > 100000) return -1;
    n = n * 10 + (*p - '0');
  }
  return n;
}

}  // namespace

Status enum_v4l2_formats(V4l2Sys* sys, int fd, const std::string& device,
                         std::vector<FormatDescription>* out) {
  for (uint32_t i = 0; i < 256; ++i) {
    v4l2_fmtdesc fd_desc{};
    fd_desc.index = i;
    fd_desc.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (v4l2_xioctl(sys, fd, VIDIOC_ENUM_FMT, &fd_desc) < 0) {
      if (errno == EINVAL) return Status::Ok();  // past the last format
      return Status::Errno(errno, device + ": VIDIOC_ENUM_FMT");
    }
    FormatDescription f;
    f.fourcc = fd_desc.pixelformat;
    f.description = std::string(
        reinterpret_cast<const char*>(fd_desc.description),
        strnlen(reinterpret_cast<const char*>(fd_desc.description), sizeof fd_desc.description));
    for (uint32_t j = 0; j < 1024; ++j) {
      v4l2_frmsizeenum fs{};
      fs.index = j;
      fs.pixel_format = f.fourcc;
      if (v4l2_xioctl(sys, fd, VIDIOC_ENUM_FRAMESIZES, &fs) < 0) break;
      if (fs.type == V4L2_FRMSIZE_TYPE_DISCRETE) {
        FrameSizeDescription z;
        z.width = int(fs.discrete.width);
        z.height = int(fs.discrete.height);
        add_rates(sys, fd, f.fourcc, &z);
        f.sizes.push_back(z);
        continue;
      }
      const auto& sw = fs.stepwise;
      auto inside = [&](uint32_t w, uint32_t h) {
        uint32_t sx = std::max<uint32_t>(sw.step_width, 1),
                 sy = std::max<uint32_t>(sw.step_height, 1);
        return w >= sw.min_width && w <= sw.max_width && h >= sw.min_height && h <= sw.max_height &&
               (w - sw.min_width) % sx == 0 && (h - sw.min_height) % sy == 0;
      };
      std::vector<std::pair<uint32_t, uint32_t>> sizes = {{sw.min_width, sw.min_height}};
      for (auto wh : {std::pair<uint32_t, uint32_t>{640, 480}, {1280, 720}})
        if (inside(wh.first, wh.second)) sizes.push_back(wh);
      sizes.emplace_back(sw.max_width, sw.max_height);
      sizes.erase(std::unique(sizes.begin(), sizes.end()), sizes.end());
      for (auto [w, h] : sizes) {
        FrameSizeDescription z;
        z.width = int(w);
        z.height = int(h);
        add_rates(sys, fd, f.fourcc, &z);
        f.sizes.push_back(z);
      }
      break;
    }
    out->push_back(std::move(f));
  }
  return Status::Ok();
}

Status list_v4l2_devices(const std::string& dev_dir, V4l2Sys* sys,
                         std::vector<DeviceDescription>* out) {
  if (!sys) sys = real_v4l2_sys();
  std::vector<std::pair<int, std::string>> nodes;
  if (DIR* d = opendir(dev_dir.c_str())) {
    while (dirent* e = readdir(d)) {
      int n = video_index(e->d_name);
      if (n >= 0) nodes.emplace_back(n, dev_dir + "/" + e->d_name);
    }
    closedir(d);
  }
  std::sort(nodes.begin(), nodes.end());
  for (const auto& [n, path] : nodes) {
    DeviceDescription dev;
    dev.backend = "v4l2";
    dev.spec = "v4l2:" + path;
    V4l2Fd fd(sys, sys->open(path.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC));
    if (!fd.valid()) {
      dev.error = Status::Errno(errno, path + ": open").message;
      out->push_back(std::move(dev));
      continue;
    }
    v4l2_capability cap{};
    if (v4l2_xioctl(sys, fd.get(), VIDIOC_QUERYCAP, &cap) < 0) {
      dev.error = Status::Errno(errno, path + ": VIDIOC_QUERYCAP").message;
      out->push_back(std::move(dev));
      continue;
    }
    uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
    if (!(caps & V4L2_CAP_VIDEO_CAPTURE)) continue;  // metadata / output / m2m-only node
    auto str = [](const uint8_t* s, size_t n) {
      return std::string(reinterpret_cast<const char*>(s),
                         strnlen(reinterpret_cast<const char*>(s), n));
    };
    dev.name = str(cap.card, sizeof cap.card);
    dev.driver = str(cap.driver, sizeof cap.driver);
    dev.bus = str(cap.bus_info, sizeof cap.bus_info);
    Status s = enum_v4l2_formats(sys, fd.get(), path, &dev.formats);
    if (s.ok()) s = query_v4l2_controls(sys, fd.get(), path, &dev.controls);
    if (!s.ok()) dev.error = s.message;
    out->push_back(std::move(dev));
  }
  return Status::Ok();
}

Status list_v4l2_devices(std::vector<DeviceDescription>* out) {
  return list_v4l2_devices("/dev", real_v4l2_sys(), out);
}

}  // namespace mother::capture
