// tracker/segments.hpp — the phoneme segments of a labels YAML, repeats allowed.
//
//   std::vector<tracker::PhonemeSegment> segs;
//   double fps = 25;
//   capture::Status s = tracker::load_segments("apa-ipi-upu.labels.yaml", &segs, &fps);
//
// model::load_labels() is for posture corpora and refuses a name that appears twice; a
// tracked utterance repeats phonemes ([a] p [a]), so the tracker reads the `segments:` list of
// the same file itself: `- {name: "a", first_frame: 20, last_frame: 25, center: 22}` per line.
// Pitfalls: only the flow-map one-line form the simulator and record-corpus write is read.
#pragma once

#include <string>
#include <vector>

#include "capture/status.hpp"

namespace mother::tracker {

struct PhonemeSegment {
  std::string name;
  int first_frame = 0, last_frame = 0;  // inclusive
};

capture::Status load_segments(const std::string& path, std::vector<PhonemeSegment>* out,
                              double* fps);

}  // namespace mother::tracker
