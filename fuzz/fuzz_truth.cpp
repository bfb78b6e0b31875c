// Fuzz target: simulator truth JSON (model/eval_truth.hpp, evaluation only). Seeds:
// fixtures/*.truth.json.
#include "fuzz/fuzz_util.hpp"
#include "model/eval_truth.hpp"

using namespace mother;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::TempFile f(data, size, ".json");
  model::Truth t;
  (void)model::load_truth(f.path(), &t);
  return 0;
}
