#include "capture/frame.hpp"

#include <cctype>

namespace mother::capture {

std::string fourcc_to_string(uint32_t fourcc) {
  std::string s(4, '?');
  for (int i = 0; i < 4; ++i) {
    char c = char((fourcc >> (8 * i)) & 0xff);
    if (std::isprint(static_cast<unsigned char>(c))) s[i] = c;
  }
  return s;
}

uint32_t fourcc_from_string(const std::string& in) {
  if (in.size() != 4) return 0;
  std::string s;
  for (char c : in) s += char(std::toupper(static_cast<unsigned char>(c)));
  for (uint32_t f : {kFourccMJPG, kFourccYUYV, kFourccNV12, kFourccBGR3, kFourccGREY})
    if (fourcc_to_string(f) == s) return f;
  return 0;
}

int default_stride(uint32_t fourcc, int width) {
  if (fourcc == kFourccYUYV) return width * 2;
  if (fourcc == kFourccNV12 || fourcc == kFourccGREY) return width;
  if (fourcc == kFourccBGR3) return width * 3;
  return 0;
}

size_t image_bytes(uint32_t fourcc, int width, int height, int stride) {
  if (stride <= 0) stride = default_stride(fourcc, width);
  if (fourcc == kFourccNV12) return size_t(stride) * height * 3 / 2;
  if (fourcc == kFourccYUYV || fourcc == kFourccGREY || fourcc == kFourccBGR3)
    return size_t(stride) * height;
  return 0;
}

}  // namespace mother::capture
