// `mother tags` on rendered frames of the calibration fixture: every tag the truth puts fully
// inside a view (3 px margin), facing its camera (cos ≥ 0.35), is reported in that view with
// the right id and corners within 1 px of the truth — through the command's --json output, as a
// user would call it. Skipped (with a message) while the fixture is not rendered. And on a
// photo-like picture with --whole, with the defaults --help shows.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "tests/calib/fixture_util.hpp"
#include "tests/calib/tag_scene_util.hpp"

namespace mother::calib {
namespace {

const std::string kFix = std::string(MOTHER_SOURCE_DIR) + "/fixtures/";
// Frames spread over the session (near, far, turned, tilted) where the wing hides no tag.
// (The truth does not model occlusion: as the head turns, the wing hides the front panel's
// right column from the camera, or the head hides the wing from the mirror, in ~80 % of the
// frames; these are the ones where nothing is hidden.)
const int kFrames[] = {4, 22, 38, 54, 68};

std::string run(const std::string& cmd, int* status) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return out;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  *status = pclose(p);
  return out;
}

TEST(TagsCommand, FindsEveryVisibleTagOfRenderedFramesInBothViews) {
  if (!std::filesystem::exists(kFix + "calib.mkv") ||
      !std::filesystem::exists(kFix + "calib.truth.json"))
    GTEST_SKIP() << "fixtures/calib.mkv or calib.truth.json not rendered yet";
  TargetLayout layout;
  ASSERT_TRUE(TargetLayout::load(kFix + "target.yaml", &layout).ok());
  std::ifstream f(kFix + "calib.truth.json");
  const nlohmann::json t = nlohmann::json::parse(f);
  const Rig rig = testing_util::truth_rig(t);
  int expected = 0, found = 0, views_seen[2] = {0, 0}, grid_direct = 0;
  double worst = 0;
  for (int fi : kFrames) {
    int status = -1;
    const std::string out = run(std::string(MOTHER_BIN) + " tags " + kFix + "calib.mkv --frame " +
                                    std::to_string(fi) + " --json",
                                &status);
    ASSERT_EQ(status, 0) << out;
    const nlohmann::json j = nlohmann::json::parse(out);
    EXPECT_EQ(j["frame"].get<int>(), fi);
    const auto want = testing_util::visible_tags(t, t["frames"][fi], rig, layout, 3, 0.35);
    for (const testing_util::VisibleTag& v : want) {
      // The tags each view is meant to read: the front panel directly, the wing in the mirror
      // (a front tag seen in the mirror at a slant is often behind the wing).
      if ((v.view == TagView::kDirect) != (layout.find(v.id)->normal().x() > 0.5)) continue;
      ++expected;
      const std::string view = tag_view_name(v.view);
      bool hit = false;
      for (const auto& d : j["tags"]) {
        if (d["view"] != view || d["id"].get<int>() != v.id) continue;
        hit = true;
        EXPECT_TRUE(d["refined"].get<bool>()) << view << " tag " << v.id;
        grid_direct += v.view == TagView::kDirect && d["grid_refined"].get<bool>();
        // Nothing hides these tags: none may be flagged partly hidden.
        EXPECT_FALSE(d["occluded"].get<bool>()) << "frame " << fi << ": " << view << " tag " << v.id
                                                << ": " << d.value("occluded_why", "");
        for (int k = 0; k < 4; ++k)
          worst = std::max(worst, cv::norm(cv::Point2d(d["corners"][k][0].get<double>(),
                                                       d["corners"][k][1].get<double>()) -
                                           v.corners[k]));
      }
      found += hit;
      views_seen[int(v.view)] += hit;
      EXPECT_TRUE(hit) << "frame " << fi << ": " << view << " tag " << v.id << " (facing "
                       << v.facing << ") not reported";
    }
  }
  std::printf("tags: %d of %d visible tags reported (direct %d, mirror %d); worst corner %.2f px\n",
              found, expected, views_seen[0], views_seen[1], worst);
  EXPECT_GE(views_seen[0], 12);  // the frames really show tags in both views
  EXPECT_GE(views_seen[1], 8);
  EXPECT_LT(worst, 1.0);
  // Most front tags are big enough for the whole-tag fit (grid_refine.hpp).
  std::printf("direct tags fitted with all their edges: %d of %d\n", grid_direct, views_seen[0]);
  EXPECT_GE(grid_direct, views_seen[0] / 2);
}

// The fixture's target turned so that its wing, seen past the front panel, hides part of a front
// tag: frames 19 and 50, the white ring above tag 11. Flagged with the side and the reason in both
// outputs; nothing else in those frames is. (A side of the black border itself covered is caught
// by the grid fit: grid_refine_test, and seed 38's session in scripts/calib-figures.sh.)
TEST(TagsCommand, FlagsPartlyHiddenTagsWithTheReason) {
  if (!std::filesystem::exists(kFix + "calib.mkv"))
    GTEST_SKIP() << "fixtures/calib.mkv not rendered yet";
  const struct {
    int frame, id;
    const char* why;
  } cases[] = {{19, 11, "white ring hidden along the side of corners 2-3"},
               {50, 11, "white ring hidden along the side of corners 2-3"}};
  for (const auto& c : cases) {
    int status = -1;
    const std::string base =
        std::string(MOTHER_BIN) + " tags " + kFix + "calib.mkv --frame " + std::to_string(c.frame);
    const std::string text = run(base, &status);
    ASSERT_EQ(status, 0) << text;
    EXPECT_NE(text.find(std::string("PARTLY HIDDEN: ") + c.why), std::string::npos) << text;
    const nlohmann::json j = nlohmann::json::parse(run(base + " --json", &status));
    int clear = 0;
    for (const auto& d : j["tags"]) {
      const bool flagged = d["occluded"].get<bool>();
      EXPECT_EQ(flagged, d["view"] == "direct" && d["id"].get<int>() == c.id)
          << "frame " << c.frame << " " << d["view"] << " tag " << d["id"];
      if (flagged) {
        EXPECT_NE(d["occluded_why"].get<std::string>().find(c.why), std::string::npos);
      } else {
        EXPECT_FALSE(d.contains("occluded_why"));
        ++clear;
      }
    }
    EXPECT_GE(clear, 10) << "frame " << c.frame;
    // Off for comparison: nothing flagged.
    const nlohmann::json off =
        nlohmann::json::parse(run(base + " --json --no-occlusion-check", &status));
    for (const auto& d : off["tags"]) EXPECT_FALSE(d["occluded"].get<bool>());
  }
}

// `mother tags --whole` on a photo-like picture (24 tags on a cluttered table, perspective, blur,
// uneven light, JPEG): the command's defaults are the detector's (tag_differential_test.cpp), so
// it reports (nearly) every tag, and nothing else; --help shows those defaults.
TEST(TagsCommand, WholePhotoWithTheDefaultsAndHelpShowsThem) {
  synth::PhotoConditions c;
  c.min_side_px = 16;
  const synth::PhotoScene s = synth::render_photo(c, 7);
  const std::string png = ::testing::TempDir() + "tags_cli_photo.png";
  ASSERT_TRUE(cv::imwrite(png, s.image));
  int status = -1;
  const std::string out =
      run(std::string(MOTHER_BIN) + " tags " + png + " --whole --json", &status);
  ASSERT_EQ(status, 0) << out;
  const nlohmann::json j = nlohmann::json::parse(out);
  int found = 0;
  for (const auto& d : j["tags"]) {
    EXPECT_EQ(d["view"], "whole");
    const bool real = std::binary_search(s.ids.begin(), s.ids.end(), d["id"].get<int>());
    EXPECT_TRUE(real) << "tag " << d["id"] << " is not in the picture";
    found += real;
  }
  std::printf("tags --whole: %d of %zu tags\n", found, s.ids.size());
  EXPECT_GE(found, int(s.ids.size()) - 3);
  const std::string help = run(std::string(MOTHER_BIN) + " tags --help", &status);
  ASSERT_EQ(status, 0) << help;
  for (const char* opt : {"--decimate", "--second-decimate", "--hamming", "--min-margin", "--gamma",
                          "--refine-gamma"})
    EXPECT_NE(help.find(opt), std::string::npos) << opt << " missing from\n" << help;
  EXPECT_NE(help.find("INT=2"), std::string::npos) << help;  // a default shown (second decimate)
}

}  // namespace
}  // namespace mother::calib
