#include "base/status.hpp"

#include <cstring>

namespace mother::base {

int Status::exit_code() const {
  if (ok() || is_end()) return 0;
  switch (code) {
    case kBadInput:
    case kUnsupported:
    case EINVAL:
    case ENOENT:
    case ENODEV:
    case ENXIO:
    case EBUSY:
    case EACCES:
    case EPERM:
    case ENOTTY:
      return 2;
    default:
      return 1;
  }
}

Status Status::Errno(int err, const std::string& context) {
  return {err, context + ": " + std::strerror(err)};
}

}  // namespace mother::base
