// Fuzz target: labels YAML (model/points.hpp load_labels, speech/track.hpp). Seeds:
// fixtures/*.labels.yaml.
#include "fuzz/fuzz_util.hpp"
#include "model/points.hpp"
#include "speech/track.hpp"

using namespace mother;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::TempFile f(data, size, ".yaml");
  model::Labels a, b;
  (void)model::load_labels(f.path(), &a);
  (void)speech::load_speech_labels(f.path(), &b);
  return 0;
}
