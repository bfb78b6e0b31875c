// Fuzz target: model.yaml (model/face_model.hpp). Seeds: a model the demo builds.
#include "fuzz/fuzz_util.hpp"
#include "model/face_model.hpp"

using namespace mother;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::TempFile f(data, size, ".yaml");
  model::FaceModel m;
  (void)model::FaceModel::load(f.path(), &m);
  return 0;
}
