// compass-top: every compass on the DDS domain in one live table, like htop for the fleet.
//   compass-top [--device ID|NAME] [--domain D] [--refresh S]     full screen (a terminal)
//   compass-top --once [--json] [--timeout S]                     one snapshot, then exit
// Without a terminal on stdout (and without --once) it prints a plain snapshot every --refresh
// seconds. Exit 0; with --once 1 when no device was found and 2 when a device had no status by
// the time out; 64 on a usage error. DDS settings come from $CYCLONEDDS_URI.
#include "dds_feed.hpp"
#include "snapshot_output.hpp"
#include "table_view.hpp"
#include "terminal.hpp"

#include "compass/version.hpp"

#include <CLI/CLI.hpp>

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <thread>

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }
void on_winch(int) {}  // only interrupts the wait for keys, so the next frame has the new size

using compass::top::Clock;

struct Options {
  std::string device;
  dds_domainid_t domain = DDS_DOMAIN_DEFAULT;
  bool once = false;
  bool json = false;
  double timeout_s = 5.0;
  double refresh_s = 0.25;
};

// Waits until every device found has a status and its counters can be given as rates (two
// statuses half a second apart at least), and a moment more, so the stream rates have something to
// measure and late daemons are matched; at most the time out. Then prints one snapshot.
int run_once(const Options& o, compass::top::FleetModel& model) {
  using namespace std::chrono;
  constexpr auto kSettle = milliseconds(1000);
  compass::top::ViewState view;
  view.device = o.device;
  const auto start = Clock::now();
  const auto deadline = start + duration_cast<Clock::duration>(duration<double>(o.timeout_s));
  bool was_complete = false;
  Clock::time_point complete_since{};
  std::vector<compass::top::DeviceView> rows;
  for (;;) {
    const auto now = Clock::now();
    rows = compass::top::visible_rows(view, model.snapshot(now));
    // Complete: every device has a status, and two of them far enough apart for the counter rates.
    const bool complete = !rows.empty() && std::all_of(rows.begin(), rows.end(), [](const auto& d) {
      return d.has_status && std::isfinite(d.crc_errors_per_s);
    });
    if (complete && !was_complete) complete_since = now;
    was_complete = complete;
    if ((complete && now - complete_since >= kSettle) || now >= deadline || g_stop.load()) break;
    std::this_thread::sleep_for(milliseconds(50));
  }
  const std::string out = o.json ? compass::top::snapshot_json(rows) : compass::top::snapshot_text(rows);
  std::fwrite(out.data(), 1, out.size(), stdout);
  std::fflush(stdout);
  if (rows.empty()) return 1;
  return std::all_of(rows.begin(), rows.end(), [](const auto& d) { return d.has_status; }) ? 0 : 2;
}

// Not a terminal: a plain snapshot every refresh period, separated by blank lines.
int run_plain(const Options& o, compass::top::FleetModel& model) {
  compass::top::ViewState view;
  view.device = o.device;
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.refresh_s));
  auto next = Clock::now() + period;
  while (!g_stop.load()) {
    std::this_thread::sleep_until(next);
    next += period;
    const std::string out = compass::top::snapshot_text(compass::top::visible_rows(view, model.snapshot(Clock::now())));
    if (std::fwrite(out.data(), 1, out.size(), stdout) != out.size() || std::fputc('\n', stdout) == EOF ||
        std::fflush(stdout) != 0)
      break;  // the reader went away
  }
  return 0;
}

int run_screen(const Options& o, compass::top::FleetModel& model) {
  const char* no_color = std::getenv("NO_COLOR");
  compass::top::FrameStyle style;
  style.colour = no_color == nullptr || no_color[0] == '\0';
  style.title = "compass-top " COMPASS_VERSION;
  compass::top::ViewState view;
  view.device = o.device;
  compass::top::Terminal term(STDIN_FILENO, STDOUT_FILENO);
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.refresh_s));
  auto next_frame = Clock::now();
  std::vector<compass::top::DeviceView> rows;
  bool redraw = true;
  while (!g_stop.load()) {
    const auto now = Clock::now();
    if (redraw || now >= next_frame) {
      rows = compass::top::visible_rows(view, model.snapshot(now));
      int w = 80, h = 24;
      term.size(w, h);
      term.draw(compass::top::render(view, rows, w, h, style), w);
      next_frame = now + period;
      redraw = false;
    }
    const auto wait = std::chrono::duration_cast<std::chrono::milliseconds>(next_frame - Clock::now());
    const auto keys = term.read_keys(std::max(wait, std::chrono::milliseconds(1)));
    for (const auto& k : keys) {
      if (!compass::top::apply_key(view, k.key, k.c, rows)) return 0;
      redraw = true;
    }
    if (keys.empty() && Clock::now() < next_frame) redraw = true;  // a signal (resize): draw now
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Every compass on the DDS domain in one live table (like htop)."};
  Options o;
  int domain = -1;
  bool version = false;
  app.add_option("--device", o.device, "only this device: its device_id or its name");
  app.add_option("--domain", domain, "DDS domain id (default: the Cyclone configuration's)")->check(CLI::Range(0, 232));
  app.add_flag("--once", o.once, "print one plain snapshot (header line, one line per device) and exit");
  app.add_flag("--json", o.json, "print one snapshot as a JSON array and exit");
  app.add_option("--timeout", o.timeout_s, "--once/--json: wait at most S seconds for every device's status")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--refresh", o.refresh_s, "seconds between frames")
      ->check(CLI::Range(0.05, 60.0))
      ->capture_default_str();
  app.add_flag("--version", version, "print the version and exit");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 64;
  }
  if (version) {
    std::printf("compass-top %s\n", COMPASS_VERSION);
    return 0;
  }
  if (domain >= 0) o.domain = static_cast<dds_domainid_t>(domain);

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGHUP, on_signal);
  std::signal(SIGPIPE, SIG_IGN);
  struct sigaction winch {};
  winch.sa_handler = on_winch;  // no SA_RESTART: poll() returns and the frame is redrawn
  sigaction(SIGWINCH, &winch, nullptr);
  try {
    compass::top::FleetModel model;
    compass::top::DdsFeed feed(o.domain, model);
    if (o.once || o.json) return run_once(o, model);
    if (!isatty(STDOUT_FILENO)) return run_plain(o, model);
    return run_screen(o, model);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "compass-top: %s\n", e.what());
    return 1;
  }
}
