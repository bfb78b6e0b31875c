// apps/command.hpp — how a `mother` subcommand plugs into the program.
//
// Each apps/cmd_<name>.cpp defines one subcommand and registers itself, so adding a command
// touches no shared file:
//
//   namespace {
//   void setup(CLI::App& root, mother::apps::Runner* run) {
//     auto* cmd = root.add_subcommand("info", "Summarise a recording");
//     auto opt = std::make_shared<InfoOptions>();
//     cmd->add_option("file", opt->path, "Recording (.mkv)")->required();
//     *run = [opt] { return run_info(*opt); };   // returns the exit status
//   }
//   MOTHER_COMMAND(20, setup);   // 20: position in `mother --help`
//   }
//
// Exit status: 0 success, 2 bad arguments or bad input (print a message naming the input and
// the problem to stderr), 1 other failures. Throwing is allowed inside a runner only for bugs:
// main() catches, prints and returns 1.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>

namespace mother::apps {

using Runner = std::function<int()>;
using Setup = void (*)(CLI::App& root, Runner* run);

struct CommandRegistrar {
  CommandRegistrar(int order, Setup setup);
};

// Prints "mother <cmd>: <message>" to stderr and returns `code` (for `return fail(2, ...)`).
int fail(int code, const std::string& command, const std::string& message);

}  // namespace mother::apps

#define MOTHER_CONCAT_INNER(a, b) a##b
#define MOTHER_CONCAT(a, b) MOTHER_CONCAT_INNER(a, b)
#define MOTHER_COMMAND(order, setup_fn) \
  static ::mother::apps::CommandRegistrar MOTHER_CONCAT(mother_command_, __LINE__)(order, setup_fn)
