// apps/out_path.hpp — the check every command with an output path makes before doing any work.
//
// Contract: check_out_path(path, flag) is Ok when `path` is empty (option not given) or when
// the directory it goes in exists (the current directory for a bare name); otherwise it
// returns ENOENT "--out a/b/x.yaml: directory a/b does not exist" (the CLI exits 2), or
// kBadInput when that parent is not a directory. Directories given as outputs (`--out DIR/`)
// are checked the same way: DIR itself may be created by the command, its parent must exist.
//
//   if (base::Status s = check_out_paths({{"--out", o.out}, {"--report", o.report}}); !s.ok())
//     return fail(s.exit_code(), "calibrate", s.message);
//
// Threads: a pure function (stat only), any thread.
#pragma once

#include <initializer_list>
#include <string>

#include "base/status.hpp"

namespace mother::apps {

base::Status check_out_path(const std::string& path, const std::string& flag = "--out");

// Every output option of a command at once: the first failure, or Ok.
struct OutFlag {
  const char* flag;
  const std::string& path;
};
base::Status check_out_paths(std::initializer_list<OutFlag> outs);

}  // namespace mother::apps
