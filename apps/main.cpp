// The `mother` program: parses the command line and runs one subcommand.
#include <algorithm>
#include <csignal>
#include <iostream>
#include <vector>

#include "apps/command.hpp"

namespace mother::apps {
namespace {

struct Entry {
  int order;
  Setup setup;
};
std::vector<Entry>& registry() {
  static std::vector<Entry> r;
  return r;
}

}  // namespace

CommandRegistrar::CommandRegistrar(int order, Setup setup) { registry().push_back({order, setup}); }

int fail(int code, const std::string& command, const std::string& message) {
  std::cerr << "mother " << command << ": " << message << "\n";
  return code;
}

}  // namespace mother::apps

int main(int argc, char** argv) {
  using namespace mother::apps;
  CLI::App app{
      "mother — real-time capture of a speaking face from one camera and a 45° mirror\n"
      "(after the MOTHER talking head, Revéret, Bailly & Badin, ICSLP 2000)",
      "mother"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "mother 0.1");

  auto entries = registry();
  std::stable_sort(entries.begin(), entries.end(),
                   [](const Entry& a, const Entry& b) { return a.order < b.order; });
  std::vector<std::pair<CLI::App*, Runner>> commands;
  for (const Entry& e : entries) {
    Runner run;
    size_t before = app.get_subcommands({}).size();
    e.setup(app, &run);
    auto subs = app.get_subcommands({});
    if (subs.size() > before) commands.emplace_back(subs.back(), std::move(run));
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }
  for (auto& [sub, run] : commands) {
    if (sub->parsed() && run) {
      try {
        return run();
      } catch (const std::exception& e) {
        std::cerr << "mother " << sub->get_name() << ": internal error: " << e.what() << "\n";
        return 1;
      }
    }
  }
  std::cerr << "mother: no command given (see mother --help)\n";
  return 2;
}
