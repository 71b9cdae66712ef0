// compass-web: the fleet in a browser. A DDS subscriber like compass-echo (it shows every compassd
// on the domain) serving its page, a WebSocket per browser and Prometheus metrics on one Asio loop.
//   compass-web [--listen 127.0.0.1:8080] [--domain N] [--commands [--token-file FILE]]
// Exit: 0 after SIGINT/SIGTERM, 1 when it cannot listen or DDS fails, 64 on a usage error.
// DDS settings come from $CYCLONEDDS_URI as for every Cyclone program.
#include "clients/web/commands.hpp"
#include "clients/web/fleet.hpp"
#include "clients/web/server.hpp"
#include "compass/version.hpp"

#include <CLI/CLI.hpp>
#include <boost/asio/signal_set.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <csignal>
#include <cstdio>
#include <fstream>
#include <optional>
#include <sstream>

namespace {

// "HOST:PORT", "[V6]:PORT" or ":PORT" (all interfaces); the reason when it is not one.
std::optional<boost::asio::ip::tcp::endpoint> parse_listen(const std::string& text, std::string& why) {
  const auto colon = text.rfind(':');
  if (colon == std::string::npos) {
    why = "expected HOST:PORT";
    return std::nullopt;
  }
  std::string host = text.substr(0, colon);
  const std::string port_text = text.substr(colon + 1);
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']') host = host.substr(1, host.size() - 2);
  if (host.empty()) host = "0.0.0.0";
  unsigned long port = 0;
  try {
    std::size_t used = 0;
    port = std::stoul(port_text, &used);
    if (used != port_text.size() || port > 65535) throw std::out_of_range("port");
  } catch (const std::exception&) {
    why = "port '" + port_text + "' is not a number 0..65535";
    return std::nullopt;
  }
  boost::system::error_code ec;
  const auto address = boost::asio::ip::make_address(host, ec);
  if (ec) {
    why = "'" + host + "' is not an IP address (" + ec.message() + ")";
    return std::nullopt;
  }
  return boost::asio::ip::tcp::endpoint(address, static_cast<unsigned short>(port));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"compass-web: every compass on the DDS domain in a browser, with Prometheus metrics."};
  std::string listen = "127.0.0.1:8080", token_file, log_level = "info";
  int domain = -1;
  bool commands = false;
  compass::web::ServerSettings settings;
  app.set_version_flag("--version", "compass-web " COMPASS_VERSION);
  app.add_option("--listen", listen, "address and port to serve on (loopback by default)")->capture_default_str();
  app.add_option("--domain", domain, "DDS domain id (default: the Cyclone configuration's)")->check(CLI::Range(0, 232));
  app.add_flag("--commands", commands, "let the page send commands (loopback listen address or --token-file only)");
  app.add_option("--token-file", token_file, "file holding the token every command must carry")->check(CLI::ExistingFile);
  app.add_option("--display-rate", settings.display_rate_hz, "updates per second sent to each browser")
      ->check(CLI::Range(1.0, 60.0))
      ->capture_default_str();
  app.add_option("--log-level", log_level, "trace|debug|info|warn|error|critical|off")->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 64;
  }

  std::string why;
  const auto endpoint = parse_listen(listen, why);
  if (!endpoint) {
    std::fprintf(stderr, "compass-web: --listen %s: %s\n", listen.c_str(), why.c_str());
    return 64;
  }
  settings.listen = *endpoint;
  if (!token_file.empty()) {
    std::ifstream in(token_file);
    std::stringstream ss;
    ss << in.rdbuf();
    settings.token = ss.str();
    while (!settings.token.empty() && std::isspace(static_cast<unsigned char>(settings.token.back()))) settings.token.pop_back();
    if (settings.token.size() < 16) {
      std::fprintf(stderr, "compass-web: --token-file %s: the token must have at least 16 characters\n", token_file.c_str());
      return 64;
    }
  }
  if (commands && !endpoint->address().is_loopback() && settings.token.empty()) {
    std::fprintf(stderr,
                 "compass-web: --commands on %s (not a loopback address) needs --token-file: anyone who reaches the "
                 "page could otherwise command the devices\n",
                 listen.c_str());
    return 64;
  }
  settings.commands = commands;
  spdlog::set_default_logger(spdlog::stderr_color_mt("compass-web"));  // stdout stays free for scripts
  spdlog::set_level(spdlog::level::from_str(log_level));
  spdlog::set_pattern("compass-web %l: %v");

  try {
    boost::asio::io_context io;
    compass::bridge::BridgeDomainSettings ds;
    if (domain >= 0) ds.domain_id = static_cast<dds_domainid_t>(domain);
    compass::bridge::BridgeDomain dds_domain(ds);
    compass::web::Fleet fleet(dds_domain, io);
    std::optional<compass::web::Commands> command_desk;
    if (commands) command_desk.emplace(dds_domain, io, fleet);
    compass::web::Server server(io, fleet, command_desk ? &*command_desk : nullptr, settings);
    server.start();
    const auto bound = server.local_endpoint();
    spdlog::info("serving http://{}:{}/ (DDS domain {}, commands {})",
                 bound.address().is_v6() ? "[" + bound.address().to_string() + "]" : bound.address().to_string(),
                 bound.port(), domain >= 0 ? std::to_string(domain) : std::string("default"),
                 commands ? (settings.token.empty() ? "on" : "on, with token") : "off");
    boost::asio::signal_set signals(io, SIGINT, SIGTERM);
    signals.async_wait([&](const boost::system::error_code&, int) { io.stop(); });
    std::signal(SIGPIPE, SIG_IGN);
    io.run();
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "compass-web: %s\n", e.what());
    return 1;
  }
}
