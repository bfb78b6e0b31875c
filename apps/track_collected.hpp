// apps/track_collected.hpp — the per-frame series `mother track` keeps for its summary, its plot
// and its truth figures, bounded so that a live session of hours keeps flat memory.
//
//   apps::Collected c;
//   if (c.take()) c.t.push_back(seconds), c.rms.push_back(rms), ...;   // every series, together
//   c.add_tracking_fit(us);   // the tracking-rate series, thinned on its own
//
// Up to max_rows rows every frame is kept; then every other row is dropped and from then on only
// every stride-th frame (stride 2, 4, …), all series together so that they stay aligned. A run
// longer than max_rows frames is summarised (medians, the plot) over that thinned series.
// Why: the 60-minute soak (scripts/soak.sh) grew 8 % in RSS at 30 fps from these series alone
// (~90 B a frame); bounded they hold at most ~1 MB, reserved on the first frame.
// Threads: one thread (the tracker's consumer).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace mother::apps {

struct Collected {
  size_t max_rows = 8192;  // rows kept before thinning (4.5 min at 30 fps), even, ≥ 2
  std::vector<double> t, rms, oracle, neutral, jaw, pro, clo, fit_us, decode_us, pts, rot, trans;
  std::vector<double> pts_beads, pts_lips, pts_teeth, pts_shape;  // TruthErrors' kinds and shape
  // The same at the oracle state (the model's own limit): all, beads, lips, incisors, shape.
  std::vector<double> pts_oracle, ora_beads, ora_lips, ora_teeth, ora_shape;
  std::vector<double> fit_cpu_us, decode_cpu_us;
  std::vector<bool> lost;
  // Fit times of frames tracked from the previous frame's estimate (not the first frame, nor
  // a re-initialisation with its face detection and settling passes): the tracking rate. Not
  // aligned with the others: thinned on its own.
  std::vector<double> fit_tracking_cpu_us;
  bool prev_tracking = false;
  uint64_t frames = 0, stride = 1, tracking_frames = 0, tracking_stride = 1;

  template <typename V>
  static void halve(V* v) {
    size_t k = 0;
    for (size_t i = 0; i < v->size(); i += 2) (*v)[k++] = (*v)[i];
    v->resize(k);
  }
  // Whether this frame's row is kept (call once per published frame).
  bool take() {
    if (frames == 0)  // all the memory the series will ever hold, at once (no regrowth copies)
      for (auto* v :
           {&t,         &rms,       &oracle,    &neutral,    &jaw,           &pro,
            &clo,       &fit_us,    &decode_us, &pts,        &rot,           &trans,
            &pts_beads, &pts_lips,  &pts_teeth, &pts_shape,  &pts_oracle,    &ora_beads,
            &ora_lips,  &ora_teeth, &ora_shape, &fit_cpu_us, &decode_cpu_us, &fit_tracking_cpu_us})
        v->reserve(max_rows);
    if (frames++ % stride != 0) return false;
    if (t.size() >= max_rows) {
      for (auto* v : {&t,         &rms,       &oracle,    &neutral,    &jaw,          &pro,
                      &clo,       &fit_us,    &decode_us, &pts,        &rot,          &trans,
                      &pts_beads, &pts_lips,  &pts_teeth, &pts_shape,  &pts_oracle,   &ora_beads,
                      &ora_lips,  &ora_teeth, &ora_shape, &fit_cpu_us, &decode_cpu_us})
        halve(v);
      halve(&lost);
      stride *= 2;
      return (frames - 1) % stride == 0;
    }
    return true;
  }
  void add_tracking_fit(double us) {
    if (tracking_frames++ % tracking_stride != 0) return;
    if (fit_tracking_cpu_us.size() >= max_rows) halve(&fit_tracking_cpu_us), tracking_stride *= 2;
    fit_tracking_cpu_us.push_back(us);
  }
};

}  // namespace mother::apps
