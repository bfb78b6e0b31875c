// Fuzz target: the coarticulation model (speech/coartic.hpp). Seeds: a coartic.yaml the demo
// learns.
#include "fuzz/fuzz_util.hpp"
#include "speech/coartic.hpp"

using namespace mother;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::TempFile f(data, size, ".yaml");
  speech::Coartic c;
  (void)speech::load_coartic(f.path(), &c);
  return 0;
}
