// tracker/vmc.hpp — puppeteering other avatar apps: VMC protocol over OSC/UDP (liblo).
//
//   tracker::VmcSender vmc;
//   base::Status s = vmc.open("127.0.0.1:39539", /*mirror=*/false);  // VSeeFace's default
//   vmc.send(result);   // one bundle per frame
//
// Each bundle holds, in order: /VMC/Ext/Blend/Val (s name, f value) for the seven ARKit names
// below, /VMC/Ext/Blend/Apply, /VMC/Ext/Bone/Pos (s "Head", f px py pz, f qx qy qz qw),
// /VMC/Ext/OK (i 1) and /VMC/Ext/T (f seconds since the first frame).
// Blendshapes (0–1) from the parameters (corpus SDs; ±3 SDs span the corpus): jawOpen = jaw
// opening / 3, jawForward = jaw advance / 3, mouthPucker = protrusion / 3, mouthFunnel = the
// protrusion that the lips keep open (protrusion · (1 − mouthClose)) / 3, mouthClose = lip
// closing / 3, mouthUpperUpLeft/Right = lip raising / 3; all clamped to [0, 1].
// Head: Unity's left-handed axes (x right, y up, z away from the camera), metres; the rotation
// is the head's rotation relative to facing the camera squarely (head +x toward the camera,
// +z up), so a speaker looking into the lens gives the identity quaternion.
// `mirror`: the avatar is the speaker's mirror image — x is negated (position and rotation)
// and Left/Right blendshape names are swapped.
//
// Pitfalls: UDP: send never blocks and errors are counted, not fatal (a receiver that is not
// running is normal). Names are case-sensitive (ARKit's).
// Threads: a VmcSender (its OSC socket) is used by one thread at a time.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <string>
#include <utility>

#include "base/status.hpp"
#include "tracker/result.hpp"

namespace mother::tracker {

struct VmcBlend {
  std::array<std::pair<const char*, float>, 7> values;  // in bundle order
};

// The ARKit blendshape values for these parameters (mirror swaps Left/Right names).
VmcBlend vmc_blendshapes(const model::Params& p, bool mirror);

// Head pose in Unity's convention (see above): position in metres, quaternion (x, y, z, w).
void vmc_head_pose(const Eigen::Isometry3d& camera_from_head, bool mirror, Eigen::Vector3f* pos,
                   Eigen::Vector4f* quat_xyzw);

class VmcSender {
 public:
  VmcSender();
  ~VmcSender();
  VmcSender(const VmcSender&) = delete;
  VmcSender& operator=(const VmcSender&) = delete;

  // "HOST:PORT" (or ":PORT", "PORT": host 127.0.0.1). kBadInput on a malformed address.
  base::Status open(const std::string& host_port, bool mirror);
  bool send(const TrackResult& r);  // false when liblo failed to send (counted)
  uint64_t sent() const { return sent_; }
  uint64_t failed() const { return failed_; }

 private:
  void* address_ = nullptr;  // lo_address
  bool mirror_ = false;
  bool have_t0_ = false;
  int64_t t0_us_ = 0;
  uint64_t sent_ = 0, failed_ = 0;
};

}  // namespace mother::tracker
