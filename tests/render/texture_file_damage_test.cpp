// Damaged textures (<model>.textures/textures.yaml and its PNGs): sizes that disagree with the
// model's mesh or with one another, missing or unreadable images, wrong channels, wrong types,
// NaN/inf, out-of-range values, truncated or empty files. Each is refused by TextureSet::load
// with one line naming the file and the key (the synthesiser indexes uv and triangle_seen by
// the mesh's vertices and triangles, so a short list was a read past its end).
#include <gtest/gtest.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <opencv2/imgcodecs.hpp>

#include "render/blend.hpp"
#include "render/texture.hpp"
#include "tests/render/render_util.hpp"

namespace mother::render {
namespace {

namespace fs = std::filesystem;

// One good texture set of two textures saved beside a saved model; each case damages a copy.
class TextureDamage : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const auto& c = testing::corpus();
    root_ = new std::string(
        (fs::temp_directory_path() / ("mother_tex_damage_" + std::to_string(::getpid()))).string());
    fs::remove_all(*root_);
    fs::create_directories(*root_ + "/good");
    std::vector<CaptureFrame> frames;
    for (int p : pick_extremes(c.model, 2)) frames.push_back(c.capture_frame(p));
    TextureSet set;
    ASSERT_TRUE(capture_textures(c.model, c.mesh, c.truth.rig, frames, &set).ok());
    fit_blending(c.model, c.mesh, &set);
    ASSERT_TRUE(c.model.save(*root_ + "/good/m.yaml").ok());
    ASSERT_TRUE(set.save(*root_ + "/good/m.yaml").ok());
  }
  static void TearDownTestSuite() {
    fs::remove_all(*root_);
    delete root_;
  }

  // A copy of the good model + textures as NAME/m.yaml with textures.yaml edited by `edit`;
  // returns the model path.
  static std::string damaged(const std::string& name, const std::function<void(YAML::Node)>& edit,
                             bool with_model = true) {
    const std::string dir = *root_ + "/" + name;
    fs::remove_all(dir);
    fs::create_directories(dir);
    fs::copy(*root_ + "/good/m.textures", dir + "/m.textures", fs::copy_options::recursive);
    if (with_model) fs::copy(*root_ + "/good/m.yaml", dir + "/m.yaml");
    if (edit) {
      YAML::Node root = YAML::LoadFile(dir + "/m.textures/textures.yaml");
      edit(root);
      YAML::Emitter e;
      e.SetFloatPrecision(8);
      e.SetSeqFormat(YAML::Flow);
      e << root;
      std::ofstream(dir + "/m.textures/textures.yaml") << e.c_str() << "\n";
    }
    return dir + "/m.yaml";
  }
  static std::string yaml_of(const std::string& model) {
    return textures_dir(model) + "/textures.yaml";
  }
  static void refused(const std::string& model, const std::string& key) {
    TextureSet set;
    const base::Status s = TextureSet::load(model, &set);
    const std::string file = yaml_of(model);
    ASSERT_FALSE(s.ok()) << model << " was accepted";
    EXPECT_EQ(s.exit_code(), 2) << s.message;
    EXPECT_EQ(s.message.rfind(file + ": ", 0), 0u) << s.message;
    EXPECT_EQ(s.message.find('\n'), std::string::npos) << s.message;
    if (!key.empty()) {
      EXPECT_NE(s.message.find("'" + key), std::string::npos)
          << "no '" << key << " in: " << s.message;
    }
  }
  // Drops the last entry of a flow sequence.
  static void drop_last(YAML::Node n) {
    YAML::Node shorter(YAML::NodeType::Sequence);
    for (size_t i = 0; i + 1 < n.size(); ++i) shorter.push_back(n[i]);
    n = shorter;
  }

  static std::string* root_;
};
std::string* TextureDamage::root_ = nullptr;

TEST_F(TextureDamage, TheUndamagedSetLoadsWithAndWithoutTheModel) {
  TextureSet set;
  base::Status s = TextureSet::load(damaged("good_copy", nullptr), &set);
  ASSERT_TRUE(s.ok()) << s.message;
  EXPECT_EQ(set.textures.size(), 2u);
  EXPECT_EQ(int(set.textures[0].vertices.size()), testing::corpus().mesh.vertex_count());
  s = TextureSet::load(damaged("no_model", nullptr, false), &set);
  EXPECT_TRUE(s.ok()) << s.message;
}

TEST_F(TextureDamage, SizesThatDisagreeWithTheModel) {
  // Both textures lose a vertex: they agree with each other, not with the model's mesh.
  refused(damaged("fewer_vertices",
                  [](YAML::Node r) {
                    for (size_t t = 0; t < 2; ++t) {
                      YAML::Node v = r["textures"][t]["vertices"];
                      for (int k = 0; k < 3; ++k) drop_last(v);
                      r["textures"][t]["vertices"] = v;
                    }
                  }),
          "textures[0].vertices");
  refused(damaged("fewer_triangles",
                  [](YAML::Node r) {
                    for (size_t t = 0; t < 2; ++t)
                      for (const char* w : {"direct", "mirror"}) {
                        YAML::Node seen = r["textures"][t][w]["triangle_seen"];
                        drop_last(seen);
                        r["textures"][t][w]["triangle_seen"] = seen;
                      }
                  }),
          "textures[0].direct.triangle_seen");
  // Without the model the textures must still agree with one another.
  refused(damaged(
              "second_differs",
              [](YAML::Node r) {
                YAML::Node v = r["textures"][1]["vertices"];
                for (int k = 0; k < 3; ++k) drop_last(v);
                r["textures"][1]["vertices"] = v;
              },
              false),
          "textures[1].vertices");
}

TEST_F(TextureDamage, SizesThatDisagreeWithinATexture) {
  refused(damaged("uv_short",
                  [](YAML::Node r) {
                    YAML::Node uv = r["textures"][0]["mirror"]["uv"];
                    drop_last(uv), drop_last(uv);
                    r["textures"][0]["mirror"]["uv"] = uv;
                  }),
          "textures[0].mirror.uv");
  refused(damaged("inv_depth_short",
                  [](YAML::Node r) {
                    YAML::Node d = r["textures"][1]["direct"]["inv_depth"];
                    drop_last(d);
                    r["textures"][1]["direct"]["inv_depth"] = d;
                  }),
          "textures[1].direct.inv_depth");
  refused(damaged("k_short", [](YAML::Node r) { drop_last(r["k"]); }), "k");
  refused(damaged("params_5", [](YAML::Node r) { drop_last(r["textures"][0]["params"]); }),
          "textures[0].params");
  refused(damaged("pose_15", [](YAML::Node r) { drop_last(r["textures"][0]["camera_from_head"]); }),
          "textures[0].camera_from_head");
  refused(
      damaged("origin_1", [](YAML::Node r) { drop_last(r["textures"][0]["direct"]["origin"]); }),
      "textures[0].direct.origin");
}

TEST_F(TextureDamage, MissingUnreadableOrWrongChannelImages) {
  std::string m = damaged("png_missing", nullptr);
  fs::remove(textures_dir(m) + "/t1_mirror.png");
  refused(m, "textures[1].mirror.png");
  m = damaged("png_garbage", nullptr);
  std::ofstream(textures_dir(m) + "/t0_direct.png") << "not a png";
  refused(m, "textures[0].direct.png");
  m = damaged("png_grey", nullptr);
  const cv::Mat grey(40, 30, CV_8UC1, cv::Scalar(128));
  ASSERT_TRUE(cv::imwrite(textures_dir(m) + "/t0_mirror.png", grey));
  refused(m, "textures[0].mirror.png");
  m = damaged("png_rgba", nullptr);
  ASSERT_TRUE(cv::imwrite(textures_dir(m) + "/t1_direct.png", cv::Mat(40, 30, CV_8UC4)));
  refused(m, "textures[1].direct.png");
  m = damaged("png_16bit", nullptr);
  ASSERT_TRUE(cv::imwrite(textures_dir(m) + "/t1_direct.png", cv::Mat(40, 30, CV_16UC3)));
  refused(m, "textures[1].direct.png");
}

TEST_F(TextureDamage, WrongTypes) {
  refused(damaged("frame_text", [](YAML::Node r) { r["textures"][0]["frame"] = "ten"; }),
          "textures[0].frame");
  refused(damaged("param_text", [](YAML::Node r) { r["textures"][1]["params"][2] = "x"; }),
          "textures[1].params[2]");
  refused(damaged("seen_text",
                  [](YAML::Node r) { r["textures"][0]["direct"]["triangle_seen"][5] = "y"; }),
          "textures[0].direct.triangle_seen[5]");
  refused(damaged("textures_map", [](YAML::Node r) { r["textures"] = "none"; }), "textures");
  refused(damaged("format", [](YAML::Node r) { r["format"] = "mother-textures-0"; }), "format");
}

TEST_F(TextureDamage, NotFiniteOrOutOfRange) {
  static const double inf = std::numeric_limits<double>::infinity();
  refused(damaged("param_nan", [](YAML::Node r) { r["textures"][0]["params"][1] = std::nan(""); }),
          "textures[0].params[1]");
  refused(damaged("vertex_inf", [](YAML::Node r) { r["textures"][1]["vertices"][7] = inf; }),
          "textures[1].vertices[7]");
  refused(damaged("uv_inf", [](YAML::Node r) { r["textures"][0]["direct"]["uv"][0] = -inf; }),
          "textures[0].direct.uv[0]");
  refused(damaged("k_nan", [](YAML::Node r) { r["k"][0] = std::nan(""); }), "k[0]");
  refused(damaged("k_neg", [](YAML::Node r) { r["k"][1] = -0.5; }), "k[1]");
  refused(
      damaged("depth_neg", [](YAML::Node r) { r["textures"][0]["mirror"]["inv_depth"][3] = -1; }),
      "textures[0].mirror.inv_depth[3]");
  refused(
      damaged("seen_2", [](YAML::Node r) { r["textures"][0]["mirror"]["triangle_seen"][0] = 2; }),
      "textures[0].mirror.triangle_seen[0]");
  refused(damaged("colour", [](YAML::Node r) { r["teeth_bgr"][0] = 300; }), "teeth_bgr");
  refused(damaged("origin_neg", [](YAML::Node r) { r["textures"][0]["direct"]["origin"][1] = -4; }),
          "textures[0].direct.origin");
}

TEST_F(TextureDamage, TruncatedOrEmpty) {
  std::string m = damaged("empty", nullptr);
  std::ofstream(yaml_of(m)) << "";
  refused(m, "format");
  m = damaged("cut", nullptr);
  {
    std::ifstream in(yaml_of(*root_ + "/good/m.yaml"));
    const std::string all(std::istreambuf_iterator<char>(in), {});
    std::ofstream(yaml_of(m)) << all.substr(0, all.size() / 3);
  }
  refused(m, "");
  refused(damaged("no_textures", [](YAML::Node r) { r.remove("textures"); }), "textures");
  refused(damaged("no_uv", [](YAML::Node r) { r["textures"][1]["mirror"].remove("uv"); }),
          "textures[1].mirror.uv");
}

}  // namespace
}  // namespace mother::render
