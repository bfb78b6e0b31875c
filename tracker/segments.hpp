// tracker/segments.hpp — the phoneme segments of a labels YAML, repeats allowed.
//
//   std::vector<tracker::PhonemeSegment> segs;
//   double fps = 25;
//   base::Status s = tracker::load_segments("apa-ipi-upu.labels.yaml", &segs, &fps);
//
// A thin view of model::load_labels() with repeated names allowed: a tracked utterance repeats
// phonemes ([a] p [a]), unlike a posture corpus.
//
// Pitfalls: frame ranges are inclusive at both ends; *fps is always written: the file's `fps`,
// or model::Labels' default when the file has none.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <string>
#include <vector>

#include "base/status.hpp"

namespace mother::tracker {

struct PhonemeSegment {
  std::string name;
  int first_frame = 0, last_frame = 0;  // inclusive
};

base::Status load_segments(const std::string& path, std::vector<PhonemeSegment>* out,
                              double* fps);

}  // namespace mother::tracker
