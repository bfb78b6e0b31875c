// sim/webcam_yaml.hpp — reads a scene's `camera:`, `room:`, `gloss:`, `paper:` and `occluder:`
// blocks (what sim/scene.cpp delegates to; the keys are documented in sim/scene.hpp).
//
//   std::string key, what;
//   if (!sim::apply_camera_preset(root, &scene.rig, &key, &what)) throw KeyError(key, what);
//   ... parse rig, sensor ...                     // explicit sensor keys override the preset
//   if (!sim::parse_camera_blocks(root, &scene.rig, &scene.occluder, &key, &what)) ...
//
// Two steps because the preset sets defaults other blocks may override (sensor.jpeg_quality),
// while camera.jpeg_quality / camera.format, given explicitly, override sensor.*.
// No camera block: the `webcam` preset. `camera: {preset: clean}`: today's pipeline, bit for bit
// (room, gloss and paper off too, unless their own blocks turn them on).
// Errors: *key is the dotted key ("camera.gain"), *what what is wrong ("20 not in 1..16");
// NaN and out-of-range numbers, unknown keys and wrong types are refused.
// Pitfalls: call apply_camera_preset before parsing the rig's and sensor's keys and
// parse_camera_blocks after them, or the preset overrides what the scene set.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>

#include "sim/occluder.hpp"
#include "sim/rig.hpp"

namespace mother::sim {

bool apply_camera_preset(const YAML::Node& root, Rig* rig, std::string* key, std::string* what);
bool parse_camera_blocks(const YAML::Node& root, Rig* rig, OccluderOptions* occluder,
                         std::string* key, std::string* what);

}  // namespace mother::sim
