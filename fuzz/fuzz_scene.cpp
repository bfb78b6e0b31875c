// Fuzz target: scene YAML (sim/scene.hpp). Seeds: fixtures/scenes/*.yaml.
#include "fuzz/fuzz_util.hpp"
#include "sim/scene.hpp"

using namespace mother;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::TempFile f(data, size, ".yaml");
  sim::Scene scene;
  std::string why;
  (void)sim::load_scene(f.path(), &scene, &why);
  return 0;
}
