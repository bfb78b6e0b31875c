#include "capture/libav_util.hpp"

#include <array>
#include <cstdarg>
#include <cstring>
#include <fstream>
#include <mutex>

namespace mother::capture::libav {

namespace {
thread_local LogCapture* tl_capture = nullptr;
std::once_flag g_install_once;
}  // namespace

std::string error_string(int averror) {
  char buf[AV_ERROR_MAX_STRING_SIZE] = {0};
  av_strerror(averror, buf, sizeof buf);
  return buf;
}

void log_callback(void* avcl, int level, const char* fmt, va_list args) {
  LogCapture* cap = tl_capture;
  if (cap == nullptr) {
    av_log_default_callback(avcl, level, fmt, args);
    return;
  }
  if (level > AV_LOG_ERROR) return;  // warnings and chatter: the Status tells what matters
  char line[1024];
  int print_prefix = 0;  // no "[matroska,webm @ 0x...]": the Status names the file
  va_list copy;
  va_copy(copy, args);
  av_log_format_line2(avcl, level, fmt, copy, line, sizeof line, &print_prefix);
  va_end(copy);
  std::string msg(line);
  while (!msg.empty() && (msg.back() == '\n' || msg.back() == '\r')) msg.pop_back();
  if (cap->errors_++ == 0) cap->first_error_ = msg;
}

LogCapture::LogCapture() : outer_(tl_capture) {
  std::call_once(g_install_once, [] { av_log_set_callback(&log_callback); });
  tl_capture = this;
}

LogCapture::~LogCapture() { tl_capture = outer_; }

// Slicing-by-8 CRC-32 (reflected polynomial 0xEDB88320, the zlib/PNG/Matroska CRC): about 1 B
// per cycle, ~10x FFmpeg's byte-wise av_crc(), which would cost ~15 ms per 720p YUYV frame.
uint32_t crc32(const uint8_t* data, size_t size) {
  static const auto tables = [] {
    std::array<std::array<uint32_t, 256>, 8> t{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
      t[0][i] = c;
    }
    for (int s = 1; s < 8; ++s)
      for (int i = 0; i < 256; ++i) t[s][i] = (t[s - 1][i] >> 8) ^ t[0][t[s - 1][i] & 0xff];
    return t;
  }();
  uint32_t c = 0xffffffffu;
  while (size >= 8) {
    uint32_t lo, hi;
    std::memcpy(&lo, data, 4);  // little-endian host (x86, arm64)
    std::memcpy(&hi, data + 4, 4);
    lo ^= c;
    c = tables[7][lo & 0xff] ^ tables[6][(lo >> 8) & 0xff] ^ tables[5][(lo >> 16) & 0xff] ^
        tables[4][lo >> 24] ^ tables[3][hi & 0xff] ^ tables[2][(hi >> 8) & 0xff] ^
        tables[1][(hi >> 16) & 0xff] ^ tables[0][hi >> 24];
    data += 8;
    size -= 8;
  }
  while (size--) c = (c >> 8) ^ tables[0][(c ^ *data++) & 0xff];
  return c ^ 0xffffffffu;
}

int64_t matroska_segment_end(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  uint8_t b[64] = {0};
  in.read(reinterpret_cast<char*>(b), sizeof b);
  size_t n = size_t(in.gcount()), pos = 0;
  auto vint = [&](bool keep_marker, uint64_t* value, bool* all_ones) {
    if (pos >= n || b[pos] == 0) return false;
    int len = 1;
    while (!(b[pos] & (0x80 >> (len - 1)))) ++len;
    if (pos + len > n) return false;
    uint64_t v = keep_marker ? b[pos] : (b[pos] & (0xff >> len));
    bool ones = (b[pos] & (0xff >> len)) == (0xff >> len);
    for (int i = 1; i < len; ++i) {
      v = v << 8 | b[pos + i];
      ones = ones && b[pos + i] == 0xff;
    }
    pos += len;
    *value = v;
    if (all_ones) *all_ones = ones;
    return true;
  };
  uint64_t id = 0, size = 0;
  bool unknown = false;
  if (!vint(true, &id, nullptr) || id != 0x1A45DFA3 || !vint(false, &size, nullptr)) return -1;
  pos += size;
  if (!vint(true, &id, nullptr) || id != 0x18538067 || !vint(false, &size, &unknown)) return -1;
  if (unknown) return -1;
  return int64_t(pos + size);
}

}  // namespace mother::capture::libav
