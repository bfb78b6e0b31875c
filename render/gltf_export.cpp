#include "render/gltf_export.hpp"

#include <tiny_gltf.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "render/avatar_face.hpp"
#include "render/blend.hpp"
#include "render/face_mesh.hpp"
#include "render/parts.hpp"

namespace mother::render {
namespace {

using base::Status;
using Vec3s = std::vector<Eigen::Vector3f>;

// P: head axes → glTF axes (X = y, Y = z, Z = x).
Eigen::Matrix3d axes() {
  Eigen::Matrix3d P;
  P << 0, 1, 0, 0, 0, 1, 1, 0, 0;
  return P;
}

Eigen::Vector3f to_gltf(const Eigen::Vector3f& v_in_head) {
  return Eigen::Vector3f(v_in_head.y(), v_in_head.z(), v_in_head.x()) * 1e-3f;
}

// sRGB 0–255 (BGR order) → linear RGBA, as baseColorFactor wants.
std::vector<double> linear_rgba(const Eigen::Vector3f& bgr) {
  auto lin = [](double c) {
    c = std::clamp(c / 255.0, 0.0, 1.0);
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
  };
  return {lin(bgr[2]), lin(bgr[1]), lin(bgr[0]), 1.0};
}

// Area-weighted vertex normals (glTF axes, unit; forward where no triangle touches a vertex).
Vec3s vertex_normals(const Vec3s& v, const std::vector<std::array<int, 3>>& tris) {
  std::vector<Eigen::Vector3d> acc(v.size(), Eigen::Vector3d::Zero());
  for (const auto& t : tris) {
    const Eigen::Vector3d a = v[size_t(t[0])].cast<double>(), b = v[size_t(t[1])].cast<double>(),
                          c = v[size_t(t[2])].cast<double>();
    const Eigen::Vector3d n = (b - a).cross(c - a);
    for (int k : t) acc[size_t(k)] += n;
  }
  Vec3s out(v.size());
  for (size_t i = 0; i < v.size(); ++i) {
    const double len = acc[i].norm();
    out[i] = len > 1e-30 ? (acc[i] / len).cast<float>() : Eigen::Vector3f(0, 0, 1);
  }
  return out;
}

// The glTF document and its one binary buffer, filled view by view.
class Builder {
 public:
  Builder() {
    m_.asset.version = "2.0";
    m_.asset.generator = "mother export (tinygltf)";
    m_.buffers.emplace_back();
  }

  int view(const void* data, size_t bytes, int target) {
    std::vector<unsigned char>& b = m_.buffers[0].data;
    while (b.size() % 4) b.push_back(0);
    tinygltf::BufferView bv;
    bv.buffer = 0;
    bv.byteOffset = b.size();
    bv.byteLength = bytes;
    bv.target = target;
    const auto* p = static_cast<const unsigned char*>(data);
    b.insert(b.end(), p, p + bytes);
    m_.bufferViews.push_back(bv);
    return int(m_.bufferViews.size()) - 1;
  }

  // A float accessor of `comps` components per element (2, 3, 4 or 1); min/max when asked.
  int floats(const std::vector<float>& x, int comps, int target, bool minmax) {
    tinygltf::Accessor a;
    a.bufferView = view(x.data(), x.size() * sizeof(float), target);
    a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    a.count = x.size() / size_t(comps);
    a.type = comps == 1   ? TINYGLTF_TYPE_SCALAR
             : comps == 2 ? TINYGLTF_TYPE_VEC2
             : comps == 3 ? TINYGLTF_TYPE_VEC3
                          : TINYGLTF_TYPE_VEC4;
    if (minmax) {
      a.minValues.assign(size_t(comps), 1e300);
      a.maxValues.assign(size_t(comps), -1e300);
      for (size_t i = 0; i < x.size(); ++i) {
        const size_t c = i % size_t(comps);
        a.minValues[c] = std::min(a.minValues[c], double(x[i]));
        a.maxValues[c] = std::max(a.maxValues[c], double(x[i]));
      }
    }
    m_.accessors.push_back(a);
    return int(m_.accessors.size()) - 1;
  }

  int vec3(const Vec3s& v, bool minmax) {
    std::vector<float> x;
    x.reserve(3 * v.size());
    for (const auto& p : v) x.insert(x.end(), {p.x(), p.y(), p.z()});
    return floats(x, 3, TINYGLTF_TARGET_ARRAY_BUFFER, minmax);
  }

  int indices(const std::vector<std::array<int, 3>>& tris, int vertex_count) {
    tinygltf::Accessor a;
    a.type = TINYGLTF_TYPE_SCALAR;
    a.count = tris.size() * 3;
    if (vertex_count < 65535) {  // 65535 is the primitive-restart value
      std::vector<uint16_t> x;
      for (const auto& t : tris)
        for (int k : t) x.push_back(uint16_t(k));
      a.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
      a.bufferView = view(x.data(), x.size() * 2, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    } else {
      std::vector<uint32_t> x;
      for (const auto& t : tris)
        for (int k : t) x.push_back(uint32_t(k));
      a.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
      a.bufferView = view(x.data(), x.size() * 4, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    }
    m_.accessors.push_back(a);
    return int(m_.accessors.size()) - 1;
  }

  int material(const std::string& name, const std::vector<double>& rgba, int texture,
               float roughness) {
    tinygltf::Material mat;
    mat.name = name;
    mat.pbrMetallicRoughness.baseColorFactor = rgba;
    mat.pbrMetallicRoughness.baseColorTexture.index = texture;
    mat.pbrMetallicRoughness.metallicFactor = 0;
    mat.pbrMetallicRoughness.roughnessFactor = roughness;
    mat.doubleSided = true;  // the half face and the parts are open surfaces
    m_.materials.push_back(mat);
    return int(m_.materials.size()) - 1;
  }

  tinygltf::Model& model() { return m_; }

 private:
  tinygltf::Model m_;
};

// Positions, normals and the six morph targets (positions and normals) of one vertex set.
struct VertexSet {
  int position = -1, normal = -1;
  std::array<int, model::kParams> target{}, target_normal{};
};

VertexSet add_vertices(Builder* b, const Vec3s& rest_in_head,
                       const std::array<Vec3s, model::kParams>& delta_in_head,
                       const std::vector<std::array<int, 3>>& tris) {
  Vec3s v(rest_in_head.size());
  for (size_t i = 0; i < v.size(); ++i) v[i] = to_gltf(rest_in_head[i]);
  VertexSet s;
  s.position = b->vec3(v, true);
  const Vec3s n0 = vertex_normals(v, tris);
  s.normal = b->vec3(n0, false);
  for (int k = 0; k < model::kParams; ++k) {
    Vec3s d(v.size()), vk(v.size());
    for (size_t i = 0; i < v.size(); ++i) {
      d[i] = to_gltf(delta_in_head[size_t(k)][i]);
      vk[i] = v[i] + d[i];
    }
    s.target[size_t(k)] = b->vec3(d, true);  // morph-target POSITION needs min/max
    // The normals' change at parameter k = 1, so that shading follows an opening mouth
    // (renderers blend and renormalise them; linear like the positions, exact at 0 and 1).
    Vec3s dn = vertex_normals(vk, tris);
    for (size_t i = 0; i < v.size(); ++i) dn[i] -= n0[i];
    s.target_normal[size_t(k)] = b->vec3(dn, false);
  }
  return s;
}

tinygltf::Primitive primitive(const VertexSet& s, int indices, int material, int texcoord) {
  tinygltf::Primitive p;
  p.attributes["POSITION"] = s.position;
  p.attributes["NORMAL"] = s.normal;
  if (texcoord >= 0) p.attributes["TEXCOORD_0"] = texcoord;
  p.indices = indices;
  p.material = material;
  p.mode = TINYGLTF_MODE_TRIANGLES;
  for (int k = 0; k < model::kParams; ++k)
    p.targets.push_back(
        {{"POSITION", s.target[size_t(k)]}, {"NORMAL", s.target_normal[size_t(k)]}});
  return p;
}

bool degenerate(const std::array<int, 3>& t) {
  return t[0] == t[1] || t[1] == t[2] || t[0] == t[2];
}

// The neutral texture's atlas (PNG) and, per face triangle, the crop it takes (0 direct,
// 1 mirror, -1 left out); uv[view] per vertex in atlas coordinates (0 where not projected).
struct Atlas {
  std::vector<uint8_t> png;
  std::vector<int> triangle_view;
  std::array<std::vector<float>, 2> uv;
};

Status make_atlas(const Texture& tx, const FaceMesh& mesh, GltfExportReport* rep, Atlas* out) {
  cv::Mat crop[2];
  for (int v = 0; v < 2; ++v) {
    const cv::Mat& src = tx.views[size_t(v)].bgr;
    cv::copyMakeBorder(src.empty() ? cv::Mat(2, 2, CV_8UC3, cv::Scalar::all(0)) : src, crop[v], 1,
                       1, 1, 1, cv::BORDER_REPLICATE);
  }
  cv::Mat atlas(std::max(crop[0].rows, crop[1].rows), crop[0].cols + crop[1].cols, CV_8UC3,
                cv::Scalar::all(0));
  crop[0].copyTo(atlas(cv::Rect(0, 0, crop[0].cols, crop[0].rows)));
  crop[1].copyTo(atlas(cv::Rect(crop[0].cols, 0, crop[1].cols, crop[1].rows)));
  // Power-of-two sides (replicated edges), so that every viewer can mipmap it (WebGL 1 cannot
  // otherwise; the validator notes non-power-of-two images).
  auto pow2 = [](int n) {
    int p = 1;
    while (p < n) p *= 2;
    return p;
  };
  cv::copyMakeBorder(atlas, atlas, 0, pow2(atlas.rows) - atlas.rows, 0,
                     pow2(atlas.cols) - atlas.cols, cv::BORDER_REPLICATE);
  if (!cv::imencode(".png", atlas, out->png))
    return Status::Error(Status::kUnsupported, "texture atlas: PNG encoding failed");
  const float W = float(atlas.cols), H = float(atlas.rows);
  const float xoff[2] = {1.f, float(crop[0].cols) + 1.f};
  const int V = mesh.vertex_count();
  auto projected = [&](int view, int vi) {
    const ViewTexture& vt = tx.views[size_t(view)];
    return size_t(vi) < vt.uv.size() && vt.uv[size_t(vi)].allFinite();
  };
  for (int view = 0; view < 2; ++view) {
    out->uv[size_t(view)].assign(size_t(2 * V), 0.f);
    for (int i = 0; i < V; ++i) {
      if (!projected(view, i)) continue;
      const Eigen::Vector2f p = tx.views[size_t(view)].uv[size_t(i)];
      // Pixel centres at integers (render/texture.hpp), texel centres at (i + 0.5) / W.
      out->uv[size_t(view)][size_t(2 * i)] = (p.x() + xoff[view] + 0.5f) / W;
      out->uv[size_t(view)][size_t(2 * i + 1)] = (p.y() + 1.f + 0.5f) / H;
    }
  }
  const int T = int(mesh.triangles.size());
  out->triangle_view.assign(size_t(T), -1);
  for (int t = 0; t < T; ++t) {
    const auto& tri = mesh.triangles[size_t(t)];
    auto all_projected = [&](int view) {
      return projected(view, tri[0]) && projected(view, tri[1]) && projected(view, tri[2]);
    };
    auto seen = [&](int view) {
      const auto& s = tx.views[size_t(view)].triangle_seen;
      return size_t(t) < s.size() && s[size_t(t)] && all_projected(view);
    };
    int& tv = out->triangle_view[size_t(t)];
    if (degenerate(tri)) {
      ++rep->triangles_left_out;
    } else if (seen(0)) {
      tv = 0, ++rep->triangles_direct;
    } else if (seen(1)) {
      tv = 1, ++rep->triangles_mirror;
    } else if (all_projected(0) || all_projected(1)) {
      tv = all_projected(0) ? 0 : 1, ++rep->triangles_unseen;
    } else {
      ++rep->triangles_left_out;
    }
  }
  return Status::Ok();
}

// Morph targets and linearisation error of the mouth parts (head frame, mm).
struct PartTargets {
  std::array<std::array<Vec3s, model::kParams>, 3> delta;
  double max_error_mm = 0;
};

PartTargets part_targets(const model::FaceModel& model, const FaceMesh& mesh,
                         const MouthParts& rest) {
  PartTargets out;
  MouthParts posed = rest;
  std::vector<Eigen::Vector3f> face;
  auto pose = [&](const model::Params& p) {
    mesh.vertices(p, &face);
    posed.pose(model, p, face);
  };
  for (int k = 0; k < model::kParams; ++k) {
    model::Params p = model::Params::Zero();
    p[k] = 1;
    pose(p);
    for (size_t j = 0; j < 3; ++j) {
      const Part& a = *posed.all()[j];
      const Part& r = *rest.all()[j];
      out.delta[j][size_t(k)].resize(r.vertices.size());
      for (size_t i = 0; i < r.vertices.size(); ++i)
        out.delta[j][size_t(k)][i] = a.vertices[i] - r.vertices[i];
    }
  }
  for (int k = 0; k < model::kParams; ++k)
    for (double s : {-3.0, 3.0}) {
      model::Params p = model::Params::Zero();
      p[k] = s;
      pose(p);
      for (size_t j = 0; j < 3; ++j) {
        const Part& a = *posed.all()[j];
        const Part& r = *rest.all()[j];
        for (size_t i = 0; i < r.vertices.size(); ++i) {
          const Eigen::Vector3f lin = r.vertices[i] + float(s) * out.delta[j][size_t(k)][i];
          out.max_error_mm = std::max(out.max_error_mm, double((a.vertices[i] - lin).norm()));
        }
      }
    }
  return out;
}

Status add_animation(Builder* b, const std::vector<GltfKeyframe>& keys, GltfExportReport* rep) {
  for (size_t i = 0; i < keys.size(); ++i) {
    const GltfKeyframe& k = keys[i];
    if (!std::isfinite(k.time_s) || !k.params.allFinite() ||
        !k.camera_from_head.matrix().allFinite())
      return Status::Error(Status::kBadInput,
                           "keyframe " + std::to_string(i) + ": not a finite time/params/pose");
    if (i > 0 && !(k.time_s > keys[i - 1].time_s))
      return Status::Error(Status::kBadInput, "keyframe " + std::to_string(i) + ": time " +
                                                  std::to_string(k.time_s) +
                                                  " s does not follow the previous one's " +
                                                  std::to_string(keys[i - 1].time_s) + " s");
  }
  const Eigen::Matrix3d P = axes();
  const Eigen::Isometry3d ref_from_camera = keys[0].camera_from_head.inverse();
  std::vector<float> times, weights, rot, trans;
  Eigen::Quaterniond prev = Eigen::Quaterniond::Identity();
  for (size_t i = 0; i < keys.size(); ++i) {
    const GltfKeyframe& k = keys[i];
    times.push_back(float(k.time_s - keys[0].time_s));
    for (int j = 0; j < model::kParams; ++j) weights.push_back(float(k.params[j]));
    const Eigen::Isometry3d ref_from_head = ref_from_camera * k.camera_from_head;
    Eigen::Quaterniond q(P * ref_from_head.rotation() * P.transpose());
    q.normalize();
    if (i > 0 && q.dot(prev) < 0) q.coeffs() = -q.coeffs();  // the short way between keys
    prev = q;
    rot.insert(rot.end(), {float(q.x()), float(q.y()), float(q.z()), float(q.w())});
    const Eigen::Vector3d t = P * ref_from_head.translation() * 1e-3;
    trans.insert(trans.end(), {float(t.x()), float(t.y()), float(t.z())});
  }
  tinygltf::Animation anim;
  anim.name = "track";
  const int input = b->floats(times, 1, 0, true);  // sampler inputs need min/max
  const std::pair<const char*, int> outs[3] = {{"weights", b->floats(weights, 1, 0, false)},
                                               {"rotation", b->floats(rot, 4, 0, false)},
                                               {"translation", b->floats(trans, 3, 0, false)}};
  for (const auto& [path, output] : outs) {
    tinygltf::AnimationSampler s;
    s.input = input;
    s.output = output;
    s.interpolation = "LINEAR";
    anim.samplers.push_back(s);
    tinygltf::AnimationChannel c;
    c.sampler = int(anim.samplers.size()) - 1;
    c.target_node = 0;
    c.target_path = path;
    anim.channels.push_back(c);
  }
  b->model().animations.push_back(anim);
  rep->keyframes = int(keys.size());
  rep->duration_s = times.back();
  return Status::Ok();
}

}  // namespace

bool GltfExportOptions::check(std::string* why) const {
  if (!(roughness >= 0 && roughness <= 1)) {
    if (why) *why = "roughness must be in 0..1";
    return false;
  }
  return true;
}

Eigen::Vector3f gltf_from_head_point(const Eigen::Vector3d& x_in_head) {
  return to_gltf(x_in_head.cast<float>());
}

Status build_glb(const model::FaceModel& model, const TextureSet* textures,
                 const std::vector<GltfKeyframe>& keyframes, const GltfExportOptions& options,
                 std::vector<uint8_t>* glb, GltfExportReport* report) {
  std::string why;
  if (!options.check(&why)) return Status::Error(Status::kBadInput, "export options: " + why);
  GltfExportReport rep;
  // The avatar face (render/avatar_face.hpp: the half mirrored, seam notches closed, beads
  // inpainted, make-up recoloured) or the half as measured. The full mesh keeps the half's
  // vertex indices first, so the mouth parts and the blending read it as they read the half.
  const FaceMesh half = FaceMesh::from_model(model);
  AvatarFace full;
  const TextureSet empty;
  if (options.avatar_face) {
    if (Status s = build_avatar_face(model, half, textures ? *textures : empty, {}, &full); !s.ok())
      return s;
    if (textures) textures = &full.textures;
  }
  const FaceMesh& mesh = options.avatar_face ? full.mesh : half;
  const int V = mesh.vertex_count();
  rep.face_vertices = V;
  rep.avatar_face = options.avatar_face;
  Builder b;
  tinygltf::Model& m = b.model();

  // ---- face: rest vertices and the exact linear targets (columns of the vertex basis)
  Vec3s rest(static_cast<size_t>(V));
  std::array<Vec3s, model::kParams> delta;
  for (int i = 0; i < V; ++i) rest[size_t(i)] = mesh.vertex_mean.segment<3>(3 * i).cast<float>();
  for (int k = 0; k < model::kParams; ++k) {
    delta[size_t(k)].resize(size_t(V));
    for (int i = 0; i < V; ++i)
      delta[size_t(k)][size_t(i)] = mesh.vertex_basis.block<3, 1>(3 * i, k).cast<float>();
  }
  std::vector<std::array<int, 3>> kept;
  for (const auto& t : mesh.triangles)
    if (!degenerate(t)) kept.push_back(t);
  const VertexSet face = add_vertices(&b, rest, delta, kept);

  tinygltf::Mesh gm;
  gm.name = "face";
  const bool textured = textures && !textures->textures.empty();
  rep.textured = textured;
  if (textured) {
    Atlas atlas;
    if (Status s = make_atlas(textures->textures[0], mesh, &rep, &atlas); !s.ok()) return s;
    tinygltf::Image img;
    img.name = "neutral_texture";
    img.mimeType = "image/png";
    img.bufferView = b.view(atlas.png.data(), atlas.png.size(), 0);
    m.images.push_back(img);
    tinygltf::Sampler smp;
    smp.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
    smp.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR;
    smp.wrapS = smp.wrapT = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
    m.samplers.push_back(smp);
    tinygltf::Texture tex;
    tex.source = 0;
    tex.sampler = 0;
    m.textures.push_back(tex);
    const int mat = b.material("face", {1, 1, 1, 1}, 0, options.roughness);
    for (int view = 0; view < 2; ++view) {
      std::vector<std::array<int, 3>> tris;
      for (size_t t = 0; t < mesh.triangles.size(); ++t)
        if (atlas.triangle_view[t] == view) tris.push_back(mesh.triangles[t]);
      rep.face_triangles += int(tris.size());
      if (tris.empty()) continue;
      const int uv = b.floats(atlas.uv[size_t(view)], 2, TINYGLTF_TARGET_ARRAY_BUFFER, false);
      gm.primitives.push_back(primitive(face, b.indices(tris, V), mat, uv));
    }
    if (textures->textures.size() > 1 && textures->k.size() >= textures->textures.size()) {
      std::vector<float> alpha;
      blend_weights(*textures, int(std::min<size_t>(5, textures->textures.size())), rest, &alpha);
      float sum = 0;
      for (float a : alpha) sum += a;
      rep.neutral_weight = sum > 0 ? alpha[0] / sum : 1;
    }
  } else {
    rep.triangles_left_out = int(mesh.triangles.size() - kept.size());
    rep.face_triangles = int(kept.size());
    const int mat =
        b.material("face", linear_rgba({150, 170, 215}), -1, options.roughness);  // flat skin
    gm.primitives.push_back(primitive(face, b.indices(kept, V), mat, -1));
  }

  // ---- mouth parts: one primitive per part and colour
  if (options.mouth_parts) {
    MouthParts parts = MouthParts::build(model, mesh);
    if (textured) parts.set_colours(textures->teeth_bgr, textures->gums_bgr, textures->mouth_bgr);
    const PartTargets pt = part_targets(model, mesh, parts);
    rep.lower_teeth_linear_error_mm = pt.max_error_mm;
    std::vector<std::pair<Eigen::Vector3f, int>> materials;  // colour → material
    const Eigen::Vector3f teeth = textured ? textures->teeth_bgr : default_teeth_bgr();
    const Eigen::Vector3f gums = textured ? textures->gums_bgr : default_gums_bgr();
    for (size_t j = 0; j < 3; ++j) {
      const Part& part = *parts.all()[j];
      std::vector<std::array<int, 3>> ptris;
      for (const auto& t : part.triangles)
        if (!degenerate(t)) ptris.push_back(t);
      if (ptris.empty()) continue;
      const VertexSet vs = add_vertices(&b, part.vertices, pt.delta[j], ptris);
      std::vector<std::pair<Eigen::Vector3f, std::vector<std::array<int, 3>>>> groups;
      for (size_t t = 0; t < part.triangles.size(); ++t) {
        if (degenerate(part.triangles[t])) continue;
        const Eigen::Vector3f& c = part.triangle_bgr[t];
        auto g = std::find_if(groups.begin(), groups.end(), [&](auto& x) { return x.first == c; });
        if (g == groups.end()) g = groups.insert(groups.end(), {c, {}});
        g->second.push_back(part.triangles[t]);
      }
      for (const auto& group : groups) {
        // Not a structured binding: clang 14 (the fuzz build) cannot capture one in a lambda.
        const Eigen::Vector3f& colour = group.first;
        const std::vector<std::array<int, 3>>& tris = group.second;
        auto mt = std::find_if(materials.begin(), materials.end(),
                               [&](auto& x) { return x.first == colour; });
        if (mt == materials.end()) {
          const std::string name = colour == teeth  ? "teeth"
                                   : colour == gums ? "gums"
                                   : j == 2         ? "inner_mouth"
                                                    : part.name;
          mt = materials.insert(materials.end(), {colour, b.material(name, linear_rgba(colour), -1,
                                                                     options.roughness)});
        }
        gm.primitives.push_back(
            primitive(vs, b.indices(tris, int(part.vertices.size())), mt->second, -1));
        rep.part_triangles += int(tris.size());
      }
    }
  }

  // ---- the names of the targets, neutral weights, the node and the scene
  tinygltf::Value::Array names;
  for (const std::string& n : model::parameter_names()) names.emplace_back(n);
  tinygltf::Value::Object extras;
  extras["targetNames"] = tinygltf::Value(std::move(names));
  gm.extras = tinygltf::Value(std::move(extras));
  gm.weights.assign(model::kParams, 0.0);
  m.meshes.push_back(gm);
  tinygltf::Node node;
  node.name = "head";
  node.mesh = 0;
  m.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.name = "mother";
  scene.nodes.push_back(0);
  m.scenes.push_back(scene);
  m.defaultScene = 0;
  if (!keyframes.empty())
    if (Status s = add_animation(&b, keyframes, &rep); !s.ok()) return s;

  std::vector<unsigned char>& data = m.buffers[0].data;
  while (data.size() % 4) data.push_back(0);
  tinygltf::TinyGLTF writer;
  std::ostringstream os;
  if (!writer.WriteGltfSceneToStream(&m, os, false, true))
    return Status::Error(Status::kUnsupported, "glTF serialisation failed");
  const std::string bytes = os.str();
  glb->assign(bytes.begin(), bytes.end());
  rep.bytes = glb->size();
  if (report) *report = rep;
  return Status::Ok();
}

Status export_glb(const model::FaceModel& model, const TextureSet* textures,
                  const std::vector<GltfKeyframe>& keyframes, const GltfExportOptions& options,
                  const std::string& path, GltfExportReport* report) {
  std::vector<uint8_t> glb;
  if (Status s = build_glb(model, textures, keyframes, options, &glb, report); !s.ok()) return s;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return Status::Errno(errno, path);
  const bool wrote = std::fwrite(glb.data(), 1, glb.size(), f) == glb.size();
  const int err = errno;
  if (std::fclose(f) != 0 || !wrote) return Status::Errno(wrote ? errno : err, path);
  return Status::Ok();
}

}  // namespace mother::render
