#include "tracker/vmc.hpp"

#include <lo/lo.h>

#include <algorithm>

namespace mother::tracker {

namespace {
float unit(double v) { return float(std::clamp(v / 3.0, 0.0, 1.0)); }
}  // namespace

VmcBlend vmc_blendshapes(const model::Params& p, bool mirror) {
  VmcBlend b;
  const float close = unit(p[model::kLipClosing]);
  const float raise = unit(p[model::kLipRaising]);
  b.values[0] = {"jawOpen", unit(p[model::kJawOpening])};
  b.values[1] = {"jawForward", unit(p[model::kJawAdvance])};
  b.values[2] = {"mouthPucker", unit(p[model::kLipProtrusion])};
  b.values[3] = {"mouthFunnel", unit(p[model::kLipProtrusion] * (1.0 - close))};
  b.values[4] = {"mouthClose", close};
  // The model is symmetric: both sides get the same value; the names still swap so a future
  // asymmetric parameter is mirrored correctly.
  b.values[5] = {mirror ? "mouthUpperUpRight" : "mouthUpperUpLeft", raise};
  b.values[6] = {mirror ? "mouthUpperUpLeft" : "mouthUpperUpRight", raise};
  return b;
}

void vmc_head_pose(const Eigen::Isometry3d& camera_from_head, bool mirror, Eigen::Vector3f* pos,
                   Eigen::Vector4f* quat_xyzw) {
  // Facing the camera: head +x → camera −z, head +y (speaker's left) → camera +x, head +z → −y.
  Eigen::Matrix3d facing;
  facing.col(0) = Eigen::Vector3d(0, 0, -1);
  facing.col(1) = Eigen::Vector3d(1, 0, 0);
  facing.col(2) = Eigen::Vector3d(0, -1, 0);
  const Eigen::Matrix3d rel = camera_from_head.rotation() * facing.transpose();  // camera axes
  // Camera (x right, y down, z forward) → Unity (x right, y up, z forward): flip y; mirror
  // also flips x. Conjugating by a reflection keeps a proper rotation.
  const Eigen::Vector3d s(mirror ? -1 : 1, -1, 1);
  const Eigen::Matrix3d M = s.asDiagonal();
  const Eigen::Quaterniond q(M * rel * M);
  const Eigen::Vector3d t = M * camera_from_head.translation() / 1000.0;
  *pos = t.cast<float>();
  *quat_xyzw = Eigen::Vector4f(float(q.x()), float(q.y()), float(q.z()), float(q.w()));
}

VmcSender::VmcSender() = default;
VmcSender::~VmcSender() {
  if (address_) lo_address_free(static_cast<lo_address>(address_));
}

base::Status VmcSender::open(const std::string& host_port, bool mirror) {
  std::string host = "127.0.0.1", port = host_port;
  if (const size_t c = host_port.rfind(':'); c != std::string::npos) {
    if (c > 0) host = host_port.substr(0, c);
    port = host_port.substr(c + 1);
  }
  const bool digits =
      !port.empty() && port.size() <= 5 &&
      std::all_of(port.begin(), port.end(), [](char ch) { return ch >= '0' && ch <= '9'; });
  if (!digits || std::stoi(port) < 1 || std::stoi(port) > 65535)
    return base::Status::Error(base::Status::kBadInput,
                                  "--osc " + host_port + ": expected HOST:PORT (port 1..65535)");
  if (address_) lo_address_free(static_cast<lo_address>(address_));
  address_ = lo_address_new(host.c_str(), port.c_str());
  if (!address_)
    return base::Status::Error(base::Status::kBadInput,
                                  "--osc " + host_port + ": cannot make an OSC address");
  mirror_ = mirror;
  return base::Status::Ok();
}

bool VmcSender::send(const TrackResult& r) {
  if (!address_) return false;
  if (!have_t0_) have_t0_ = true, t0_us_ = r.timestamp_us;
  lo_bundle b = lo_bundle_new(LO_TT_IMMEDIATE);
  const VmcBlend blend = vmc_blendshapes(r.params, mirror_);
  for (const auto& [name, value] : blend.values) {
    lo_message m = lo_message_new();
    lo_message_add_string(m, name);
    lo_message_add_float(m, value);
    lo_bundle_add_message(b, "/VMC/Ext/Blend/Val", m);
  }
  lo_bundle_add_message(b, "/VMC/Ext/Blend/Apply", lo_message_new());
  Eigen::Vector3f pos;
  Eigen::Vector4f q;
  vmc_head_pose(r.camera_from_head, mirror_, &pos, &q);
  lo_message head = lo_message_new();
  lo_message_add_string(head, "Head");
  for (int i = 0; i < 3; ++i) lo_message_add_float(head, pos[i]);
  for (int i = 0; i < 4; ++i) lo_message_add_float(head, q[i]);
  lo_bundle_add_message(b, "/VMC/Ext/Bone/Pos", head);
  lo_message ok = lo_message_new();
  lo_message_add_int32(ok, 1);
  lo_bundle_add_message(b, "/VMC/Ext/OK", ok);
  lo_message t = lo_message_new();
  lo_message_add_float(t, float(double(r.timestamp_us - t0_us_) * 1e-6));
  lo_bundle_add_message(b, "/VMC/Ext/T", t);
  const bool good = lo_send_bundle(static_cast<lo_address>(address_), b) >= 0;
  lo_bundle_free_recursive(b);
  good ? ++sent_ : ++failed_;
  return good;
}

}  // namespace mother::tracker
