// fuzz/fuzz_util.hpp — what every libFuzzer target here shares: the input written to a file of
// its own (the loaders under test read paths, as users give them), removed when done.
//
//   extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
//     fuzz::TempFile f(data, size, ".yaml");
//     calib::Rig rig;
//     (void)calib::Rig::load(f.path(), &rig);   // any Status is fine; a crash, leak or hang is not
//     return 0;
//   }
//
// Threads: one TempFile per target process at a time (the path carries the pid).
// Pitfalls: libFuzzer runs targets in one process, millions of times: nothing here may leak.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

namespace mother::fuzz {

class TempFile {
 public:
  TempFile(const uint8_t* data, size_t size, const char* ext)
      : path_("/tmp/mother-fuzz-" + std::to_string(getpid()) + ext) {
    if (FILE* f = std::fopen(path_.c_str(), "wb")) {
      if (size) std::fwrite(data, 1, size, f);
      std::fclose(f);
    }
  }
  ~TempFile() { std::remove(path_.c_str()); }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace mother::fuzz
