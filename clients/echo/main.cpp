// compass-echo: prints compass samples from DDS.
//   compass-echo [--topic NAME|all] [--device ID|NAME] [--json] [--count N] [--timeout S] [--domain D]
// Exit 0 when N samples arrived (or, without --count, any), 1 if none arrived, 2 if fewer than N,
// 64 on a usage error. DDS settings come from $CYCLONEDDS_URI as for every Cyclone program.
#include "echo.hpp"
#include "compass/version.hpp"

#include <CLI/CLI.hpp>

#include <csignal>
#include <cstdio>
#include <exception>

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

}  // namespace

int main(int argc, char** argv) {
  using compass::echo::EchoOptions;
  CLI::App app{"Print compass samples from DDS, like `ros2 topic echo`."};
  app.name("compass-echo");
  app.set_version_flag("--version", std::string("compass-echo ") + compass::kVersion);
  std::string topic = "all";
  EchoOptions o;
  uint64_t count = 0;
  double timeout_s = 0;
  int domain = -1;
  std::vector<std::string> choices = compass::echo::topic_choices();
  choices.push_back("all");
  app.add_option("--topic", topic, "topic to print")->check(CLI::IsMember(choices))->capture_default_str();
  app.add_option("--device", o.device, "only this device: its device_id or its name");
  app.add_flag("--json", o.json, "one JSON object per sample and line (IDL member names)");
  auto* count_opt = app.add_option("--count", count, "stop after N samples (over all devices)")->check(CLI::PositiveNumber);
  auto* timeout_opt = app.add_option("--timeout", timeout_s, "give up after S seconds")->check(CLI::NonNegativeNumber);
  app.add_option("--domain", domain, "DDS domain id (default: the Cyclone configuration's)")->check(CLI::Range(0, 232));
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 64;
  }
  if (topic == "all") {
    o.topics = compass::echo::topic_choices();
    o.all = true;
  } else {
    o.topics = {topic};
  }
  if (count_opt->count() > 0) o.count = count;
  if (timeout_opt->count() > 0) o.timeout_s = timeout_s;
  if (domain >= 0) o.domain = static_cast<dds_domainid_t>(domain);

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGPIPE, SIG_IGN);
  try {
    return compass::echo::run_echo(o, stdout, g_stop);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "compass-echo: %s\n", e.what());
    return 1;
  }
}
