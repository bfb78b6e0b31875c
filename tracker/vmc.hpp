// tracker/vmc.hpp — puppeteering other avatar apps: VMC protocol over OSC/UDP (liblo).
//
//   tracker::VmcSender vmc;
//   base::Status s = vmc.open("127.0.0.1:39539", /*mirror=*/false);  // VSeeFace's default
//   vmc.send(result);   // one bundle per frame
//
// Each bundle holds, in order: /VMC/Ext/Blend/Val (s name, f value) for the kVmcBlendshapes
// ARKit names of the table below, /VMC/Ext/Blend/Apply, /VMC/Ext/Bone/Pos (s "Head", f px py pz,
// f qx qy qz qw), /VMC/Ext/OK (i 1) and /VMC/Ext/T (f seconds since the first frame).
//
// Blendshapes (0–1) from the parameters (corpus SDs; ±3 SDs span the corpus): pos(v) =
// clamp(v / 3, 0, 1), neg(v) = clamp(−v / 3, 0, 1), so +3 SD (or −3 SD) is the full shape and a
// parameter's two signs drive two opposite shapes. The "moves" column, what each choice rests
// on: the truth-derived corpus model's displacement per +1 SD (tests/speech/data/model.yaml;
// the tracker tests build the same model).
//
//   | # | ARKit name              | value                           | moves per +1 SD            |
//   |---|-------------------------|---------------------------------|----------------------------|
//   | 0 | jawOpen                 | pos(jaw_opening)                | lower incisors 3.8 mm down |
//   | 1 | jawForward              | pos(jaw_advance)                | lower incisors 0.3 mm fwd  |
//   | 2 | mouthPucker             | pos(lip_protrusion)             | lips 4 mm forward, mouth   |
//   |   |                         |                                 | 7 mm narrower              |
//   | 3 | mouthFunnel             | pos(lip_protrusion ·            | (the protrusion the lips   |
//   |   |                         |     (1 − mouthClose))           | keep open: [u], not [p])   |
//   | 4 | mouthClose              | pos(lip_closing)                | lower inner lip 1.8 mm up, |
//   |   |                         |                                 | gap 2.2 mm smaller         |
//   | 5 | mouthUpperUpLeft        | pos(lip_raising)                | upper inner lip 0.8 mm up  |
//   | 6 | mouthUpperUpRight       | pos(lip_raising)                |                            |
//   | 7 | mouthStretchLeft        | neg(lip_protrusion)             | (−1 SD: corners 3.6 mm out |
//   | 8 | mouthStretchRight       | neg(lip_protrusion)             |  and 3.3 mm back: [i])     |
//   | 9 | mouthLowerDownLeft      | neg(lip_closing)                | (−1 SD: lower lip 1.8 mm   |
//   |10 | mouthLowerDownRight     | neg(lip_closing)                |  down, beyond the jaw)     |
//   |11 | mouthRollLower          | pos(lip_raising)                | lower lip 0.6 mm back and  |
//   |   |                         |                                 | up, under the incisors [f] |
//   |12 | mouthShrugLower         | neg(lip_raising)                | (−1 SD: lower lip 0.6 mm   |
//   |   |                         |                                 |  forward, upper 0.8 mm     |
//   |   |                         |                                 |  down: the [p]s, −2 SD)    |
//
// The bundle is in the table's order; its first seven are earlier versions' bundle, unchanged.
// Both sides of a Left/Right pair get the same value (the model is symmetric).
// Not sent, and why: mouthSmile* (the corners rise only 1 mm per SD of spreading, against
// 3.6 mm outward: mouthStretch carries it; a smile is an expression the corpus never has),
// mouthFrown* (the corners' 2 mm drop per SD of opening is jawOpen's own), mouthDimple* (the
// corners' backward part of spreading, in mouthStretch), mouthPress* (lips pressed beyond
// contact: the model closes the corpus's [p]s to −0.15..0.16 mm and no further — no
// compression to show), mouthRollUpper (no parameter turns the upper lip in; lip_raising lifts
// it), mouthShrugUpper (the upper lip's forward motion is the protrusion, mouthPucker),
// mouthLeft/Right, jawLeft/Right (the model is symmetric: no lateral parameter), cheekPuff
// (the pharyngeal parameter moves the corners and cheeks 0.5 mm per SD: too little, and not a
// puff — pharyngeal drives no blendshape), the jaw's retraction (negative jaw_advance: ARKit
// has jawForward only), and the eyes, brows, nose and tongue (no parameter).
// Names: Apple's ARFaceAnchor.BlendShapeLocation constants as written in Swift (mouthStretchLeft;
// its raw strings are "mouthStretch_L"), as earlier versions sent them.
//
// Head: Unity's left-handed axes (x right, y up, z away from the camera), metres; the rotation
// is the head's rotation relative to facing the camera squarely (head +x toward the camera,
// +z up), so a speaker looking into the lens gives the identity quaternion.
// `mirror`: the avatar is the speaker's mirror image — x is negated (position and rotation)
// and Left/Right blendshape names are swapped (the speaker's left drives the avatar's right).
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

inline constexpr int kVmcBlendshapes = 13;

struct VmcBlend {
  std::array<std::pair<const char*, float>, kVmcBlendshapes> values;  // in bundle order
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
