// Fuzz target: the parameter / track CSV readers (render/avatar_params.hpp, speech/track.hpp).
// Seeds: track CSVs.
#include "fuzz/fuzz_util.hpp"
#include "render/avatar_params.hpp"
#include "speech/track.hpp"

using namespace mother;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::TempFile f(data, size, ".csv");
  std::vector<render::ParamSample> s;
  (void)render::parse_param_csv(std::string(reinterpret_cast<const char*>(data), size), "fuzz", &s);
  speech::Track t;
  (void)speech::load_track_csv(f.path(), &t);
  return 0;
}
