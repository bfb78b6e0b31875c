#include "tracker/vmc.hpp"

#include <lo/lo.h>

#include <algorithm>
#include <cassert>

namespace mother::tracker {

namespace {
// pos() and neg() of vmc.hpp's table: one sign of a parameter, 3 SDs = the full shape.
float pos(double v) { return float(std::clamp(v / 3.0, 0.0, 1.0)); }
float neg(double v) { return pos(-v); }
}  // namespace

VmcBlend vmc_blendshapes(const model::Params& p, bool mirror) {
  VmcBlend b;
  const double protrusion = p[model::kLipProtrusion], closing = p[model::kLipClosing];
  const double raising = p[model::kLipRaising];
  const float close = pos(closing);
  size_t i = 0;
  auto put = [&](const char* name, float v) { b.values[i++] = {name, v}; };
  // A symmetric pair: the model has no left/right parameter, so both get v; the names still
  // swap with `mirror`, so the pair stays right if a parameter ever differs between the sides.
  auto pair = [&](const char* left, const char* right, float v) {
    put(mirror ? right : left, v);
    put(mirror ? left : right, v);
  };
  put("jawOpen", pos(p[model::kJawOpening]));
  put("jawForward", pos(p[model::kJawAdvance]));
  put("mouthPucker", pos(protrusion));
  put("mouthFunnel", pos(protrusion * (1.0 - close)));
  put("mouthClose", close);
  pair("mouthUpperUpLeft", "mouthUpperUpRight", pos(raising));
  pair("mouthStretchLeft", "mouthStretchRight", neg(protrusion));
  pair("mouthLowerDownLeft", "mouthLowerDownRight", neg(closing));
  put("mouthRollLower", pos(raising));
  put("mouthShrugLower", neg(raising));
  assert(i == b.values.size());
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
