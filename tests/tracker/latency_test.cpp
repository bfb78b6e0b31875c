// Glass-to-parameters latency (issue 27): the histogram's percentiles on known samples, the
// tracker thread's latencies on a paced fake-device run (one per published frame, ordered
// percentiles, stages that add up), and `mother track --report`'s latency keys — present for a
// paced fake device, null with a reason for a recording. Structure and order only: how small
// the latency is depends on the machine and is measured by scripts/latency.sh, not here.
#include "tracker/latency.hpp"

#include <gtest/gtest.h>
#include <time.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "capture/capture_thread.hpp"
#include "capture/recording.hpp"
#include "capture/source.hpp"
#include "tests/common/run_command.hpp"
#include "tests/common/truth_files.hpp"
#include "tests/tracker/tracker_fixture_util.hpp"
#include "tracker/tracker_thread.hpp"

namespace {

namespace fs = std::filesystem;
using namespace mother;
using namespace mother::tracker;
using tracker_test::fixture;

// No heap inside: adding a sample cannot allocate, and a copy is a plain memcpy.
static_assert(std::is_trivially_copyable_v<LatencyHistogram>);

TEST(LatencyHistogram, PercentilesOfOneToAHundredAreExact) {
  LatencyHistogram h;
  for (int v = 100; v >= 1; --v) h.add(v);  // order does not matter
  const LatencySummary s = h.summary();
  EXPECT_EQ(s.n, 100u);
  EXPECT_EQ(s.p50, 50);  // nearest rank: the 50th smallest
  EXPECT_EQ(s.p95, 95);
  EXPECT_EQ(s.p99, 99);
  EXPECT_EQ(s.max, 100);
  EXPECT_EQ(s.min, 1);
  EXPECT_DOUBLE_EQ(s.mean, 50.5);
  EXPECT_EQ(h.percentile(0), 1);
  EXPECT_EQ(h.percentile(100), 100);
}

TEST(LatencyHistogram, LargeSamplesWithinTheBucketPrecision) {
  // 1 ms .. 100 ms in 1 ms steps, plus one outlier: percentiles within 1/128 of the true sample.
  LatencyHistogram h;
  std::vector<int64_t> v;
  for (int i = 1; i <= 100; ++i) v.push_back(i * 1000 + 7);
  v.push_back(3'000'000);
  for (int64_t x : v) h.add(x);
  const LatencySummary s = h.summary();
  ASSERT_EQ(s.n, 101u);
  // Nearest ranks of 101 samples: 51st, 96th, 100th.
  EXPECT_NEAR(double(s.p50), 51007, 51007 / 128.0);
  EXPECT_NEAR(double(s.p95), 96007, 96007 / 128.0);
  EXPECT_NEAR(double(s.p99), 100007, 100007 / 128.0);
  EXPECT_EQ(s.max, 3'000'000);  // exact
  EXPECT_EQ(s.min, 1007);
  EXPECT_LE(s.p50, s.p95);
  EXPECT_LE(s.p95, s.p99);
  EXPECT_LE(s.p99, s.max);
}

TEST(LatencyHistogram, EdgeCases) {
  LatencyHistogram h;
  EXPECT_EQ(h.summary().n, 0u);
  EXPECT_EQ(h.percentile(50), 0);
  h.add(123'457);  // one sample: every percentile is it (clamped to the recorded range)
  const LatencySummary one = h.summary();
  EXPECT_EQ(one.p50, 123'457);
  EXPECT_EQ(one.p99, 123'457);
  EXPECT_EQ(one.max, 123'457);
  h.clear();
  h.add(-5);  // a clock step backwards counts as 0
  EXPECT_EQ(h.summary().max, 0);
  h.add(int64_t(1) << 40);  // beyond the range: the last bucket, max still exact
  EXPECT_EQ(h.summary().max, int64_t(1) << 40);
  EXPECT_EQ(LatencyHistogram::bucket_of(int64_t(1) << 40), LatencyHistogram::kBuckets - 1);
}

TEST(LatencyHistogram, BucketsTileTheRange) {
  for (int64_t v : {0, 1, 127, 128, 129, 255, 256, 1000, 4095, 4096, 123'456, 99'999'999}) {
    const int b = LatencyHistogram::bucket_of(v);
    EXPECT_LE(LatencyHistogram::bucket_low(b), v) << v;
    EXPECT_LT(v, LatencyHistogram::bucket_low(b) + LatencyHistogram::bucket_width(b)) << v;
    EXPECT_LE(LatencyHistogram::bucket_width(b) * 128, std::max<int64_t>(v, 128)) << v;
  }
  for (int b = 1; b < LatencyHistogram::kBuckets; ++b)
    ASSERT_EQ(LatencyHistogram::bucket_low(b),
              LatencyHistogram::bucket_low(b - 1) + LatencyHistogram::bucket_width(b - 1))
        << b;
}

int64_t monotonic_us() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return int64_t(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}

void expect_ordered(const LatencySummary& s, const char* what) {
  EXPECT_LE(s.min, s.p50) << what;
  EXPECT_LE(s.p50, s.p95) << what;
  EXPECT_LE(s.p95, s.p99) << what;
  EXPECT_LE(s.p99, s.max) << what;
}

// The live path over the paced fake device: its buffers carry the delivery time on
// CLOCK_MONOTONIC, so every published frame has a latency; the outputs keep the recording's
// timestamps (set_published_timestamps).
TEST(TrackerThreadLatency, PacedFakeDeviceGivesOneLatencyPerPublishedFrame) {
  const auto& in = tracker_test::inputs();
  TrackOptions opt;
  opt.use_face_detector = false;
  FrameTracker ft(in.model, in.mesh, in.textures, in.rig, opt);
  Eigen::Isometry3d pose;
  pose.matrix() = in.apa_truth.frames[0].camera_from_head;
  ft.set_initial_pose(pose);
  std::map<uint64_t, int64_t> recorded;
  {
    capture::RecordingReader rd;
    ASSERT_TRUE(rd.open(fixture("apa-ipi-upu.mkv")).ok());
    capture::Frame f;
    while (rd.read(&f).ok()) recorded[f.sequence] = f.timestamp_us;
  }
  capture::SourceOptions so;
  so.paced = true;
  std::unique_ptr<capture::FrameSource> src;
  ASSERT_TRUE(capture::open_source("fake:" + fixture("apa-ipi-upu.mkv"), so, &src).ok());
  capture::LatestSlot<capture::Frame> slot;
  capture::CaptureThread cap(std::move(src), &slot);
  TrackerThread trk(&ft);
  trk.set_published_timestamps(recorded);
  std::vector<TrackResult> results;
  trk.set_consumer([&](const TrackResult& r, const cv::Mat&) {
    results.push_back(r);
    trk.mark_sent();
  });
  const int64_t t0 = monotonic_us();
  ASSERT_TRUE(cap.start().ok());
  trk.start_live(&slot, CLOCK_MONOTONIC, 10);
  trk.join();
  cap.stop();
  const int64_t t1 = monotonic_us();
  ASSERT_TRUE(trk.status().ok()) << trk.status().message;
  const TrackerThreadStats st = trk.stats();
  const TrackerLatency lat = trk.latency();
  ASSERT_EQ(st.fitted, 10u);
  ASSERT_EQ(results.size(), 10u);
  EXPECT_TRUE(lat.valid);
  for (const LatencyHistogram* h :
       {&lat.total, &lat.wait, &lat.decode, &lat.fit, &lat.off_cpu, &lat.publish, &lat.sent})
    EXPECT_EQ(h->count(), st.fitted);
  EXPECT_LE(lat.total_tracking.count(), st.fitted - 1);  // never the first frame
  EXPECT_LE(st.dropped_tracking, st.dropped);
  const LatencySummary total = lat.total.summary(), sent = lat.sent.summary();
  expect_ordered(total, "total");
  expect_ordered(sent, "sent");
  EXPECT_GE(sent.min, total.min);  // the send comes after the publication
  // Every latency lies within the run; the stages are the total's parts.
  EXPECT_GE(total.min, 0);
  EXPECT_LE(total.max, t1 - t0);
  const LatencySummary wait = lat.wait.summary(), dec = lat.decode.summary();
  const LatencySummary fit = lat.fit.summary();
  // Per frame total = wait + decode + fit (one clock, back-to-back readings).
  EXPECT_GE(total.min, wait.min + dec.min + fit.min);
  EXPECT_LE(total.max, wait.max + dec.max + fit.max);
  for (size_t i = 0; i < results.size(); ++i) {
    const TrackResult& r = results[i];
    EXPECT_GE(r.latency_us, 0) << i;
    ASSERT_TRUE(recorded.count(r.sequence)) << r.sequence;
    EXPECT_EQ(r.timestamp_us, recorded[r.sequence]) << i;  // the recording's clock kept
  }
}

// A replay has no arrival time: no arrival-based latency, the stages still counted.
TEST(TrackerThreadLatency, ReplayHasNoArrivalTime) {
  const auto& in = tracker_test::inputs();
  TrackOptions opt;
  opt.use_face_detector = false;
  FrameTracker ft(in.model, in.mesh, in.textures, in.rig, opt);
  std::unique_ptr<capture::FrameSource> src;
  ASSERT_TRUE(capture::open_source("file:" + fixture("apa-ipi-upu.mkv"), {}, &src).ok());
  ASSERT_TRUE(src->start().ok());
  TrackerThread trk(&ft);
  int minus_one = 0;
  trk.set_consumer([&](const TrackResult& r, const cv::Mat&) {
    minus_one += r.latency_us == -1;
    trk.mark_sent();  // a no-op without a clock
  });
  trk.start_replay(src.get(), 3);
  trk.join();
  const TrackerLatency lat = trk.latency();
  EXPECT_FALSE(lat.valid);
  EXPECT_EQ(minus_one, 3);
  EXPECT_EQ(lat.total.count(), 0u);
  EXPECT_EQ(lat.sent.count(), 0u);
  EXPECT_EQ(lat.fit.count(), 3u);
  EXPECT_EQ(lat.decode.count(), 3u);
}

// `mother track --report` on the oracle model (the corpus truth's points, as view_test does).
class TrackLatencyCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = (fs::temp_directory_path() / ("mother_track_latency_" + std::to_string(::getpid())))
               .string();
    fs::create_directories(dir_);
    const std::string bin = MOTHER_BIN, src = MOTHER_SOURCE_DIR;
    const truth_util::TruthFiles tf = truth_util::truth_files(src + "/fixtures/corpus.truth.json");
    auto r =
        testing_util::run_command(bin + " build-model " + tf.points + " --labels " + src +
                                  "/fixtures/corpus.labels.yaml --out " + dir_ + "/model.yaml");
    ASSERT_EQ(r.exit_code, 0) << r.out;
    r = testing_util::run_command(bin + " textures " + src + "/fixtures/corpus.mkv --model " +
                                  dir_ + "/model.yaml --rig " + tf.rig + " --labels " + src +
                                  "/fixtures/corpus.labels.yaml --points " + tf.points);
    ASSERT_EQ(r.exit_code, 0) << r.out;
  }
  static void TearDownTestSuite() {
    if (!std::getenv("MOTHER_KEEP_TEST_FILES")) fs::remove_all(dir_);
  }
  static std::string track(const std::string& source) {
    return std::string(MOTHER_BIN) + " track --source " + source + " --rig " +
           truth_util::truth_files(fixture("apa-ipi-upu.truth.json")).rig + " --model " + dir_ +
           "/model.yaml --quiet";
  }
  static nlohmann::json report(const std::string& path) {
    std::ifstream f(path);
    return nlohmann::json::parse(f, nullptr, false);
  }
  // timestamp_us by sequence from a track CSV (columns: frame, sequence, timestamp_us, ...).
  static std::map<uint64_t, int64_t> csv_timestamps(const std::string& path) {
    std::map<uint64_t, int64_t> m;
    std::ifstream f(path);
    std::string line;
    std::getline(f, line);  // header
    while (std::getline(f, line)) {
      std::stringstream ss(line);
      std::string frame, seq, ts;
      std::getline(ss, frame, ',');
      std::getline(ss, seq, ',');
      std::getline(ss, ts, ',');
      m[std::stoull(seq)] = std::stoll(ts);
    }
    return m;
  }
  static std::string dir_;
};
std::string TrackLatencyCli::dir_;

TEST_F(TrackLatencyCli, PacedFakeDeviceReportsLatencyPerPublishedFrame) {
  const std::string rep = dir_ + "/paced.json", csv = dir_ + "/paced.csv";
  const auto r = testing_util::run_command(track("fake:" + fixture("apa-ipi-upu.mkv")) +
                                           " --realtime --max-frames 12 --osc 127.0.0.1:39599"
                                           " --report " +
                                           rep + " --out " + csv);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("latency (arrival → published)"), std::string::npos) << r.out;
  const nlohmann::json j = report(rep);
  ASSERT_TRUE(j.is_object());
  const uint64_t frames = j["frames"].get<uint64_t>();
  ASSERT_EQ(frames, 12u);
  EXPECT_EQ(j["latency_clock"], "CLOCK_MONOTONIC");
  for (const char* key : {"latency_us", "osc_latency_us"}) {
    const nlohmann::json& l = j[key];
    ASSERT_TRUE(l.is_object()) << key;
    EXPECT_EQ(l["n"].get<uint64_t>(), frames) << key;
    EXPECT_LE(l["p50"].get<int64_t>(), l["p95"].get<int64_t>()) << key;
    EXPECT_LE(l["p95"].get<int64_t>(), l["p99"].get<int64_t>()) << key;
    EXPECT_LE(l["p99"].get<int64_t>(), l["max"].get<int64_t>()) << key;
    EXPECT_GE(l["min"].get<int64_t>(), 0) << key;
  }
  EXPECT_GE(j["osc_latency_us"]["min"].get<int64_t>(), j["latency_us"]["min"].get<int64_t>());
  ASSERT_TRUE(j["latency_tracking_us"].is_object());
  EXPECT_LT(j["latency_tracking_us"]["n"].get<uint64_t>(), frames);
  for (const char* stage : {"wait", "decode", "fit", "off_cpu", "publish"})
    EXPECT_EQ(j["latency_stages_us"][stage]["n"].get<uint64_t>(), frames) << stage;
  // Drops: the latest-wins slot's and the device's make up `dropped`.
  EXPECT_EQ(j["dropped"].get<uint64_t>(),
            j["dropped_slot"].get<uint64_t>() + j["dropped_driver"].get<uint64_t>());
  EXPECT_LE(j["dropped_tracking"].get<uint64_t>(), j["dropped"].get<uint64_t>());
  // The CSV keeps the recording's timestamps (the fake device stamps its delivery time).
  const std::map<uint64_t, int64_t> paced = csv_timestamps(csv);
  ASSERT_EQ(paced.size(), 12u);
  std::map<uint64_t, int64_t> recorded;
  capture::RecordingReader rd;
  ASSERT_TRUE(rd.open(fixture("apa-ipi-upu.mkv")).ok());
  capture::Frame f;
  while (rd.read(&f).ok()) recorded[f.sequence] = f.timestamp_us;
  for (const auto& [seq, ts] : paced) EXPECT_EQ(ts, recorded.at(seq)) << seq;
}

TEST_F(TrackLatencyCli, RecordingsSayWhyTheyHaveNoLatency) {
  for (const std::string& src :
       {"file:" + fixture("apa-ipi-upu.mkv"), "fake:" + fixture("apa-ipi-upu.mkv")}) {
    const std::string rep = dir_ + "/replay.json";
    const auto r = testing_util::run_command(track(src) +
                                             " --max-frames 2 --osc 127.0.0.1:39599"
                                             " --report " +
                                             rep);
    ASSERT_EQ(r.exit_code, 0) << r.out;
    const nlohmann::json j = report(rep);
    ASSERT_TRUE(j.is_object()) << src;
    EXPECT_TRUE(j["latency_us"].is_null()) << src;
    EXPECT_TRUE(j["osc_latency_us"].is_null()) << src;
    EXPECT_FALSE(j["latency_note"].get<std::string>().empty()) << src;
    EXPECT_EQ(j["latency_stages_us"]["fit"]["n"].get<uint64_t>(), 2u) << src;
    EXPECT_FALSE(j.contains("latency_clock")) << src;
  }
}

}  // namespace
