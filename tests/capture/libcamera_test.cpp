// The libcamera backend: what runs without a camera (enumeration, error messages, format and
// control-name mapping), and a capture test on the first camera when the machine has one.
#include <gtest/gtest.h>

#include <cctype>
#include <chrono>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "capture/devices.hpp"
#include "capture/frame.hpp"
#include "capture/libcamera_source.hpp"

namespace mother::capture {
namespace {

std::vector<DeviceDescription> libcamera_devices() {
  std::vector<DeviceDescription> devs;
  Status s = list_libcamera_devices(&devs);
  EXPECT_TRUE(s.ok()) << s.message;
  return devs;
}

Frame numbered(uint64_t seq, size_t bytes = 16) {
  Frame f;
  f.sequence = seq;
  f.payload.assign(bytes, uint8_t(seq));
  return f;
}

TEST(FrameHandoff, CountsSequenceGapsAndHandlesWrapAndRestart) {
  FrameHandoff h(4);
  EXPECT_EQ(h.sequence(5), 5u);
  EXPECT_EQ(h.sequence(6), 6u);
  EXPECT_EQ(h.sequence(9), 9u);  // 7 and 8 dropped by the driver
  EXPECT_EQ(h.stats().driver_dropped, 2u);
  FrameHandoff w(4);
  EXPECT_EQ(w.sequence(0xfffffffeu), 0xfffffffeu);
  EXPECT_EQ(w.sequence(0xffffffffu), 0xffffffffu);
  EXPECT_EQ(w.sequence(0), 0x100000000u);  // wrap-around is not a drop
  EXPECT_EQ(w.sequence(2), 0x100000002u);
  EXPECT_EQ(w.stats().driver_dropped, 1u);
  // A driver that restarts its count keeps our numbering monotonic and counts nothing.
  EXPECT_EQ(w.sequence(0), 0x100000003u);
  EXPECT_EQ(w.sequence(1), 0x100000004u);
  EXPECT_EQ(w.stats().driver_dropped, 1u);
}

TEST(FrameHandoff, SlowConsumerLosesTheOldestFramesOnly) {
  FrameHandoff h(2);
  for (uint64_t s = 1; s <= 5; ++s) h.push(numbered(s));
  Frame f;
  ASSERT_TRUE(h.pop(&f, 0, "cam").ok());
  EXPECT_EQ(f.sequence, 4u);
  ASSERT_TRUE(h.pop(&f, 0, "cam").ok());
  EXPECT_EQ(f.sequence, 5u);
  EXPECT_EQ(f.payload, std::vector<uint8_t>(16, 5));
  EXPECT_TRUE(h.pop(&f, 0, "cam").is_timeout());
  EXPECT_EQ(h.stats().driver_dropped, 3u);
  EXPECT_EQ(h.stats().delivered, 2u);
}

TEST(FrameHandoff, TimesOutNamingTheSourceAndRecyclesBuffers) {
  FrameHandoff h(3);
  Frame f;
  f.payload.reserve(4096);
  auto t0 = std::chrono::steady_clock::now();
  Status s = h.pop(&f, 30, "libcamera:cam7");
  EXPECT_GE(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(25));
  EXPECT_TRUE(s.is_timeout());
  EXPECT_NE(s.message.find("libcamera:cam7"), std::string::npos) << s.message;
  h.push(numbered(1));
  ASSERT_TRUE(h.pop(&f, 0, "x").ok());
  // The consumer's previous payload storage comes back to the producer.
  EXPECT_GE(h.spare_buffer().capacity(), 4096u);
  EXPECT_EQ(h.spare_buffer().capacity(), 0u);
}

TEST(FrameHandoff, ErrorComesAfterQueuedFramesAndSticks) {
  FrameHandoff h(3);
  h.push(numbered(1));
  h.fail(Status::Error(ENODEV, "libcamera camera 'c' (M) disconnected"));
  h.fail(Status::Error(EIO, "later error"));
  Frame f;
  ASSERT_TRUE(h.pop(&f, 0, "x").ok());
  EXPECT_EQ(f.sequence, 1u);
  for (int i = 0; i < 2; ++i) {
    Status s = h.pop(&f, 1000, "x");  // returns at once: no waiting for the timeout
    EXPECT_EQ(s.code, ENODEV);
    EXPECT_NE(s.message.find("disconnected"), std::string::npos);
  }
}

TEST(FrameHandoff, NotesAreCollectedOnce) {
  FrameHandoff h;
  h.note("lock_exposure", "auto exposure off");
  auto notes = h.take_notes();
  EXPECT_EQ(notes.at("lock_exposure"), "auto exposure off");
  EXPECT_TRUE(h.take_notes().empty());
}

TEST(FrameHandoff, ProducerThreadAndConsumerAgree) {
  FrameHandoff h(3);
  constexpr uint32_t kFrames = 300;
  std::thread producer([&] {
    for (uint32_t i = 0; i < kFrames; ++i) {
      Frame f = numbered(h.sequence(i), 0);
      f.payload = h.spare_buffer();
      f.payload.assign(1000, uint8_t(i));
      h.push(std::move(f));
      if (i % 50 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    h.fail(Status::End("done"));
  });
  Frame f;
  uint64_t last = 0, got = 0;
  Status s;
  while ((s = h.pop(&f, 2000, "x")).ok()) {
    if (got++ > 0) {
      EXPECT_GT(f.sequence, last);
    }
    last = f.sequence;
    EXPECT_EQ(f.payload, std::vector<uint8_t>(1000, uint8_t(f.sequence)));
  }
  producer.join();
  EXPECT_TRUE(s.is_end()) << s.message;
  EXPECT_EQ(last, kFrames - 1);
  EXPECT_EQ(got + h.stats().driver_dropped, kFrames);
  EXPECT_EQ(h.stats().delivered, got);
}

TEST(LibcameraDevices, EnumerationIsOkAndDescriptionsAreWellFormed) {
  for (const DeviceDescription& d : libcamera_devices()) {
    EXPECT_EQ(d.backend, "libcamera");
    EXPECT_EQ(d.spec.rfind("libcamera:", 0), 0u) << d.spec;
    EXPECT_GT(d.spec.size(), std::string("libcamera:").size());
    EXPECT_FALSE(d.name.empty()) << d.spec;
    if (d.error.empty()) {
      EXPECT_FALSE(d.formats.empty()) << d.spec;
    }
    for (const FormatDescription& f : d.formats) {
      EXPECT_NE(f.fourcc, 0u);
      EXPECT_FALSE(f.description.empty());
      for (const FrameSizeDescription& s : f.sizes) {
        EXPECT_GT(s.width, 0);
        EXPECT_GT(s.height, 0);
        for (double fps : s.fps) EXPECT_GT(fps, 0);
      }
    }
    for (const ControlDescription& c : d.controls) {
      EXPECT_FALSE(c.name.empty());
      for (char ch : c.name) EXPECT_FALSE(std::isupper(static_cast<unsigned char>(ch))) << c.name;
      EXPECT_LE(c.minimum, c.maximum) << c.name;
    }
  }
}

TEST(LibcameraDevices, AppendsAndRepeatsConsistently) {
  std::vector<DeviceDescription> devs(1);
  devs[0].spec = "earlier entry";
  ASSERT_TRUE(list_libcamera_devices(&devs).ok());
  EXPECT_EQ(devs[0].spec, "earlier entry");
  // The shared CameraManager is started once: a second enumeration sees the same cameras.
  std::vector<DeviceDescription> again;
  ASSERT_TRUE(list_libcamera_devices(&again).ok());
  ASSERT_EQ(again.size() + 1, devs.size());
  for (size_t i = 0; i < again.size(); ++i) EXPECT_EQ(again[i].spec, devs[i + 1].spec);
}

TEST(LibcameraSource, MissingCameraNamesTheId) {
  std::unique_ptr<FrameSource> src;
  Status s = open_libcamera_source("no-such-camera-42", {}, &src);
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(src, nullptr);
  EXPECT_EQ(s.exit_code(), 2) << s.message;
  EXPECT_NE(s.message.find("no-such-camera-42"), std::string::npos) << s.message;
#if MOTHER_HAVE_LIBCAMERA
  EXPECT_EQ(s.code, ENODEV) << s.message;
#endif
}

TEST(LibcameraSource, IndexBeyondTheListIsRefused) {
  std::unique_ptr<FrameSource> src;
  Status s = open_libcamera_source("999", {}, &src);
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.exit_code(), 2);
  EXPECT_NE(s.message.find("libcamera:999"), std::string::npos) << s.message;
}

TEST(LibcameraSource, NoCamerasIsAClearError) {
#if !MOTHER_HAVE_LIBCAMERA
  GTEST_SKIP() << "built without libcamera";
#else
  if (!libcamera_devices().empty()) GTEST_SKIP() << "this machine has libcamera cameras";
  std::unique_ptr<FrameSource> src;
  Status s = open_libcamera_source("0", {}, &src);
  EXPECT_EQ(s.code, ENODEV);
  EXPECT_EQ(s.exit_code(), 2);
  EXPECT_NE(s.message.find("no libcamera cameras"), std::string::npos) << s.message;
  EXPECT_EQ(s.message.rfind("libcamera:0: ", 0), 0u) << s.message;
#endif
}

TEST(LibcameraSource, BadOptionsAreRefusedBeforeTouchingCameras) {
#if !MOTHER_HAVE_LIBCAMERA
  GTEST_SKIP() << "built without libcamera";
#else
  SourceOptions o;
  o.buffer_count = 0;
  std::unique_ptr<FrameSource> src;
  Status s = open_libcamera_source("0", o, &src);
  EXPECT_EQ(s.code, Status::kBadInput) << s.message;
  EXPECT_NE(s.message.find("buffer_count"), std::string::npos) << s.message;
#endif
}

#if MOTHER_HAVE_LIBCAMERA
TEST(LibcameraFormats, FourccMapsBothWays) {
  EXPECT_EQ(libcamera_fourcc_from_fourcc(kFourccMJPG), make_fourcc('M', 'J', 'P', 'G'));
  EXPECT_EQ(libcamera_fourcc_from_fourcc(kFourccYUYV), make_fourcc('Y', 'U', 'Y', 'V'));
  EXPECT_EQ(libcamera_fourcc_from_fourcc(kFourccNV12), make_fourcc('N', 'V', '1', '2'));
  // DRM names little-endian words: RGB888 ("RG24") is B, G, R in memory, i.e. V4L2's BGR3.
  EXPECT_EQ(libcamera_fourcc_from_fourcc(kFourccBGR3), make_fourcc('R', 'G', '2', '4'));
  EXPECT_EQ(libcamera_fourcc_from_fourcc(kFourccGREY), make_fourcc('R', '8', ' ', ' '));
  for (uint32_t f : {kFourccMJPG, kFourccYUYV, kFourccNV12, kFourccBGR3, kFourccGREY})
    EXPECT_EQ(fourcc_from_libcamera_fourcc(libcamera_fourcc_from_fourcc(f)), f)
        << fourcc_to_string(f);
  EXPECT_EQ(libcamera_fourcc_from_fourcc(make_fourcc('H', '2', '6', '4')), 0u);
  EXPECT_EQ(libcamera_fourcc_from_fourcc(0), 0u);
  EXPECT_EQ(fourcc_from_libcamera_fourcc(make_fourcc('B', 'A', '8', '1')), 0u);  // SBGGR8
  EXPECT_EQ(fourcc_from_libcamera_fourcc(make_fourcc('B', 'G', '2', '4')), 0u);  // BGR888 ≠ BGR3
  EXPECT_EQ(fourcc_from_libcamera_fourcc(make_fourcc('N', 'V', '1', '2'), 1), 0u);  // modifier
}

TEST(LibcameraControls, NamesAreNormalisedLikeV4l2Names) {
  EXPECT_EQ(normalise_libcamera_control_name("ExposureTime"), "exposure_time");
  EXPECT_EQ(normalise_libcamera_control_name("AeEnable"), "ae_enable");
  EXPECT_EQ(normalise_libcamera_control_name("FrameDurationLimits"), "frame_duration_limits");
  EXPECT_EQ(normalise_libcamera_control_name("HDRMode"), "hdr_mode");
  EXPECT_EQ(normalise_libcamera_control_name("Brightness"), "brightness");
  EXPECT_EQ(normalise_libcamera_control_name("AfMode"), "af_mode");
  EXPECT_EQ(normalise_libcamera_control_name(""), "");
}

TEST(LibcameraControls, ParsesNamesAgainstLibcamerasTable) {
  LibcameraControlName c;
  ASSERT_TRUE(parse_libcamera_control_name("exposure_time", &c).ok());
  EXPECT_EQ(c.libcamera_name, "ExposureTime");
  EXPECT_EQ(c.type, "int");
  EXPECT_EQ(c.scale, 1);
  ASSERT_TRUE(parse_libcamera_control_name("ae_enable", &c).ok());
  EXPECT_EQ(c.libcamera_name, "AeEnable");
  EXPECT_EQ(c.type, "bool");
  ASSERT_TRUE(parse_libcamera_control_name("analogue_gain", &c).ok());
  EXPECT_EQ(c.type, "float");
  EXPECT_EQ(c.scale, 1);
  ASSERT_TRUE(parse_libcamera_control_name("brightness_milli", &c).ok());
  EXPECT_EQ(c.libcamera_name, "Brightness");
  EXPECT_DOUBLE_EQ(c.scale, 0.001);
  ASSERT_TRUE(parse_libcamera_control_name("colour_gains", &c).ok());
  EXPECT_EQ(c.type, "array");
  ASSERT_TRUE(parse_libcamera_control_name("frame_duration_limits", &c).ok());
  EXPECT_EQ(c.type, "array");

  Status s = parse_libcamera_control_name("exposure_time_milli", &c);
  EXPECT_EQ(s.code, Status::kBadInput);
  EXPECT_NE(s.message.find("float"), std::string::npos) << s.message;
  s = parse_libcamera_control_name("warp_drive", &c);
  EXPECT_EQ(s.code, Status::kBadInput);
  EXPECT_NE(s.message.find("warp_drive"), std::string::npos) << s.message;
  // Only the normalised spelling is accepted, as for V4L2 controls.
  EXPECT_FALSE(parse_libcamera_control_name("ExposureTime", &c).ok());
}
#endif

// Needs a camera libcamera can drive; skipped on machines without one (CI, containers).
TEST(LibcameraHardware, GrabsFramesFromTheFirstCamera) {
  std::vector<DeviceDescription> devs = libcamera_devices();
  if (devs.empty()) GTEST_SKIP() << "no libcamera camera on this machine";
  SourceOptions o;
  o.buffer_count = 4;
  o.lock_exposure = true;
  std::unique_ptr<FrameSource> src;
  Status s = open_libcamera_source("0", o, &src);
  ASSERT_TRUE(s.ok()) << s.message;
  EXPECT_EQ(src->info().kind, "libcamera");
  EXPECT_GT(src->info().width, 0);
  EXPECT_GT(src->info().height, 0);
  EXPECT_NE(src->info().fourcc, 0u);
  EXPECT_GE(src->info().buffer_count, 1);
  ASSERT_TRUE(src->start().ok());
  Frame f;
  uint64_t last_seq = 0;
  int64_t last_ts = 0;
  const int kFrames = kLockSettleFrames + 5;
  for (int i = 0; i < kFrames; ++i) {
    s = src->next(&f, 3000);
    ASSERT_TRUE(s.ok()) << "frame " << i << ": " << s.message;
    EXPECT_FALSE(f.payload.empty());
    EXPECT_EQ(f.width, src->info().width);
    size_t want = image_bytes(f.fourcc, f.width, f.height, f.stride);
    if (want) {
      EXPECT_GE(f.payload.size(), want);
    }
    if (i > 0) {
      EXPECT_GT(f.sequence, last_seq);
      EXPECT_GT(f.timestamp_us, last_ts);
    }
    last_seq = f.sequence;
    last_ts = f.timestamp_us;
  }
  EXPECT_EQ(src->stats().delivered, uint64_t(kFrames));
  EXPECT_NE(src->info().tags.at("lock_exposure"), "pending");
  EXPECT_TRUE(src->stop().ok());
  EXPECT_TRUE(src->next(&f, 10).is_end());
}

}  // namespace
}  // namespace mother::capture
