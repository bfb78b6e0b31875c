// Fuzz target: points JSON (model/points.hpp load_points). Seeds: the demo's points files.
#include "fuzz/fuzz_util.hpp"
#include "model/points.hpp"

using namespace mother;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::TempFile f(data, size, ".json");
  model::PointsFile pf;
  (void)model::load_points(f.path(), &pf);
  return 0;
}
