// compass-eval: evaluation tools, one subcommand per file (cmd_*.cpp). With --json stdout carries
// JSON lines only; diagnostics always go to stderr. Exit 2: usage error.
#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

#include "command_registry.hpp"
#include "compass/version.hpp"

int main(int argc, char** argv) {
  CLI::App app{"compass-eval: accuracy evaluations against BROAD, the WMM and the thesis's experiments in simulation"};
  app.name("compass-eval");
  app.set_version_flag("--version", std::string("compass-eval ") + compass::kVersion);
  app.require_subcommand(1);
  app.footer("Run `compass-eval COMMAND --help` for a command's arguments. Exit status: 0 pass, 1 fail or "
             "runtime error, 2 usage error.");
  std::vector<std::pair<CLI::App*, std::function<int()>>> subcommands;
  for (const auto& c : compass::eval::commands()) {
    CLI::App* sub = app.add_subcommand(std::string(c.name), std::string(c.description));
    subcommands.emplace_back(sub, c.setup(*sub));
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  for (auto& [sub, run] : subcommands) {
    if (sub->parsed()) return run();
  }
  return 2;
}
