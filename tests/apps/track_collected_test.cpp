// apps/track_collected.hpp: `mother track`'s per-frame series stay bounded over a long live
// session, stay aligned with one another, and keep every frame of a short one.
#include "apps/track_collected.hpp"

#include <gtest/gtest.h>

namespace mother::apps {
namespace {

// Feeds `n` frames; row k of every series carries the frame's index.
void feed(Collected* c, uint64_t n) {
  for (uint64_t f = 0; f < n; ++f) {
    c->add_tracking_fit(double(f));
    if (!c->take()) continue;
    c->t.push_back(double(f)), c->rms.push_back(double(f)), c->jaw.push_back(double(f));
    c->lost.push_back(f % 2 == 1);
  }
}

TEST(TrackCollected, AShortRunKeepsEveryFrame) {
  Collected c;
  feed(&c, 1000);
  ASSERT_EQ(c.t.size(), 1000u);
  EXPECT_EQ(c.stride, 1u);
  EXPECT_EQ(c.t.back(), 999.0);
  EXPECT_EQ(c.fit_tracking_cpu_us.size(), 1000u);
}

TEST(TrackCollected, ALongRunIsThinnedAlignedAndBounded) {
  Collected c;
  c.max_rows = 64;
  feed(&c, 100000);
  EXPECT_LE(c.t.size(), c.max_rows);
  EXPECT_GE(c.t.size(), c.max_rows / 2);
  EXPECT_LE(c.fit_tracking_cpu_us.size(), c.max_rows);
  EXPECT_GT(c.stride, 1u);
  ASSERT_EQ(c.rms.size(), c.t.size());
  ASSERT_EQ(c.lost.size(), c.t.size());
  for (size_t k = 0; k < c.t.size(); ++k) {
    EXPECT_EQ(c.rms[k], c.t[k]) << "row " << k << ": series out of step";
    EXPECT_EQ(c.jaw[k], c.t[k]);
    EXPECT_EQ(c.lost[k], uint64_t(c.t[k]) % 2 == 1);
    // Evenly spaced: every stride-th frame from the first.
    EXPECT_EQ(uint64_t(c.t[k]) % c.stride, 0u) << "row " << k << " frame " << c.t[k];
    if (k) {
      EXPECT_EQ(c.t[k] - c.t[k - 1], double(c.stride));
    }
  }
  EXPECT_EQ(c.t.front(), 0.0);
  EXPECT_GT(c.t.back(), 100000.0 - 2 * double(c.stride));  // it reaches the end of the run
}

}  // namespace
}  // namespace mother::apps
