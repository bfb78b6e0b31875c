// CSV / JSON-lines columns and values; VMC over OSC received by a liblo server on loopback.
#include <gtest/gtest.h>
#include <lo/lo.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>
#include <vector>

#include "render/avatar_params.hpp"
#include "tracker/options.hpp"
#include "tracker/vmc.hpp"
#include "tracker/writers.hpp"

namespace {

using namespace mother;
using namespace mother::tracker;

TrackResult sample_result() {
  TrackResult r;
  r.frame = 3, r.sequence = 7, r.timestamp_us = 1280000;
  r.params << 1.5, -0.25, 2.0, 0.5, 0.75, -1;
  r.camera_from_head = Eigen::Isometry3d::Identity();
  r.camera_from_head.linear() = Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()).toRotationMatrix();
  r.camera_from_head.translation() = Eigen::Vector3d(-10, 20, 480);
  r.rms_view = {11.5, 13.25};
  r.rms = 12.5;
  r.iterations = 9;
  r.status = TrackStatus::kRecovered;
  r.latency_us = 4321;
  r.lip_aperture_mm = 7.25, r.lip_width_mm = 48.5;
  return r;
}

TEST(Writers, CsvHasTheColumnsInOrderAndTheValues) {
  const std::string path = testing::TempDir() + "/trk.csv";
  CsvWriter w;
  ASSERT_TRUE(w.open(path).ok());
  w.write(sample_result());
  ASSERT_TRUE(w.close().ok());
  std::ifstream f(path);
  std::string header, row;
  std::getline(f, header);
  std::getline(f, row);
  EXPECT_EQ(header,
            "frame,sequence,timestamp_us,jaw_opening,lip_protrusion,lip_closing,lip_raising,"
            "jaw_advance,pharyngeal,rx,ry,rz,tx,ty,tz,rms_direct,rms_mirror,rms,iterations,"
            "status,latency_us,lip_aperture_mm,lip_width_mm");
  std::vector<std::string> cells;
  std::stringstream ss(row);
  for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
  ASSERT_EQ(cells.size(), 23u);
  ASSERT_EQ(csv_columns().size(), 23u);
  EXPECT_EQ(cells[0], "3");
  EXPECT_EQ(cells[1], "7");
  EXPECT_DOUBLE_EQ(std::stod(cells[3]), 1.5);
  EXPECT_NEAR(std::stod(cells[10]), 0.1 * 180 / M_PI, 1e-3);  // ry
  EXPECT_NEAR(std::stod(cells[14]), 480, 1e-3);               // tz
  EXPECT_EQ(cells[19], "recovered");
  EXPECT_EQ(cells[20], "4321");
  EXPECT_EQ(cells[21], "7.250");   // lip_aperture_mm
  EXPECT_EQ(cells[22], "48.500");  // lip_width_mm
  EXPECT_FALSE(w.open("/nonexistent-dir/x.csv").ok());
}

// A result whose lips were never measured (TrackResult's NaN default) writes "nan" in the CSV
// and null in the JSON lines, not a number that could be taken for a measure; the avatar's
// parameter reader takes the new columns (it goes by name).
TEST(Writers, UnmeasuredLipsAreNanAndTheReadersTakeTheColumns) {
  const std::string csv_path = testing::TempDir() + "/trk_nan.csv";
  const std::string jsonl_path = testing::TempDir() + "/trk_nan.jsonl";
  TrackResult r = sample_result();
  r.lip_aperture_mm = TrackResult().lip_aperture_mm;
  r.lip_width_mm = -TrackResult().lip_width_mm;  // "-nan" from printf: must not appear
  CsvWriter c;
  JsonlWriter j;
  ASSERT_TRUE(c.open(csv_path).ok());
  ASSERT_TRUE(j.open(jsonl_path).ok());
  c.write(sample_result());
  r.frame = 4, r.sequence = 8, r.timestamp_us += 40000;
  c.write(r);
  j.write(r);
  ASSERT_TRUE(c.close().ok());
  ASSERT_TRUE(j.close().ok());
  std::ifstream f(csv_path);
  std::string line;
  std::getline(f, line);
  std::getline(f, line);
  std::getline(f, line);
  EXPECT_EQ(line.substr(line.size() - 8), ",nan,nan") << line;
  std::ifstream jf(jsonl_path);
  std::getline(jf, line);
  const auto js = nlohmann::json::parse(line);
  EXPECT_TRUE(js["lip_aperture_mm"].is_null());
  EXPECT_TRUE(js["lip_width_mm"].is_null());
  // (speech::load_track_csv, not linked here, is checked through `mother export --params`.)
  std::vector<render::ParamSample> seq;
  const base::Status s2 = render::load_param_csv(csv_path, &seq);
  ASSERT_TRUE(s2.ok()) << s2.message;
  ASSERT_EQ(seq.size(), 2u);
  EXPECT_DOUBLE_EQ(seq[1].params[model::kJawOpening], 1.5);
}

TEST(Writers, JsonLinesParse) {
  const std::string path = testing::TempDir() + "/trk.jsonl";
  JsonlWriter w;
  ASSERT_TRUE(w.open(path).ok());
  w.write(sample_result());
  w.write(sample_result());
  ASSERT_TRUE(w.close().ok());
  std::ifstream f(path);
  int n = 0;
  for (std::string line; std::getline(f, line); ++n) {
    const auto j = nlohmann::json::parse(line);
    EXPECT_EQ(j["sequence"], 7);
    EXPECT_DOUBLE_EQ(j["params"]["lip_closing"].get<double>(), 2.0);
    EXPECT_EQ(j["status"], "recovered");
    EXPECT_DOUBLE_EQ(j["lip_aperture_mm"].get<double>(), 7.25);
    EXPECT_DOUBLE_EQ(j["lip_width_mm"].get<double>(), 48.5);
  }
  EXPECT_EQ(n, 2);
}

TEST(Options, CheckRejectsBadValues) {
  TrackOptions o;
  std::string why;
  EXPECT_TRUE(o.check(&why)) << why;
  o.levels = 0;
  EXPECT_FALSE(o.check(&why));
  o = TrackOptions();
  o.smooth_alpha = 0;
  EXPECT_FALSE(o.check(&why));
  Method m;
  EXPECT_TRUE(parse_method("seed", &m));
  EXPECT_EQ(m, Method::kSeed);
  EXPECT_FALSE(parse_method("newton", &m));
}

struct Msg {
  std::string path, types;
  std::vector<std::string> s;
  std::vector<float> f;
  std::vector<int> i;
};

struct Receiver {
  std::mutex mu;
  std::vector<Msg> msgs;
  static int handler(const char* path, const char* types, lo_arg** argv, int argc, lo_message,
                     void* data) {
    auto* self = static_cast<Receiver*>(data);
    Msg m;
    m.path = path;
    m.types = types;
    // liblo's argument pointers are 4-byte aligned into the message; lo_arg (a union with
    // 8-byte members) must not be read through them: copy the bytes.
    for (int k = 0; k < argc; ++k) {
      const char* raw = reinterpret_cast<const char*>(argv[k]);
      if (types[k] == 's') m.s.push_back(raw);
      if (types[k] == 'f') {
        float v = 0;
        std::memcpy(&v, raw, sizeof v);
        m.f.push_back(v);
      }
      if (types[k] == 'i') {
        int32_t v = 0;
        std::memcpy(&v, raw, sizeof v);
        m.i.push_back(v);
      }
    }
    std::lock_guard<std::mutex> lock(self->mu);
    self->msgs.push_back(m);
    return 0;
  }
};

TEST(Vmc, BundleArrivesWithTheVmcMessagesAndTypes) {
  Receiver rx;
  lo_server_thread st = lo_server_thread_new(nullptr, nullptr);  // any free port
  ASSERT_NE(st, nullptr);
  lo_server_thread_add_method(st, nullptr, nullptr, &Receiver::handler, &rx);
  ASSERT_EQ(lo_server_thread_start(st), 0);
  const int port = lo_server_thread_get_port(st);
  VmcSender tx;
  ASSERT_TRUE(tx.open("127.0.0.1:" + std::to_string(port), false).ok());
  TrackResult r = sample_result();
  ASSERT_TRUE(tx.send(r));
  for (int k = 0; k < 200; ++k) {
    {
      std::lock_guard<std::mutex> lock(rx.mu);
      if (rx.msgs.size() >= 17) break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  lo_server_thread_stop(st);
  lo_server_thread_free(st);
  ASSERT_EQ(rx.msgs.size(), size_t(kVmcBlendshapes + 4));
  ASSERT_EQ(kVmcBlendshapes, 13);
  for (int k = 0; k < kVmcBlendshapes; ++k) {
    EXPECT_EQ(rx.msgs[k].path, "/VMC/Ext/Blend/Val");
    EXPECT_EQ(rx.msgs[k].types, "sf");
  }
  EXPECT_EQ(rx.msgs[0].s[0], "jawOpen");
  EXPECT_NEAR(rx.msgs[0].f[0], 0.5f, 1e-6);  // 1.5 SD / 3
  EXPECT_EQ(rx.msgs[4].s[0], "mouthClose");
  EXPECT_NEAR(rx.msgs[4].f[0], 2.0f / 3, 1e-6);
  EXPECT_EQ(rx.msgs[2].s[0], "mouthPucker");
  EXPECT_NEAR(rx.msgs[2].f[0], 0.0f, 1e-6);  // protrusion −0.25 clamps to 0
  // The names in the table's order (vmc.hpp), and values of the new ones for (1.5, −0.25, 2.0,
  // 0.5, 0.75, −1): spreading from the negative protrusion, the lower lip rolled in by the
  // raising, no lowering (closing > 0) and no shrug (raising > 0).
  const char* names[] = {
      "jawOpen",           "jawForward",         "mouthPucker",         "mouthFunnel",
      "mouthClose",        "mouthUpperUpLeft",   "mouthUpperUpRight",   "mouthStretchLeft",
      "mouthStretchRight", "mouthLowerDownLeft", "mouthLowerDownRight", "mouthRollLower",
      "mouthShrugLower"};
  for (int k = 0; k < kVmcBlendshapes; ++k) EXPECT_EQ(rx.msgs[k].s[0], names[k]) << k;
  EXPECT_NEAR(rx.msgs[7].f[0], 0.25f / 3, 1e-6);  // mouthStretchLeft
  EXPECT_NEAR(rx.msgs[8].f[0], 0.25f / 3, 1e-6);  // mouthStretchRight
  EXPECT_NEAR(rx.msgs[9].f[0], 0.0f, 1e-6);       // mouthLowerDownLeft
  EXPECT_NEAR(rx.msgs[11].f[0], 0.5f / 3, 1e-6);  // mouthRollLower
  EXPECT_NEAR(rx.msgs[12].f[0], 0.0f, 1e-6);      // mouthShrugLower
  const size_t head = kVmcBlendshapes + 1;
  EXPECT_EQ(rx.msgs[head - 1].path, "/VMC/Ext/Blend/Apply");
  EXPECT_EQ(rx.msgs[head].path, "/VMC/Ext/Bone/Pos");
  EXPECT_EQ(rx.msgs[head].types, "sfffffff");
  EXPECT_EQ(rx.msgs[head].s[0], "Head");
  EXPECT_NEAR(rx.msgs[head].f[2], 0.48f, 1e-6);   // z, metres
  EXPECT_NEAR(rx.msgs[head].f[1], -0.02f, 1e-6);  // y up = −camera y
  EXPECT_EQ(rx.msgs[head + 1].path, "/VMC/Ext/OK");
  EXPECT_EQ(rx.msgs[head + 1].types, "i");
  EXPECT_EQ(rx.msgs[head + 2].path, "/VMC/Ext/T");
}

TEST(Vmc, FacingTheCameraIsTheIdentityAndMirrorSwapsSides) {
  Eigen::Isometry3d facing = Eigen::Isometry3d::Identity();
  facing.linear().col(0) = Eigen::Vector3d(0, 0, -1);
  facing.linear().col(1) = Eigen::Vector3d(1, 0, 0);
  facing.linear().col(2) = Eigen::Vector3d(0, -1, 0);
  facing.translation() = Eigen::Vector3d(30, 0, 500);
  Eigen::Vector3f p;
  Eigen::Vector4f q;
  vmc_head_pose(facing, false, &p, &q);
  EXPECT_NEAR(std::abs(q[3]), 1.0f, 1e-6);
  EXPECT_NEAR(p[0], 0.03f, 1e-6);
  vmc_head_pose(facing, true, &p, &q);
  EXPECT_NEAR(p[0], -0.03f, 1e-6);
  // A turn about the vertical axis changes sign in the mirror.
  Eigen::Isometry3d turned = facing;
  turned.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()) * facing.linear();
  Eigen::Vector4f a, b;
  vmc_head_pose(turned, false, &p, &a);
  vmc_head_pose(turned, true, &p, &b);
  EXPECT_NEAR(a[1], -b[1], 1e-6);
  EXPECT_GT(std::abs(a[1]), 0.1f);
  model::Params prm = model::Params::Zero();
  const VmcBlend n = vmc_blendshapes(prm, false), m = vmc_blendshapes(prm, true);
  EXPECT_STREQ(n.values[5].first, "mouthUpperUpLeft");
  EXPECT_STREQ(m.values[5].first, "mouthUpperUpRight");
}

// Each parameter's sign drives its row of vmc.hpp's table, at 1/3 per SD, clamped to [0, 1].
TEST(Vmc, BlendshapesFollowTheTable) {
  auto value = [](const VmcBlend& b, const std::string& name) {
    for (const auto& [n, v] : b.values)
      if (name == n) return double(v);
    ADD_FAILURE() << "no blendshape " << name;
    return -1.0;
  };
  model::Params p = model::Params::Zero();
  VmcBlend b = vmc_blendshapes(p, false);
  for (const auto& [n, v] : b.values) EXPECT_EQ(v, 0.0f) << n;  // neutral: every shape at 0
  // Spread, parted, labiodental-free lips: [i]-like negative protrusion, negative closing and
  // negative raising.
  p << 0.6, -1.5, -0.9, -2.4, -1, 2;
  b = vmc_blendshapes(p, false);
  EXPECT_NEAR(value(b, "jawOpen"), 0.2, 1e-6);
  EXPECT_NEAR(value(b, "jawForward"), 0.0, 1e-6);  // retraction: no ARKit shape
  EXPECT_NEAR(value(b, "mouthPucker"), 0.0, 1e-6);
  EXPECT_NEAR(value(b, "mouthFunnel"), 0.0, 1e-6);
  EXPECT_NEAR(value(b, "mouthStretchLeft"), 0.5, 1e-6);
  EXPECT_NEAR(value(b, "mouthStretchRight"), 0.5, 1e-6);
  EXPECT_NEAR(value(b, "mouthClose"), 0.0, 1e-6);
  EXPECT_NEAR(value(b, "mouthLowerDownLeft"), 0.3, 1e-6);
  EXPECT_NEAR(value(b, "mouthLowerDownRight"), 0.3, 1e-6);
  EXPECT_NEAR(value(b, "mouthUpperUpLeft"), 0.0, 1e-6);
  EXPECT_NEAR(value(b, "mouthRollLower"), 0.0, 1e-6);
  EXPECT_NEAR(value(b, "mouthShrugLower"), 0.8, 1e-6);
  // Rounded, closed, labiodental, far out of range: the opposite rows, clamped at 1.
  p << 5, 4, 1.5, 1.2, 0.3, -2;
  b = vmc_blendshapes(p, false);
  EXPECT_NEAR(value(b, "jawOpen"), 1.0, 1e-6);
  EXPECT_NEAR(value(b, "jawForward"), 0.1, 1e-6);
  EXPECT_NEAR(value(b, "mouthPucker"), 1.0, 1e-6);
  EXPECT_NEAR(value(b, "mouthFunnel"), 4 * 0.5 / 3, 1e-6);  // the protrusion left open
  EXPECT_NEAR(value(b, "mouthClose"), 0.5, 1e-6);
  EXPECT_NEAR(value(b, "mouthStretchLeft"), 0.0, 1e-6);
  EXPECT_NEAR(value(b, "mouthLowerDownRight"), 0.0, 1e-6);
  EXPECT_NEAR(value(b, "mouthUpperUpLeft"), 0.4, 1e-6);
  EXPECT_NEAR(value(b, "mouthRollLower"), 0.4, 1e-6);
  EXPECT_NEAR(value(b, "mouthShrugLower"), 0.0, 1e-6);
  for (const auto& [n, v] : b.values) {
    EXPECT_GE(v, 0.0f) << n;
    EXPECT_LE(v, 1.0f) << n;
  }
  // Names are unique ARKit names.
  std::set<std::string> seen;
  for (const auto& [n, v] : b.values) EXPECT_TRUE(seen.insert(n).second) << n;
}

// `mirror` swaps every Left/Right name (and nothing else): same values in the same slots.
TEST(Vmc, MirrorSwapsLeftAndRight) {
  model::Params p;
  p << 1, -2, -1, 0.5, 0.2, 0;
  const VmcBlend n = vmc_blendshapes(p, false), m = vmc_blendshapes(p, true);
  int swapped = 0;
  for (int k = 0; k < kVmcBlendshapes; ++k) {
    const std::string a = n.values[size_t(k)].first, b = m.values[size_t(k)].first;
    EXPECT_EQ(n.values[size_t(k)].second, m.values[size_t(k)].second) << a;
    std::string expect = a;
    if (const size_t at = a.find("Left"); at != std::string::npos) {
      expect.replace(at, 4, "Right");
    } else if (const size_t at2 = a.find("Right"); at2 != std::string::npos) {
      expect.replace(at2, 5, "Left");
    }
    swapped += expect != a;
    EXPECT_EQ(b, expect) << k;
  }
  EXPECT_EQ(swapped, 6);  // mouthUpperUp, mouthStretch, mouthLowerDown pairs
  EXPECT_STREQ(m.values[7].first, "mouthStretchRight");
  EXPECT_STREQ(m.values[9].first, "mouthLowerDownRight");
}

}  // namespace
