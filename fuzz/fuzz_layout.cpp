// Fuzz target: the target layout (calib/layout.hpp). Seeds: fixtures/target.yaml.
#include "calib/layout.hpp"
#include "fuzz/fuzz_util.hpp"

using namespace mother;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::TempFile f(data, size, ".yaml");
  calib::TargetLayout layout;
  (void)calib::TargetLayout::load(f.path(), &layout);
  return 0;
}
