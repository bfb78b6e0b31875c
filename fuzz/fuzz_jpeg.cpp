// Fuzz target: the MJPEG coefficient reader (capture/jpeg_coefficients.hpp) on one frame's
// payload. Seeds: frames of fixtures/apa-ipi-upu.mkv (scripts/fuzz.sh).
#include "capture/frame.hpp"
#include "capture/jpeg_coefficients.hpp"

using namespace mother;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  capture::Frame frame;
  frame.fourcc = capture::kFourccMJPG;
  frame.width = 640, frame.height = 480;
  frame.payload.assign(data, data + size);
  capture::JpegCoefficients c;
  (void)capture::read_jpeg_coefficients(frame, &c);
  return 0;
}
