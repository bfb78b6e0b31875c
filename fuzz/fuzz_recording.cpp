// Fuzz target: the recording reader (Matroska container + our frame records) and the summary
// `mother info` prints. Seeds: the fixtures' .mkv files (scripts/fuzz.sh).
#include "capture/recording.hpp"
#include "fuzz/fuzz_util.hpp"

using namespace mother;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::TempFile f(data, size, ".mkv");
  capture::RecordingReader r;
  if (r.open(f.path()).ok()) {
    capture::Frame frame;
    for (int i = 0; i < 10000 && r.read(&frame).ok(); ++i) {
    }
  }
  capture::RecordingSummary s;
  (void)capture::summarize_recording(f.path(), &s);
  return 0;
}
