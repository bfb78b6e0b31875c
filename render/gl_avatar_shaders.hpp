// render/gl_avatar_shaders.hpp — internal to render/gl_avatar.cpp: the GLSL 3.30 programs of the
// avatar renderer (the textured face, the flat-coloured mouth parts and head shell, the 2D
// overlay). Attribute locations and uniform names are the contract with gl_avatar.cpp.
#pragma once

namespace mother::render::gl_shaders {

// The face: position + one (s·q, t·q, q, seen) per texture. Samplers are named one by one:
// GLSL 3.30 indexes sampler arrays with constant expressions only.
inline const char* const kFaceVs = R"(#version 330 core
layout(location = 0) in vec3 pos;
layout(location = 1) in vec4 a0;
layout(location = 2) in vec4 a1;
layout(location = 3) in vec4 a2;
layout(location = 4) in vec4 a3;
layout(location = 5) in vec4 a4;
layout(location = 6) in vec3 nrm;
uniform mat4 mvp;
out vec4 v0; out vec4 v1; out vec4 v2; out vec4 v3; out vec4 v4;
out vec3 n;
void main() {
  gl_Position = mvp * vec4(pos, 1.0);
  v0 = a0; v1 = a1; v2 = a2; v3 = a3; v4 = a4;
  n = nrm;
})";

inline const char* const kFaceFs = R"(#version 330 core
in vec4 v0; in vec4 v1; in vec4 v2; in vec4 v3; in vec4 v4;
in vec3 n;
uniform vec3 light_dir;  // towards the light, head frame, unit
uniform float light;     // the key light's share, 0 (unlit) .. 1
uniform float light_ref; // light_dir.x: a normal facing the camera (+x) keeps its colour
uniform sampler2D t0; uniform sampler2D t1; uniform sampler2D t2; uniform sampler2D t3;
uniform sampler2D t4;
uniform float alpha[5];
uniform int ntex;
out vec4 colour;
void acc(sampler2D s, vec4 a, float w, inout vec3 sum, inout float ws) {
  if (a.w > 0.5 && w > 0.0) {
    sum += w * textureLod(s, a.xy / a.z, 0.0).rgb;  // no mipmaps: bilinear, like the CPU
    ws += w;
  }
}
void main() {
  vec3 sum = vec3(0.0);
  float ws = 0.0;
  if (ntex > 0) acc(t0, v0, alpha[0], sum, ws);
  if (ntex > 1) acc(t1, v1, alpha[1], sum, ws);
  if (ntex > 2) acc(t2, v2, alpha[2], sum, ws);
  if (ntex > 3) acc(t3, v3, alpha[3], sum, ws);
  if (ntex > 4) acc(t4, v4, alpha[4], sum, ws);
  if (ws <= 0.0) discard;
  float shade = 1.0;
  if (light > 0.0) {
    float l = max(dot(normalize(n), light_dir), 0.0) / light_ref;
    shade = 1.0 - light + light * min(l, 1.25);
  }
  colour = vec4(min(shade * sum / ws, vec3(1.0)), 1.0);
})";

// Mouth parts: flat colour per triangle.
inline const char* const kFlatVs = R"(#version 330 core
layout(location = 0) in vec3 pos;
layout(location = 1) in vec3 rgb;
uniform mat4 mvp;
out vec3 c;
void main() { gl_Position = mvp * vec4(pos, 1.0); c = rgb; })";
inline const char* const kFlatFs = R"(#version 330 core
in vec3 c;
out vec4 colour;
void main() { colour = vec4(c, 1.0); })";

// 2D: overlay rectangles/lines (pixels, y down) and the camera panel's textured quad.
inline const char* const k2dVs = R"(#version 330 core
layout(location = 0) in vec2 px;
layout(location = 1) in vec4 rgba;
layout(location = 2) in vec2 uv;
uniform vec2 size;
out vec4 c; out vec2 st;
void main() {
  gl_Position = vec4(2.0 * px.x / size.x - 1.0, 1.0 - 2.0 * px.y / size.y, 0.0, 1.0);
  c = rgba; st = uv;
})";
inline const char* const k2dFs = R"(#version 330 core
in vec4 c; in vec2 st;
uniform sampler2D image;
uniform int textured;
out vec4 colour;
void main() { colour = textured != 0 ? vec4(texture(image, st).rgb, 1.0) : c; })";

}  // namespace mother::render::gl_shaders
