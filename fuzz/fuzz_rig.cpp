// Fuzz target: rig.yaml (calib/rig.hpp Rig::load). Seeds: fixtures/rig.yaml and the zoo's rigs.
#include "calib/rig.hpp"
#include "fuzz/fuzz_util.hpp"

using namespace mother;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::TempFile f(data, size, ".yaml");
  calib::Rig rig;
  (void)calib::Rig::load(f.path(), &rig, true);
  return 0;
}
