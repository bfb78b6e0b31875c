#include "render/texture.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <opencv2/imgcodecs.hpp>

#include "base/files.hpp"
#include "capture/decode.hpp"
#include "capture/recording.hpp"
#include "render/blend.hpp"
#include "render/parts.hpp"
#include "render/raster.hpp"

namespace mother::render {
namespace {

using base::Status;
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kSeenTolMm = 2.5f;  // a test point is hidden when something is this much nearer
constexpr float kMinCos = 0.08f;    // grazing triangles are not textured from that view
constexpr int kPad = 6;             // crop margin, pixels

// Depth buffer over a crop: nearest 1/z and who drew it (-1 none, 0 face, 1+p part p, with
// the part triangle in `tri`).
struct Buffer {
  int x0 = 0, y0 = 0, w = 0, h = 0;
  std::vector<float> iz;
  std::vector<int> who, tri;
  void reset(const cv::Rect& r) {
    x0 = r.x, y0 = r.y, w = r.width, h = r.height;
    iz.assign(size_t(w) * size_t(h), 0.f);
    who.assign(iz.size(), -1);
    tri.assign(iz.size(), -1);
  }
  void draw(const Eigen::Vector3f* xv, const Eigen::Vector2f* px, int id, int t) {
    if (xv[0].z() <= 1e-3f || xv[1].z() <= 1e-3f || xv[2].z() <= 1e-3f) return;
    const float a = 1 / xv[0].z(), b = 1 / xv[1].z(), c = 1 / xv[2].z();
    raster_triangle(px[0], px[1], px[2], ClipRect{x0, y0, x0 + w, y0 + h},
                    [&](int x, int y, float l0, float l1, float l2) {
                      const size_t k = size_t(y - y0) * size_t(w) + size_t(x - x0);
                      const float v = l0 * a + l1 * b + l2 * c;
                      if (v > iz[k]) iz[k] = v, who[k] = id, tri[k] = t;
                    });
  }
  // Visible within tolerance (outside the crop counts as hidden).
  bool visible(const Eigen::Vector2f& p, float z) const {
    const int x = int(std::lround(p.x())) - x0, y = int(std::lround(p.y())) - y0;
    if (x < 0 || y < 0 || x >= w || y >= h) return false;
    const float i = 1 / z;
    return iz[size_t(y) * size_t(w) + size_t(x)] <= i + kSeenTolMm * i * i;
  }
};

Eigen::Vector3f median_bgr(std::vector<Eigen::Vector3f>* px, const Eigen::Vector3f& fallback) {
  if (px->size() < 20) return fallback;
  Eigen::Vector3f m;
  for (int c = 0; c < 3; ++c) {
    std::vector<float> ch;
    ch.reserve(px->size());
    for (const auto& p : *px) ch.push_back(p[c]);
    std::nth_element(ch.begin(), ch.begin() + ch.size() / 2, ch.end());
    m[c] = ch[ch.size() / 2];
  }
  return m;
}

YAML::Node seq_floats(const float* v, size_t n) {
  YAML::Node s(YAML::NodeType::Sequence);
  for (size_t i = 0; i < n; ++i) s.push_back(v[i]);
  return s;
}

}  // namespace

std::string textures_dir(const std::string& model_path) {
  const std::filesystem::path p(model_path);
  return (p.parent_path() / (p.stem().string() + ".textures")).string();
}

std::vector<int> pick_extremes(const model::FaceModel& m, int count,
                               const std::vector<bool>& usable) {
  const int n = int(m.postures.size());
  auto ok = [&](int i) {
    return usable.empty() || (size_t(i) < usable.size() && usable[size_t(i)]);
  };
  int n_ok = 0;
  for (int i = 0; i < n; ++i) n_ok += ok(i);
  count = std::clamp(count, 0, n_ok);
  std::vector<std::vector<Eigen::Vector3f>> meshes(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    const Eigen::VectorXd x = m.shape(m.postures[size_t(i)].params);
    for (int p = 0; p < model::kPoints; ++p)
      meshes[size_t(i)].push_back(x.segment<3>(3 * p).cast<float>());
  }
  std::vector<Eigen::Vector3f> mean;
  for (int p = 0; p < model::kPoints; ++p) mean.push_back(m.mean.segment<3>(3 * p).cast<float>());
  std::vector<int> picks;
  if (count == 0) return picks;
  int first = -1;
  for (int i = 0; i < n; ++i)
    if (ok(i) && (first < 0 || mesh_distance(meshes[size_t(i)], mean) <
                                   mesh_distance(meshes[size_t(first)], mean)))
      first = i;
  picks.push_back(first);
  std::vector<double> dmin(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i)
    dmin[size_t(i)] = mesh_distance(meshes[size_t(i)], meshes[size_t(first)]);
  while (int(picks.size()) < count) {
    int best = -1;
    for (int i = 0; i < n; ++i)
      if (ok(i) && std::find(picks.begin(), picks.end(), i) == picks.end() &&
          (best < 0 || dmin[size_t(i)] > dmin[size_t(best)]))
        best = i;
    picks.push_back(best);
    for (int i = 0; i < n; ++i)
      dmin[size_t(i)] =
          std::min(dmin[size_t(i)], mesh_distance(meshes[size_t(i)], meshes[size_t(best)]));
  }
  return picks;
}

Status capture_textures(const model::FaceModel& m, const FaceMesh& mesh, const calib::Rig& rig,
                        const std::vector<CaptureFrame>& frames, TextureSet* set) {
  set->textures.clear();
  set->k.clear();
  set->blend_fit_error_mm = 0;
  MouthParts parts = MouthParts::build(m, mesh);
  const int V = mesh.vertex_count(), T = int(mesh.triangles.size());
  std::vector<Eigen::Vector3f> teeth_px, gum_px, mouth_px;
  for (size_t fi = 0; fi < frames.size(); ++fi) {
    const CaptureFrame& f = frames[fi];
    const std::string what = "texture frame " + std::to_string(fi);
    if (f.posture < 0 || f.posture >= int(m.postures.size()))
      return Status::Error(Status::kBadInput, what + ": posture index out of range");
    if (f.bgr.empty() || f.bgr.type() != CV_8UC3 || f.bgr.cols != rig.image_size.width ||
        f.bgr.rows != rig.image_size.height)
      return Status::Error(Status::kBadInput, what + ": needs a decoded frame of the rig's size");
    const model::PostureRecord& post = m.postures[size_t(f.posture)];
    Texture tx;
    tx.posture = post.name;
    tx.frame = post.frame;
    tx.params = post.params;
    tx.camera_from_head = f.camera_from_head.matrix();
    mesh.vertices(post.params, &tx.vertices);
    // Where the surface really was in this frame: the measured points, gaps from the model.
    model::PointSet pts = m.points(post.params);
    for (int i = 0; i < model::kPoints; ++i)
      if (f.points.valid[size_t(i)]) pts.set(i, f.points.x[size_t(i)]);
    const std::vector<Eigen::Vector3d> vd = model::mesh_vertices(m.topology, pts);
    std::vector<Eigen::Vector3f> v(static_cast<size_t>(V));
    for (int i = 0; i < V; ++i) v[size_t(i)] = vd[size_t(i)].cast<float>();
    parts.pose(m, post.params, v);
    for (int view = 0; view < 2; ++view) {
      const ViewCamera cam = ViewCamera::of(rig, view, f.camera_from_head);
      ViewTexture& vt = tx.views[size_t(view)];
      std::vector<Eigen::Vector3f> xv(static_cast<size_t>(V));
      std::vector<Eigen::Vector2f> px(static_cast<size_t>(V));
      float x0 = 1e9f, y0 = 1e9f, x1 = -1e9f, y1 = -1e9f;
      for (int i = 0; i < V; ++i) {
        xv[size_t(i)] = cam.to_view(v[size_t(i)]);
        if (xv[size_t(i)].z() <= 1e-3f) {
          px[size_t(i)] = Eigen::Vector2f(kNaN, kNaN);
          continue;
        }
        cam.project(xv[size_t(i)], &px[size_t(i)]);
        x0 = std::min(x0, px[size_t(i)].x()), x1 = std::max(x1, px[size_t(i)].x());
        y0 = std::min(y0, px[size_t(i)].y()), y1 = std::max(y1, px[size_t(i)].y());
      }
      const cv::Rect clip(cam.clip.x0, cam.clip.y0, cam.clip.x1 - cam.clip.x0,
                          cam.clip.y1 - cam.clip.y0);
      cv::Rect crop(int(std::floor(x0)) - kPad, int(std::floor(y0)) - kPad,
                    int(std::ceil(x1 - x0)) + 2 * kPad + 1, int(std::ceil(y1 - y0)) + 2 * kPad + 1);
      crop = x1 >= x0 ? (crop & clip) : cv::Rect();
      vt.triangle_seen.assign(size_t(T), 0);
      vt.uv.assign(size_t(V), Eigen::Vector2f(kNaN, kNaN));
      vt.inv_depth.assign(size_t(V), 0.f);
      if (crop.area() <= 0) {
        vt.bgr = cv::Mat(1, 1, CV_8UC3, cv::Scalar::all(0));
        continue;
      }
      vt.bgr = f.bgr(crop).clone();
      vt.origin = crop.tl();
      for (int i = 0; i < V; ++i)
        if (xv[size_t(i)].z() > 1e-3f) {
          vt.uv[size_t(i)] = px[size_t(i)] - Eigen::Vector2f(float(crop.x), float(crop.y));
          vt.inv_depth[size_t(i)] = 1 / xv[size_t(i)].z();
        }
      Buffer buf;
      buf.reset(crop);
      std::vector<uint8_t> facing(static_cast<size_t>(T), 0);
      for (int t = 0; t < T; ++t) {
        const auto& tr = mesh.triangles[size_t(t)];
        facing[size_t(t)] = cam.faces(v[size_t(tr[0])], v[size_t(tr[1])], v[size_t(tr[2])], 0);
        if (!facing[size_t(t)]) continue;
        const Eigen::Vector3f x3[3] = {xv[size_t(tr[0])], xv[size_t(tr[1])], xv[size_t(tr[2])]};
        const Eigen::Vector2f p3[3] = {px[size_t(tr[0])], px[size_t(tr[1])], px[size_t(tr[2])]};
        buf.draw(x3, p3, 0, t);
      }
      const auto all = parts.all();
      for (int p = 0; p < 3; ++p) {
        const Part& part = *all[size_t(p)];
        std::vector<Eigen::Vector3f> pv(part.vertices.size());
        std::vector<Eigen::Vector2f> pp(part.vertices.size());
        for (size_t i = 0; i < pv.size(); ++i) {
          pv[i] = cam.to_view(part.vertices[i]);
          if (pv[i].z() > 1e-3f) cam.project(pv[i], &pp[i]);
        }
        for (size_t k = 0; k < part.triangles.size(); ++k) {
          const auto& tr = part.triangles[k];
          const Eigen::Vector3f x3[3] = {pv[size_t(tr[0])], pv[size_t(tr[1])], pv[size_t(tr[2])]};
          const Eigen::Vector2f p3[3] = {pp[size_t(tr[0])], pp[size_t(tr[1])], pp[size_t(tr[2])]};
          buf.draw(x3, p3, 1 + p, int(k));
        }
      }
      for (int t = 0; t < T; ++t) {
        const auto& tr = mesh.triangles[size_t(t)];
        if (!cam.faces(v[size_t(tr[0])], v[size_t(tr[1])], v[size_t(tr[2])], kMinCos)) continue;
        bool ok = true;
        const float tests[4][3] = {
            {1 / 3.f, 1 / 3.f, 1 / 3.f}, {.8f, .1f, .1f}, {.1f, .8f, .1f}, {.1f, .1f, .8f}};
        for (int q = 0; q < 4 && ok; ++q) {
          const Eigen::Vector3f x = tests[q][0] * v[size_t(tr[0])] +
                                    tests[q][1] * v[size_t(tr[1])] + tests[q][2] * v[size_t(tr[2])];
          const Eigen::Vector3f xq = cam.to_view(x);
          if (xq.z() <= 1e-3f) {
            ok = false;
            break;
          }
          Eigen::Vector2f p;
          cam.project(xq, &p);
          ok = buf.visible(p, xq.z());
        }
        vt.triangle_seen[size_t(t)] = ok;
      }
      // The mouth parts' colours: what the frame shows where each part wins the depth test
      // (direct view only: it looks into the mouth).
      // Only through the mouth opening (the cup's coverage), as the synthesis draws them.
      Buffer cup;
      cup.reset(crop);
      {
        const Part& part = *all[2];
        std::vector<Eigen::Vector3f> pv(part.vertices.size());
        std::vector<Eigen::Vector2f> pp(part.vertices.size());
        for (size_t i = 0; i < pv.size(); ++i) {
          pv[i] = cam.to_view(part.vertices[i]);
          if (pv[i].z() > 1e-3f) cam.project(pv[i], &pp[i]);
        }
        for (const auto& tr : part.triangles) {
          const Eigen::Vector3f x3[3] = {pv[size_t(tr[0])], pv[size_t(tr[1])], pv[size_t(tr[2])]};
          const Eigen::Vector2f p3[3] = {pp[size_t(tr[0])], pp[size_t(tr[1])], pp[size_t(tr[2])]};
          cup.draw(x3, p3, 3, 0);
        }
      }
      if (view == 0)
        for (int y = 0; y < buf.h; ++y)
          for (int x = 0; x < buf.w; ++x) {
            const size_t k = size_t(y) * size_t(buf.w) + size_t(x);
            if (buf.who[k] <= 0 || cup.who[k] != 3) continue;
            const cv::Vec3b c = vt.bgr.at<cv::Vec3b>(y, x);
            const Eigen::Vector3f bgr(c[0], c[1], c[2]);
            if (buf.who[k] == 3) {
              mouth_px.push_back(bgr);
            } else if (buf.tri[k] < 2 * MouthParts::kArchSegments) {
              teeth_px.push_back(bgr);
            } else {
              gum_px.push_back(bgr);
            }
          }
    }
    set->textures.push_back(std::move(tx));
  }
  set->teeth_bgr = median_bgr(&teeth_px, default_teeth_bgr());
  set->gums_bgr = median_bgr(&gum_px, default_gums_bgr());
  set->mouth_bgr = median_bgr(&mouth_px, default_mouth_bgr());
  set->rig = rig;
  set->has_rig = true;
  return Status();
}

Status read_frames(const std::string& path, const std::vector<int>& indices,
                   std::vector<cv::Mat>* bgr) {
  bgr->assign(indices.size(), cv::Mat());
  std::unique_ptr<capture::FrameSource> src;
  capture::SourceOptions opt;
  Status s = capture::open_replay_source(path, opt, &src);
  if (!s.ok()) return s;
  s = src->start();
  if (!s.ok()) return s;
  const int last = indices.empty() ? -1 : *std::max_element(indices.begin(), indices.end());
  capture::Decoder dec;
  capture::Frame f;
  for (int index = 0; index <= last; ++index) {
    s = src->next(&f, 5000);
    if (s.is_timeout()) {
      --index;
      continue;
    }
    if (s.is_end())
      return Status::Error(Status::kBadInput, path + ": has " + std::to_string(index) +
                                                  " frames, frame " + std::to_string(last) +
                                                  " requested");
    if (!s.ok()) return s;
    for (size_t i = 0; i < indices.size(); ++i) {
      if (indices[i] != index) continue;
      cv::Mat img;
      s = dec.to_bgr(f, &img);
      if (!s.ok())
        return Status::Error(Status::kBadInput,
                             path + ": frame " + std::to_string(index) + ": " + s.message);
      (*bgr)[i] = img.clone();
    }
  }
  src->stop();
  return Status();
}

Status TextureSet::save(const std::string& model_path) const {
  const std::string dir = textures_dir(model_path);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return Status::Error(EIO, dir + ": " + ec.message());
  YAML::Node root;
  root["format"] = "mother-textures-1";
  root["k"] = k;
  root["blend_fit_error_mm"] = blend_fit_error_mm;
  root["teeth_bgr"] = seq_floats(teeth_bgr.data(), 3);
  root["gums_bgr"] = seq_floats(gums_bgr.data(), 3);
  root["mouth_bgr"] = seq_floats(mouth_bgr.data(), 3);
  YAML::Node list(YAML::NodeType::Sequence);
  for (size_t i = 0; i < textures.size(); ++i) {
    const Texture& t = textures[i];
    YAML::Node n;
    n["posture"] = t.posture;
    n["frame"] = t.frame;
    n["params"] = std::vector<double>(t.params.data(), t.params.data() + model::kParams);
    std::vector<double> pose;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) pose.push_back(t.camera_from_head(r, c));
    n["camera_from_head"] = pose;
    n["vertices"] =
        seq_floats(t.vertices.empty() ? nullptr : t.vertices[0].data(), 3 * t.vertices.size());
    const char* names[2] = {"direct", "mirror"};
    for (int v = 0; v < 2; ++v) {
      const ViewTexture& vt = t.views[size_t(v)];
      const std::string png = "t" + std::to_string(i) + "_" + names[v] + ".png";
      if (!cv::imwrite(dir + "/" + png, vt.bgr))
        return Status::Error(EIO, dir + "/" + png + ": cannot write");
      YAML::Node w;
      w["png"] = png;
      w["origin"] = std::vector<int>{vt.origin.x, vt.origin.y};
      w["uv"] = seq_floats(vt.uv.empty() ? nullptr : vt.uv[0].data(), 2 * vt.uv.size());
      w["inv_depth"] = seq_floats(vt.inv_depth.data(), vt.inv_depth.size());
      std::vector<int> seen(vt.triangle_seen.begin(), vt.triangle_seen.end());
      w["triangle_seen"] = seen;
      n[names[v]] = w;
    }
    list.push_back(n);
  }
  root["textures"] = list;
  if (has_rig) {
    Status rs = rig.save(dir + "/rig.yaml");
    if (!rs.ok()) return rs;
  }
  YAML::Emitter e;
  e.SetFloatPrecision(8);
  e.SetSeqFormat(YAML::Flow);
  e << root;
  std::ofstream out(dir + "/textures.yaml");
  out << e.c_str() << "\n";
  if (!out) return Status::Error(EIO, dir + "/textures.yaml: cannot write");
  return Status();
}

namespace {

// textures.yaml values: each throws std::runtime_error naming the key (caught by load()).
[[noreturn]] void refuse(const std::string& key, const std::string& what) {
  throw std::runtime_error("'" + key + "' " + what);
}
const YAML::Node& need(const YAML::Node& n, const std::string& key) {
  if (!n) refuse(key, "is missing");
  return n;
}
// A sequence of numbers (n < 0: any count). NaN only where `nan_ok`; ±inf never.
template <typename T>
std::vector<T> numbers(const YAML::Node& n, const std::string& key, long n_expected,
                       bool nan_ok = false) {
  if (!need(n, key).IsSequence()) refuse(key, "must be a list of numbers");
  if (n_expected >= 0 && n.size() != size_t(n_expected))
    refuse(key,
           "must have " + std::to_string(n_expected) + " numbers, has " + std::to_string(n.size()));
  std::vector<T> v(n.size());
  for (size_t i = 0; i < n.size(); ++i) {
    if (!n[i].IsScalar() || !YAML::convert<T>::decode(n[i], v[i]))
      refuse(key + "[" + std::to_string(i) + "]", "must be a number");
    if (std::isinf(double(v[i])) || (!nan_ok && std::isnan(double(v[i]))))
      refuse(key + "[" + std::to_string(i) + "]", "must be a finite number");
  }
  return v;
}
double number(const YAML::Node& n, const std::string& key) {
  double v = 0;
  if (!need(n, key).IsScalar() || !YAML::convert<double>::decode(n, v))
    refuse(key, "must be a number");
  if (!std::isfinite(v)) refuse(key, "must be a finite number");
  return v;
}
int integer(const YAML::Node& n, const std::string& key, int lo, int hi) {
  int v = 0;
  if (!need(n, key).IsScalar() || !YAML::convert<int>::decode(n, v))
    refuse(key, "must be an integer");
  if (v < lo || v > hi)
    refuse(key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], is " +
                    std::to_string(v));
  return v;
}

}  // namespace

Status TextureSet::load(const std::string& model_path, TextureSet* set) {
  const std::string dir = textures_dir(model_path), file = dir + "/textures.yaml";
  if (!std::filesystem::exists(file))
    return Status::Error(Status::kBadInput, file + ": no textures (run `mother textures`)");
  // What the model expects (when the model file is there): one uv per mesh vertex, one flag
  // per mesh triangle. Without it the textures must at least agree with one another.
  long want_vertices = -1, want_triangles = -1;
  if (std::filesystem::exists(model_path)) {
    model::FaceModel m;
    if (Status ms = model::FaceModel::load(model_path, &m); ms.ok()) {
      const FaceMesh mesh = FaceMesh::from_model(m);
      want_vertices = mesh.vertex_count();
      want_triangles = long(mesh.triangles.size());
    }
  }
  TextureSet s;
  YAML::Node root;
  if (Status ys = base::read_yaml_file(file, &root); !ys.ok()) return ys;
  try {
    if (!root.IsMap() || root["format"].as<std::string>("") != "mother-textures-1")
      refuse("format", "must be mother-textures-1");
    s.k = numbers<double>(root["k"], "k", -1);
    for (size_t i = 0; i < s.k.size(); ++i)
      if (s.k[i] < 0) refuse("k[" + std::to_string(i) + "]", "must be >= 0 (1/mm)");
    if (root["blend_fit_error_mm"])
      s.blend_fit_error_mm = number(root["blend_fit_error_mm"], "blend_fit_error_mm");
    auto vec3 = [](const YAML::Node& n, const char* key, Eigen::Vector3f* out) {
      if (!n) return;
      const std::vector<float> c = numbers<float>(n, key, 3);
      for (int i = 0; i < 3; ++i) {
        if (c[size_t(i)] < 0 || c[size_t(i)] > 255) refuse(key, "must be BGR values in [0, 255]");
        (*out)[i] = c[size_t(i)];
      }
    };
    vec3(root["teeth_bgr"], "teeth_bgr", &s.teeth_bgr);
    vec3(root["gums_bgr"], "gums_bgr", &s.gums_bgr);
    vec3(root["mouth_bgr"], "mouth_bgr", &s.mouth_bgr);
    const YAML::Node list = root["textures"];
    if (!list || !list.IsSequence() || list.size() == 0)
      refuse("textures", "must be a non-empty list");
    for (size_t ti = 0; ti < list.size(); ++ti) {
      const YAML::Node n = list[ti];
      const std::string at = "textures[" + std::to_string(ti) + "]";
      if (!n.IsMap()) refuse(at, "must be a map");
      Texture t;
      if (!need(n["posture"], at + ".posture").IsScalar())
        refuse(at + ".posture", "must be a string");
      t.posture = n["posture"].as<std::string>();
      t.frame = integer(n["frame"], at + ".frame", 0, std::numeric_limits<int>::max());
      const std::vector<double> p = numbers<double>(n["params"], at + ".params", model::kParams);
      for (int k = 0; k < model::kParams; ++k) t.params[k] = p[size_t(k)];
      if (n["camera_from_head"]) {
        const std::vector<double> pose =
            numbers<double>(n["camera_from_head"], at + ".camera_from_head", 16);
        for (int r = 0; r < 4; ++r)
          for (int c = 0; c < 4; ++c) t.camera_from_head(r, c) = pose[size_t(4 * r + c)];
      }
      const std::vector<float> v = numbers<float>(n["vertices"], at + ".vertices", -1);
      if (want_vertices < 0 && ti > 0) want_vertices = long(s.textures[0].vertices.size());
      if (want_vertices >= 0 && long(v.size()) != 3 * want_vertices)
        refuse(at + ".vertices", "must have 3 x " + std::to_string(want_vertices) +
                                     " numbers (the model's mesh vertices), has " +
                                     std::to_string(v.size()));
      if (v.size() % 3 || v.empty()) refuse(at + ".vertices", "must be a non-empty list of x y z");
      for (size_t i = 0; i + 2 < v.size(); i += 3)
        t.vertices.emplace_back(v[i], v[i + 1], v[i + 2]);
      const long V = long(t.vertices.size());
      const char* names[2] = {"direct", "mirror"};
      for (int w = 0; w < 2; ++w) {
        const std::string vk = at + "." + names[w];
        const YAML::Node vn = n[names[w]];
        if (!need(vn, vk).IsMap()) refuse(vk, "must be a map");
        ViewTexture& vt = t.views[size_t(w)];
        if (!need(vn["png"], vk + ".png").IsScalar()) refuse(vk + ".png", "must be a file name");
        const std::string png = dir + "/" + vn["png"].as<std::string>();
        if (!std::filesystem::exists(png)) refuse(vk + ".png", "names a missing file " + png);
        const cv::Mat raw = cv::imread(png, cv::IMREAD_UNCHANGED);
        if (raw.empty()) refuse(vk + ".png", "is not a readable image: " + png);
        if (raw.type() != CV_8UC3)
          refuse(vk + ".png", "must be an 8-bit 3-channel (BGR) image, " + png + " has " +
                                  std::to_string(raw.channels()) + " channel(s) of " +
                                  std::to_string(8 * raw.elemSize1()) + " bits");
        vt.bgr = raw;
        const std::vector<int> o = numbers<int>(vn["origin"], vk + ".origin", 2);
        if (o[0] < 0 || o[1] < 0) refuse(vk + ".origin", "must be >= 0");
        vt.origin = {o[0], o[1]};
        const std::vector<float> uv = numbers<float>(vn["uv"], vk + ".uv", 2 * V, true);
        for (size_t i = 0; i + 1 < uv.size(); i += 2) vt.uv.emplace_back(uv[i], uv[i + 1]);
        vt.inv_depth = numbers<float>(vn["inv_depth"], vk + ".inv_depth", V);
        for (size_t i = 0; i < vt.inv_depth.size(); ++i)
          if (vt.inv_depth[i] < 0)
            refuse(vk + ".inv_depth[" + std::to_string(i) + "]", "must be >= 0");
        if (want_triangles < 0 && (ti > 0 || w > 0))  // no model: the first view's count
          want_triangles = long((ti > 0 ? s.textures[0] : t).views[0].triangle_seen.size());
        const std::vector<int> seen =
            numbers<int>(vn["triangle_seen"], vk + ".triangle_seen", want_triangles);
        for (size_t tr = 0; tr < seen.size(); ++tr) {
          if (seen[tr] != 0 && seen[tr] != 1)
            refuse(vk + ".triangle_seen[" + std::to_string(tr) + "]", "must be 0 or 1");
          vt.triangle_seen.push_back(uint8_t(seen[tr]));
        }
      }
      s.textures.push_back(std::move(t));
    }
    if (s.k.size() != s.textures.size())
      refuse("k", "must have one value per texture (" + std::to_string(s.textures.size()) +
                      "), has " + std::to_string(s.k.size()));
  } catch (const std::exception& e) {
    return Status::Error(Status::kBadInput, file + ": " + e.what());
  }
  if (std::filesystem::exists(dir + "/rig.yaml")) {
    Status rs = calib::Rig::load(dir + "/rig.yaml", &s.rig);
    if (!rs.ok()) return rs;
    s.has_rig = true;
  }
  *set = std::move(s);
  return Status();
}

}  // namespace mother::render
