// CSV / JSON-lines columns and values; VMC over OSC received by a liblo server on loopback.
#include <gtest/gtest.h>
#include <lo/lo.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>
#include <vector>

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
            "status,latency_us");
  std::vector<std::string> cells;
  std::stringstream ss(row);
  for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
  ASSERT_EQ(cells.size(), 21u);
  EXPECT_EQ(cells[0], "3");
  EXPECT_EQ(cells[1], "7");
  EXPECT_DOUBLE_EQ(std::stod(cells[3]), 1.5);
  EXPECT_NEAR(std::stod(cells[10]), 0.1 * 180 / M_PI, 1e-3);  // ry
  EXPECT_NEAR(std::stod(cells[14]), 480, 1e-3);               // tz
  EXPECT_EQ(cells[19], "recovered");
  EXPECT_EQ(cells[20], "4321");
  EXPECT_FALSE(w.open("/nonexistent-dir/x.csv").ok());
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
    for (int k = 0; k < argc; ++k) {
      if (types[k] == 's') m.s.push_back(&argv[k]->s);
      if (types[k] == 'f') m.f.push_back(argv[k]->f);
      if (types[k] == 'i') m.i.push_back(argv[k]->i);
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
      if (rx.msgs.size() >= 11) break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  lo_server_thread_stop(st);
  lo_server_thread_free(st);
  ASSERT_EQ(rx.msgs.size(), 11u);
  for (int k = 0; k < 7; ++k) {
    EXPECT_EQ(rx.msgs[k].path, "/VMC/Ext/Blend/Val");
    EXPECT_EQ(rx.msgs[k].types, "sf");
  }
  EXPECT_EQ(rx.msgs[0].s[0], "jawOpen");
  EXPECT_NEAR(rx.msgs[0].f[0], 0.5f, 1e-6);  // 1.5 SD / 3
  EXPECT_EQ(rx.msgs[4].s[0], "mouthClose");
  EXPECT_NEAR(rx.msgs[4].f[0], 2.0f / 3, 1e-6);
  EXPECT_EQ(rx.msgs[2].s[0], "mouthPucker");
  EXPECT_NEAR(rx.msgs[2].f[0], 0.0f, 1e-6);  // protrusion −0.25 clamps to 0
  EXPECT_EQ(rx.msgs[7].path, "/VMC/Ext/Blend/Apply");
  EXPECT_EQ(rx.msgs[8].path, "/VMC/Ext/Bone/Pos");
  EXPECT_EQ(rx.msgs[8].types, "sfffffff");
  EXPECT_EQ(rx.msgs[8].s[0], "Head");
  EXPECT_NEAR(rx.msgs[8].f[2], 0.48f, 1e-6);   // z, metres
  EXPECT_NEAR(rx.msgs[8].f[1], -0.02f, 1e-6);  // y up = −camera y
  EXPECT_EQ(rx.msgs[9].path, "/VMC/Ext/OK");
  EXPECT_EQ(rx.msgs[9].types, "i");
  EXPECT_EQ(rx.msgs[10].path, "/VMC/Ext/T");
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

}  // namespace
