// glTF export (render/gltf_export.hpp, `mother export`): the .glb parses back with tinygltf,
// holds the mesh's vertices, six named morph targets equal to the model's displacements, the
// neutral texture and, with a track, an animation at the track's times; the Khronos validator
// (when node and npm's gltf-validator are installed) finds no error and no warning in a model
// and in the apa-ipi-upu animation (an oracle track of the fixture: the model's fit of the
// truth points, the truth's head poses); bad inputs exit 2 naming the file.
#include "render/gltf_export.hpp"

#include <gtest/gtest.h>
#include <tiny_gltf.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "model/eval_truth.hpp"
#include "render/avatar_face.hpp"
#include "render/blend.hpp"
#include "tests/render/render_util.hpp"

namespace mother::render {
namespace {

namespace fs = std::filesystem;
using testing::corpus;

const fs::path& dir() {
  static const fs::path d = [] {
    fs::path p = fs::temp_directory_path() / ("mother_gltf_" + std::to_string(::getpid()));
    fs::create_directories(p);
    return p;
  }();
  return d;
}

// Removes the folder when the test binary ends (each process has its own).
class RemoveDir : public ::testing::Environment {
 public:
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir(), ec);
  }
};
[[maybe_unused]] ::testing::Environment* const kRemoveDir =
    ::testing::AddGlobalTestEnvironment(new RemoveDir);

int sh(const std::string& cmd, std::string* out) {
  const std::string log = (dir() / "sh.log").string();
  const int rc = std::system((cmd + " > " + log + " 2>&1").c_str());
  std::ifstream f(log);
  out->assign(std::istreambuf_iterator<char>(f), {});
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

int mother(const std::string& args, std::string* out) {
  return sh(std::string(MOTHER_BIN) + " " + args, out);
}

// The corpus model with five textures (the neutral one first), as `mother textures` leaves
// them: model.yaml + model.textures/.
const std::string& model_file() {
  static const std::string path = [] {
    const auto& c = corpus();
    const std::string p = (dir() / "model.yaml").string();
    EXPECT_TRUE(c.model.save(p).ok());
    TextureSet set;
    std::vector<CaptureFrame> frames;
    for (int i : pick_extremes(c.model, 5)) frames.push_back(c.capture_frame(i));
    EXPECT_TRUE(capture_textures(c.model, c.mesh, c.truth.rig, frames, &set).ok());
    fit_blending(c.model, c.mesh, &set);
    EXPECT_TRUE(set.save(p).ok());
    return p;
  }();
  return path;
}

// An oracle track of fixtures/apa-ipi-upu in `mother track`'s CSV (25 fps from 1 s).
const std::string& track_file(int* rows = nullptr) {
  static int n = 0;
  static const std::string path = [] {
    model::Truth truth;
    const base::Status s = model::load_truth(
        std::string(MOTHER_SOURCE_DIR) + "/fixtures/apa-ipi-upu.truth.json", &truth);
    EXPECT_TRUE(s.ok()) << s.message;
    const std::string p = (dir() / "apa-ipi-upu.track.csv").string();
    std::FILE* f = std::fopen(p.c_str(), "w");
    std::fprintf(f, "frame,sequence,timestamp_us");
    for (const auto& name : model::parameter_names()) std::fprintf(f, ",%s", name.c_str());
    std::fprintf(f, ",rx,ry,rz,tx,ty,tz,rms_direct,rms_mirror,rms,iterations,status,latency_us\n");
    for (const model::TruthFrame& t : truth.frames) {
      const model::Params q = corpus().model.fit(t.points);
      const Eigen::Matrix3d R = t.camera_from_head.topLeftCorner<3, 3>();
      const Eigen::Vector3d e = R.eulerAngles(0, 1, 2) * 180 / M_PI;  // R = Rx·Ry·Rz
      const Eigen::Vector3d tr = t.camera_from_head.topRightCorner<3, 1>();
      std::fprintf(f, "%d,%d,%lld", n, t.index, 1000000LL + 40000LL * t.index);
      for (int k = 0; k < model::kParams; ++k) std::fprintf(f, ",%.6f", q[k]);
      std::fprintf(f, ",%.9f,%.9f,%.9f,%.6f,%.6f,%.6f,0,0,0,0,tracking,0\n", e[0], e[1], e[2],
                   tr[0], tr[1], tr[2]);
      ++n;
    }
    std::fclose(f);
    return p;
  }();
  if (rows) *rows = n;
  return path;
}

tinygltf::Model parse(const std::string& path) {
  tinygltf::TinyGLTF loader;
  tinygltf::Model m;
  std::string err, warn;
  EXPECT_TRUE(loader.LoadBinaryFromFile(&m, &err, &warn, path)) << err;
  EXPECT_EQ(err, "");
  EXPECT_EQ(warn, "");
  return m;
}

std::vector<float> floats(const tinygltf::Model& m, int accessor) {
  const tinygltf::Accessor& a = m.accessors[size_t(accessor)];
  EXPECT_EQ(a.componentType, TINYGLTF_COMPONENT_TYPE_FLOAT);
  const tinygltf::BufferView& bv = m.bufferViews[size_t(a.bufferView)];
  const auto* p =
      reinterpret_cast<const float*>(m.buffers[0].data.data() + bv.byteOffset + a.byteOffset);
  return {p, p + a.count * size_t(tinygltf::GetNumComponentsInType(uint32_t(a.type)))};
}

// Runs the Khronos validator; skips when node or the package is missing.
void expect_valid(const std::string& glb) {
  std::string out;
  if (sh("node --version", &out) != 0) GTEST_SKIP() << "node is not installed";
  const int rc =
      sh("node " + std::string(MOTHER_SOURCE_DIR) + "/scripts/gltf-validate.js " + glb, &out);
  if (rc == 3) GTEST_SKIP() << out;
  std::printf("%s", out.c_str());
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find(": 0 errors, 0 warnings"), std::string::npos) << out;
}

// The file `mother export` writes, parsed back against what it was made from: the avatar face
// (default) or, `measured`, the half face with its real textures.
void mesh_targets_and_texture(bool measured) {
  const auto& c = corpus();
  const std::string glb = (dir() / (measured ? "half.glb" : "head.glb")).string();
  std::string out;
  ASSERT_EQ(
      mother("export " + model_file() + " --out " + glb + (measured ? " --measured" : ""), &out), 0)
      << out;
  std::printf("%s", out.c_str());
  EXPECT_NE(out.find(measured ? "the measured half face" : "the avatar face"), std::string::npos);
  TextureSet set;
  ASSERT_TRUE(TextureSet::load(model_file(), &set).ok());
  AvatarFace full;
  if (!measured) {
    ASSERT_TRUE(build_avatar_face(c.model, c.mesh, set, {}, &full).ok());
  }
  const FaceMesh& fm = measured ? c.mesh : full.mesh;
  const TextureSet& tex = measured ? set : full.textures;
  if (!measured) {
    EXPECT_GT(fm.vertex_count(), c.mesh.vertex_count() * 6 / 5);  // both halves
  }
  const tinygltf::Model m = parse(glb);
  ASSERT_EQ(m.meshes.size(), 1u);
  const tinygltf::Mesh& mesh = m.meshes[0];
  // Target names where three.js and Blender look for them.
  const tinygltf::Value& names = mesh.extras.Get("targetNames");
  ASSERT_TRUE(names.IsArray());
  ASSERT_EQ(names.ArrayLen(), size_t(model::kParams));
  for (int k = 0; k < model::kParams; ++k)
    EXPECT_EQ(names.Get(k).Get<std::string>(), model::parameter_names()[size_t(k)]);
  ASSERT_EQ(mesh.weights.size(), size_t(model::kParams));
  for (const auto& p : mesh.primitives) {
    ASSERT_EQ(p.targets.size(), size_t(model::kParams));
    for (const auto& t : p.targets) EXPECT_TRUE(t.count("POSITION") && t.count("NORMAL"));
  }

  // The face: its primitives share one POSITION accessor with the mesh's vertices at p = 0.
  const tinygltf::Primitive& face = mesh.primitives[0];
  ASSERT_TRUE(face.attributes.count("TEXCOORD_0"));
  const int V = fm.vertex_count();
  const std::vector<float> pos = floats(m, face.attributes.at("POSITION"));
  ASSERT_EQ(pos.size(), size_t(3 * V));
  double pos_err = 0, target_err = 0, target_max = 0;
  for (int i = 0; i < V; ++i) {
    const Eigen::Vector3f want = gltf_from_head_point(fm.vertex_mean.segment<3>(3 * i));
    pos_err = std::max(pos_err, double((Eigen::Vector3f(&pos[size_t(3 * i)]) - want).norm()));
  }
  // Target i = displacement at parameter i = 1 (glTF axes, m), against the model itself.
  std::vector<Eigen::Vector3f> v0, v1;
  fm.vertices(model::Params::Zero(), &v0);
  for (int k = 0; k < model::kParams; ++k) {
    const std::vector<float> d = floats(m, face.targets[size_t(k)].at("POSITION"));
    ASSERT_EQ(d.size(), size_t(3 * V));
    model::Params e = model::Params::Zero();
    e[k] = 1;
    fm.vertices(e, &v1);
    for (int i = 0; i < V; ++i) {
      const Eigen::Vector3f want =
          gltf_from_head_point((v1[size_t(i)] - v0[size_t(i)]).cast<double>());
      target_err = std::max(target_err, double((Eigen::Vector3f(&d[size_t(3 * i)]) - want).norm()));
      target_max = std::max(target_max, double(want.norm()));
    }
  }
  std::printf("positions off by %.2g m, targets off by %.2g m (largest displacement %.4f m)\n",
              pos_err, target_err, target_max);
  EXPECT_LT(pos_err, 1e-6);
  EXPECT_LT(target_err, 2e-6);
  EXPECT_GT(target_max, 1e-3);  // the targets move the face by millimetres
  // Axes: the incisors (the head frame's origin) in front of the chin's points: +Z forward, and
  // up is +Y.
  const Eigen::Vector3f ut = gltf_from_head_point(Eigen::Vector3d(10, 20, 30));
  EXPECT_NEAR(ut.z(), 0.010f, 1e-6);
  EXPECT_NEAR(ut.x(), 0.020f, 1e-6);
  EXPECT_NEAR(ut.y(), 0.030f, 1e-6);

  // The texture: one PNG, power-of-two sides, every face uv inside it.
  ASSERT_EQ(m.images.size(), 1u);
  EXPECT_EQ(m.images[0].mimeType, "image/png");
  const tinygltf::BufferView& bv = m.bufferViews[size_t(m.images[0].bufferView)];
  const cv::Mat img =
      cv::imdecode(cv::Mat(1, int(bv.byteLength), CV_8U,
                           const_cast<unsigned char*>(m.buffers[0].data.data() + bv.byteOffset)),
                   cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols & (img.cols - 1), 0);
  EXPECT_EQ(img.rows & (img.rows - 1), 0);
  EXPECT_GT(cv::mean(img)[2], 30);  // a face, not a black image
  ASSERT_EQ(m.materials[size_t(face.material)].pbrMetallicRoughness.baseColorTexture.index, 0);
  int face_triangles = 0;
  for (const auto& p : mesh.primitives) {
    if (!p.attributes.count("TEXCOORD_0")) continue;
    face_triangles += int(m.accessors[size_t(p.indices)].count / 3);
    for (float u : floats(m, p.attributes.at("TEXCOORD_0"))) {
      EXPECT_GE(u, 0.f);
      EXPECT_LE(u, 1.f);
    }
  }
  // Nearly all triangles are textured (a few the neutral texture saw in no view are left out).
  EXPECT_GE(face_triangles, int(0.95 * double(fm.triangles.size())));
  EXPECT_LE(face_triangles, int(fm.triangles.size()));
  // Each face primitive's uv finds in the atlas the pixels of its crop of the neutral texture:
  // sampled at every vertex of its triangles, atlas and crop agree (same bilinear sample).
  cv::Mat atlas_f, crop_f[2];
  img.convertTo(atlas_f, CV_32FC3);
  for (int v = 0; v < 2; ++v) tex.textures[0].views[size_t(v)].bgr.convertTo(crop_f[v], CV_32FC3);
  cv::Mat drawn(img.size(), CV_8U, cv::Scalar(0));  // the atlas texels the face's triangles use
  double colour_err = 0;
  int samples = 0;
  for (int view = 0; view < 2; ++view) {
    const tinygltf::Primitive& p = mesh.primitives[size_t(view)];
    ASSERT_TRUE(p.attributes.count("TEXCOORD_0"));
    const std::vector<float> uv = floats(m, p.attributes.at("TEXCOORD_0"));
    const tinygltf::Accessor& ia = m.accessors[size_t(p.indices)];
    const tinygltf::BufferView& ib = m.bufferViews[size_t(ia.bufferView)];
    ASSERT_EQ(ia.componentType, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT);
    const auto* idx = reinterpret_cast<const uint16_t*>(m.buffers[0].data.data() + ib.byteOffset);
    const ViewTexture& vt = tex.textures[0].views[size_t(view)];
    for (size_t k = 0; k < ia.count; ++k) {
      const int vi = idx[k];
      const Eigen::Vector2f px = vt.uv[size_t(vi)];
      ASSERT_TRUE(px.allFinite()) << "view " << view << " vertex " << vi;
      cv::Mat a, b;
      cv::getRectSubPix(
          atlas_f, {1, 1},
          {uv[size_t(2 * vi)] * img.cols - 0.5f, uv[size_t(2 * vi + 1)] * img.rows - 0.5f}, a);
      cv::getRectSubPix(crop_f[view], {1, 1}, {px.x(), px.y()}, b);
      colour_err += cv::norm(a, b, cv::NORM_L1) / 3;
      ++samples;
    }
    for (size_t k = 0; k + 2 < ia.count; k += 3) {
      cv::Point tri[3];
      for (int j = 0; j < 3; ++j) {
        const int vi = idx[k + size_t(j)];
        tri[j] = cv::Point(int(std::lround(uv[size_t(2 * vi)] * img.cols - 0.5f)),
                           int(std::lround(uv[size_t(2 * vi + 1)] * img.rows - 0.5f)));
      }
      cv::fillConvexPoly(drawn, tri, 3, cv::Scalar(255));
    }
  }
  // What a viewer shows of the texture: no bead green, no make-up blue on the avatar face (the
  // half face as measured has both, so the count can fail).
  cv::erode(drawn, drawn, cv::Mat());  // a texel off the triangles' edges: rasterisation
  const testing::ColourCounts n = testing::count_bead_and_makeup(img, drawn);
  std::printf("atlas texels under the face: %d; bead green %d, make-up blue %d\n", n.face, n.green,
              n.blue);
  EXPECT_GT(n.face, 5000);
  if (measured) {
    EXPECT_GT(n.green, 50);
    EXPECT_GT(n.blue, 50);
  } else {
    EXPECT_EQ(n.green, 0);
    EXPECT_EQ(n.blue, 0);
  }
  std::printf("atlas vs crops at %d corners: %.3f grey levels mean\n", samples,
              colour_err / samples);
  EXPECT_LT(colour_err / samples, 0.5);
  // Mouth parts: flat-coloured primitives after the face's.
  EXPECT_GE(mesh.primitives.size(), 4u);
  EXPECT_TRUE(m.animations.empty());
  expect_valid(glb);
}

TEST(GltfExport, MeshTargetsAndTextureParseBack) { mesh_targets_and_texture(false); }
TEST(GltfExport, MeasuredHalfFaceParseBack) { mesh_targets_and_texture(true); }

TEST(GltfExport, LibraryReportAndUntexturedFace) {
  const auto& c = corpus();
  std::vector<uint8_t> glb;
  GltfExportReport rep;
  ASSERT_TRUE(build_glb(c.model, nullptr, {}, {}, &glb, &rep).ok());
  EXPECT_FALSE(rep.textured);
  EXPECT_TRUE(rep.avatar_face);
  EXPECT_GT(rep.face_vertices, c.mesh.vertex_count());  // the untextured avatar face too
  EXPECT_GT(rep.part_triangles, 100);
  // The jaw turns the lower teeth; linear targets stay within a millimetre or two at ±3.
  std::printf("lower teeth linearised: %.2f mm at ±3\n", rep.lower_teeth_linear_error_mm);
  EXPECT_GT(rep.lower_teeth_linear_error_mm, 0.0);
  EXPECT_LT(rep.lower_teeth_linear_error_mm, 2.0);
  tinygltf::TinyGLTF loader;
  tinygltf::Model m;
  std::string err, warn;
  ASSERT_TRUE(loader.LoadBinaryFromMemory(&m, &err, &warn, glb.data(), unsigned(glb.size())))
      << err;
  EXPECT_TRUE(m.images.empty());
  // Without parts, only the face.
  GltfExportOptions opt;
  opt.mouth_parts = false;
  ASSERT_TRUE(build_glb(c.model, nullptr, {}, opt, &glb, &rep).ok());
  ASSERT_TRUE(loader.LoadBinaryFromMemory(&m, &err, &warn, glb.data(), unsigned(glb.size())));
  EXPECT_EQ(m.meshes[0].primitives.size(), 1u);
  // Times must increase.
  std::vector<GltfKeyframe> keys(2);
  keys[1].time_s = 0;
  const base::Status s = build_glb(c.model, nullptr, keys, {}, &glb, &rep);
  EXPECT_EQ(s.code, base::Status::kBadInput);
  EXPECT_NE(s.message.find("keyframe 1"), std::string::npos) << s.message;
}

TEST(GltfExport, ApaIpiUpuAnimation) {
  int rows = 0;
  const std::string csv = track_file(&rows);
  ASSERT_GT(rows, 100);
  const std::string glb = (dir() / "apa-ipi-upu.glb").string();
  std::string out;
  ASSERT_EQ(mother("export " + model_file() + " --out " + glb + " --params " + csv, &out), 0)
      << out;
  std::printf("%s", out.c_str());
  const tinygltf::Model m = parse(glb);
  ASSERT_EQ(m.animations.size(), 1u);
  const tinygltf::Animation& a = m.animations[0];
  ASSERT_EQ(a.channels.size(), 3u);
  std::map<std::string, int> out_of;
  for (const auto& ch : a.channels) {
    EXPECT_EQ(ch.target_node, 0);
    const auto& s = a.samplers[size_t(ch.sampler)];
    EXPECT_EQ(s.interpolation, "LINEAR");
    EXPECT_EQ(s.input, a.samplers[0].input);
    out_of[ch.target_path] = s.output;
  }
  const std::vector<float> t = floats(m, a.samplers[0].input);
  ASSERT_EQ(int(t.size()), rows);
  for (int i = 0; i < rows; ++i) EXPECT_NEAR(t[size_t(i)], 0.04 * i, 1e-5) << i;
  // Weights = the CSV's parameters; pose relative to the first row, in glTF axes.
  model::Truth truth;
  ASSERT_TRUE(
      model::load_truth(std::string(MOTHER_SOURCE_DIR) + "/fixtures/apa-ipi-upu.truth.json", &truth)
          .ok());
  const std::vector<float> w = floats(m, out_of.at("weights"));
  const std::vector<float> q = floats(m, out_of.at("rotation"));
  const std::vector<float> tr = floats(m, out_of.at("translation"));
  ASSERT_EQ(int(w.size()), 6 * rows);
  ASSERT_EQ(int(q.size()), 4 * rows);
  ASSERT_EQ(int(tr.size()), 3 * rows);
  Eigen::Matrix3d P;
  P << 0, 1, 0, 0, 0, 1, 1, 0, 0;
  const Eigen::Isometry3d ref(truth.frames[0].camera_from_head);
  double werr = 0, rerr = 0, terr = 0, tmax = 0;
  for (int i = 0; i < rows; ++i) {
    const model::Params p = corpus().model.fit(truth.frames[size_t(i)].points);
    for (int k = 0; k < model::kParams; ++k)
      werr = std::max(werr, std::abs(double(w[size_t(6 * i + k)]) - p[k]));
    const Eigen::Isometry3d rel =
        ref.inverse() * Eigen::Isometry3d(truth.frames[size_t(i)].camera_from_head);
    const Eigen::Quaterniond got(q[size_t(4 * i + 3)], q[size_t(4 * i)], q[size_t(4 * i + 1)],
                                 q[size_t(4 * i + 2)]);
    rerr = std::max(rerr, (got.toRotationMatrix() - P * rel.rotation() * P.transpose()).norm());
    const Eigen::Vector3d want = P * rel.translation() * 1e-3;
    terr = std::max(
        terr,
        (Eigen::Vector3d(tr[size_t(3 * i)], tr[size_t(3 * i + 1)], tr[size_t(3 * i + 2)]) - want)
            .norm());
    tmax = std::max(tmax, want.norm());
  }
  std::printf("weights off by %.2g, rotations by %.2g, translations by %.2g m (largest %.4f m)\n",
              werr, rerr, terr, tmax);
  EXPECT_LT(werr, 1e-5);
  EXPECT_LT(rerr, 1e-5);
  EXPECT_LT(terr, 1e-6);
  expect_valid(glb);
}

TEST(GltfExport, BadInputsExit2NamingTheFile) {
  std::string out;
  const std::string glb = (dir() / "bad.glb").string();
  EXPECT_EQ(mother("export " + (dir() / "nope.yaml").string() + " --out " + glb, &out), 2);
  EXPECT_NE(out.find("nope.yaml"), std::string::npos) << out;
  EXPECT_EQ(mother("export " + model_file() + " --out " + (dir() / "no/dir/x.glb").string(), &out),
            2);
  EXPECT_NE(out.find("no/dir"), std::string::npos) << out;
  EXPECT_EQ(mother("export " + model_file() + " --out " + (dir() / "x.gltf").string(), &out), 2);
  EXPECT_NE(out.find(".glb"), std::string::npos) << out;
  // A CSV whose parameter column is misnamed, and one without the pose.
  std::ifstream in(track_file());
  std::string header, row;
  std::getline(in, header);
  std::getline(in, row);
  auto write = [&](const std::string& name, const std::string& h) {
    const std::string p = (dir() / name).string();
    std::ofstream(p) << h << "\n" << row << "\n";
    return p;
  };
  std::string h1 = header;
  h1.replace(h1.find("jaw_opening"), 11, "jaw_opened!");
  const std::string bad1 = write("bad1.csv", h1);
  EXPECT_EQ(mother("export " + model_file() + " --out " + glb + " --params " + bad1, &out), 2);
  EXPECT_NE(out.find("bad1.csv"), std::string::npos) << out;
  EXPECT_NE(out.find("jaw_opening"), std::string::npos) << out;
  std::string h2 = header;
  h2.replace(h2.find(",tx,"), 4, ",tX,");
  const std::string bad2 = write("bad2.csv", h2);
  EXPECT_EQ(mother("export " + model_file() + " --out " + glb + " --params " + bad2, &out), 2);
  EXPECT_NE(out.find("bad2.csv"), std::string::npos) << out;
  EXPECT_NE(out.find("'tx'"), std::string::npos) << out;
  EXPECT_EQ(mother("export " + model_file() + " --out " + glb + " --params " +
                       (dir() / "none.csv").string(),
                   &out),
            2);
  EXPECT_NE(out.find("none.csv"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(glb));
}

}  // namespace
}  // namespace mother::render
