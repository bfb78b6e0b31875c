// V4L2 controls through the fake device: listing, locking the automatic ones, setting by name.
#include "capture/v4l2_controls.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <linux/videodev2.h>

#include "capture/fake_v4l2.hpp"
#include "capture/v4l2_source.hpp"
#include "tests/capture/fake_v4l2_test_util.hpp"

namespace mother::capture {
namespace {

class V4l2Controls : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(FakeV4l2Device::from_frames(testing::mjpeg_frames(3), cfg_, &dev_).ok());
    fd_ = dev_->open("/dev/video0", O_RDWR | O_NONBLOCK);
    ASSERT_GE(fd_, 0);
  }
  void TearDown() override {
    if (dev_) dev_->close(fd_);
  }
  const ControlDescription* find(const std::vector<ControlDescription>& cs,
                                 const std::string& name) {
    for (const auto& c : cs)
      if (c.name == name) return &c;
    return nullptr;
  }

  FakeV4l2Config cfg_;
  std::unique_ptr<FakeV4l2Device> dev_;
  int fd_ = -1;
};

TEST(V4l2ControlNames, AreNormalised) {
  EXPECT_EQ(normalize_control_name("Exposure Time, Absolute"), "exposure_time_absolute");
  EXPECT_EQ(normalize_control_name("White Balance, Automatic"), "white_balance_automatic");
  EXPECT_EQ(normalize_control_name("  Power Line Frequency "), "power_line_frequency");
  EXPECT_EQ(normalize_control_name("Focus (absolute)"), "focus_absolute");
  EXPECT_EQ(normalize_control_name("H.264 I-Frame QP"), "h_264_i_frame_qp");
}

TEST_F(V4l2Controls, ListsEveryControlWithTypesRangesMenusAndFlags) {
  std::vector<ControlDescription> cs;
  ASSERT_TRUE(query_v4l2_controls(dev_.get(), fd_, "/dev/video0", &cs).ok());
  std::vector<std::string> names;
  for (const auto& c : cs) names.push_back(c.name);
  // Control classes are left out; order is by id.
  EXPECT_EQ(names, (std::vector<std::string>{"brightness", "white_balance_automatic",
                                             "white_balance_temperature", "auto_exposure",
                                             "exposure_time_absolute", "focus_absolute",
                                             "focus_automatic_continuous"}));
  const auto* ae = find(cs, "auto_exposure");
  ASSERT_NE(ae, nullptr);
  EXPECT_EQ(ae->id, uint32_t(V4L2_CID_EXPOSURE_AUTO));
  EXPECT_EQ(ae->type, "menu");
  EXPECT_EQ(ae->value, V4L2_EXPOSURE_APERTURE_PRIORITY);
  EXPECT_EQ(ae->menu, (std::vector<std::string>{"", "Manual Mode", "", "Aperture Priority Mode"}));
  const auto* exp = find(cs, "exposure_time_absolute");
  ASSERT_NE(exp, nullptr);
  EXPECT_EQ(exp->type, "int");
  EXPECT_EQ(exp->minimum, 3);
  EXPECT_EQ(exp->maximum, 2047);
  EXPECT_EQ(exp->default_value, 250);
  EXPECT_EQ(exp->value, 156);
  EXPECT_TRUE(exp->inactive);
  EXPECT_EQ(find(cs, "white_balance_automatic")->type, "bool");
  EXPECT_FALSE(find(cs, "brightness")->inactive);
}

TEST_F(V4l2Controls, LockSwitchesAutomaticsOffFirstAndKeepsTheValues) {
  std::vector<std::string> changed;
  ASSERT_TRUE(lock_v4l2_auto_controls(dev_.get(), fd_, "/dev/video0", &changed).ok());
  EXPECT_EQ(dev_->control_value(V4L2_CID_EXPOSURE_AUTO), V4L2_EXPOSURE_MANUAL);
  EXPECT_EQ(dev_->control_value(V4L2_CID_AUTO_WHITE_BALANCE), 0);
  EXPECT_EQ(dev_->control_value(V4L2_CID_FOCUS_AUTO), 0);
  EXPECT_EQ(dev_->control_value(V4L2_CID_EXPOSURE_ABSOLUTE), 156);  // not the default 250
  EXPECT_EQ(dev_->control_value(V4L2_CID_WHITE_BALANCE_TEMPERATURE), 4600);
  EXPECT_EQ(dev_->control_value(V4L2_CID_FOCUS_ABSOLUTE), 30);
  EXPECT_EQ(changed.front(), "auto_exposure=1");
  std::vector<ControlDescription> cs;
  ASSERT_TRUE(query_v4l2_controls(dev_.get(), fd_, "/dev/video0", &cs).ok());
  EXPECT_FALSE(find(cs, "exposure_time_absolute")->inactive);
  // Locking twice changes nothing.
  changed.clear();
  ASSERT_TRUE(lock_v4l2_auto_controls(dev_.get(), fd_, "/dev/video0", &changed).ok());
  EXPECT_EQ(changed.size(), 3u);  // the manual values written back, no switch
}

TEST_F(V4l2Controls, SettingAnInactiveControlIsRefusedWithAHint) {
  Status s = apply_v4l2_controls(dev_.get(), fd_, "/dev/video0", {{"exposure_time_absolute", 90}});
  EXPECT_EQ(s.code, EACCES);
  EXPECT_NE(s.message.find("exposure_time_absolute"), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("inactive"), std::string::npos) << s.message;
  EXPECT_EQ(dev_->control_value(V4L2_CID_EXPOSURE_ABSOLUTE), 156);
}

TEST_F(V4l2Controls, AutomaticsInTheMapAreSetBeforeTheValuesTheyGovern) {
  // "focus_absolute" sorts before "focus_automatic_continuous": applied in map order it would
  // hit an inactive control.
  Status s = apply_v4l2_controls(dev_.get(), fd_, "/dev/video0",
                                 {{"focus_absolute", 100}, {"focus_automatic_continuous", 0}});
  ASSERT_TRUE(s.ok()) << s.message;
  EXPECT_EQ(dev_->control_value(V4L2_CID_FOCUS_AUTO), 0);
  EXPECT_EQ(dev_->control_value(V4L2_CID_FOCUS_ABSOLUTE), 100);
}

TEST_F(V4l2Controls, RangesAndMenusAreEnforcedAndStepsRounded) {
  Status s = apply_v4l2_controls(dev_.get(), fd_, "/dev/video0", {{"brightness", 300}});
  EXPECT_EQ(s.code, ERANGE);
  EXPECT_NE(s.message.find("0..255"), std::string::npos) << s.message;
  s = apply_v4l2_controls(dev_.get(), fd_, "/dev/video0", {{"auto_exposure", 2}});
  EXPECT_EQ(s.code, EINVAL);  // shutter priority: not in this camera's menu
  ASSERT_TRUE(
      apply_v4l2_controls(dev_.get(), fd_, "/dev/video0",
                          {{"white_balance_automatic", 0}, {"white_balance_temperature", 5004}})
          .ok());
  EXPECT_EQ(dev_->control_value(V4L2_CID_WHITE_BALANCE_TEMPERATURE), 5000);
  int64_t v = 0;
  ASSERT_TRUE(get_v4l2_control(dev_.get(), fd_, "/dev/video0", V4L2_CID_BRIGHTNESS, &v).ok());
  EXPECT_EQ(v, 128);
  s = get_v4l2_control(dev_.get(), fd_, "/dev/video0", 0x00981234, &v);
  EXPECT_EQ(s.code, EINVAL);
}

TEST_F(V4l2Controls, UnknownNameListsTheAvailableOnes) {
  Status s = apply_v4l2_controls(dev_.get(), fd_, "/dev/video0", {{"gain", 3}});
  EXPECT_EQ(s.code, Status::kBadInput);
  EXPECT_EQ(s.exit_code(), 2);
  EXPECT_NE(s.message.find("unknown control 'gain'"), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("brightness, white_balance_automatic"), std::string::npos) << s.message;
}

TEST(V4l2SourceControls, LockAndControlsAreAppliedAtOpenAndTagged) {
  FakeV4l2Config cfg;
  std::unique_ptr<FakeV4l2Device> dev;
  ASSERT_TRUE(FakeV4l2Device::from_frames(testing::mjpeg_frames(3), cfg, &dev).ok());
  SourceOptions opt;
  opt.lock_exposure = true;
  opt.controls = {{"exposure_time_absolute", 120}, {"brightness", 140}};
  std::unique_ptr<FrameSource> src;
  Status s = open_v4l2_source(cfg.device_path, opt, &src, dev.get());
  ASSERT_TRUE(s.ok()) << s.message;
  EXPECT_EQ(dev->control_value(V4L2_CID_EXPOSURE_ABSOLUTE), 120);
  EXPECT_EQ(src->info().tags.at("control_exposure_time_absolute"), "120");
  EXPECT_EQ(src->info().tags.at("control_auto_exposure"), "1");
  EXPECT_EQ(src->info().tags.at("control_brightness"), "140");
  EXPECT_EQ(src->info().tags.at("control_white_balance_automatic"), "0");
  src.reset();
  // Without the lock the same request fails at open, naming the control.
  opt.lock_exposure = false;
  std::unique_ptr<FakeV4l2Device> dev2;
  ASSERT_TRUE(FakeV4l2Device::from_frames(testing::mjpeg_frames(3), cfg, &dev2).ok());
  s = open_v4l2_source(cfg.device_path, opt, &src, dev2.get());
  EXPECT_EQ(s.code, EACCES);
  EXPECT_NE(s.message.find("lock_exposure"), std::string::npos) << s.message;
  opt.controls = {{"no_such", 1}};
  s = open_v4l2_source(cfg.device_path, opt, &src, dev2.get());
  EXPECT_EQ(s.code, Status::kBadInput);
  EXPECT_EQ(dev2->counters().open_fds, 0);  // failed opens leave nothing behind
}

}  // namespace
}  // namespace mother::capture
