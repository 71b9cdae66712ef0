// Runs compass-eval and splits its JSON lines (rests, per-axis rows, the summary), for the tests
// of tests/eval_*.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "run_command.hpp"

namespace eval_common {

struct EvalRun {
  int status{-1};
  std::vector<nlohmann::json> lines;        // every line, in order
  std::vector<nlohmann::json> rests, axes;  // axes: every row that is neither a rest nor the summary
  nlohmann::json summary;
};

inline EvalRun run(const std::string& args) {
  EvalRun r;
  const auto c = compass::test::run_command(std::string(COMPASS_BIN_DIR) + "/compass-eval " + args);
  const std::string& all = c.out;
  r.status = c.exit_code;
  std::size_t pos = 0;
  while (pos < all.size()) {
    const std::size_t nl = all.find('\n', pos);
    const std::string l = all.substr(pos, nl == std::string::npos ? std::string::npos : nl - pos);
    if (!l.empty()) {
      const auto j = nlohmann::json::parse(l);
      r.lines.push_back(j);
      if (j.contains("summary")) r.summary = j;
      else if (j.contains("rest")) r.rests.push_back(j);
      else r.axes.push_back(j);
    }
    if (nl == std::string::npos) break;
    pos = nl + 1;
  }
  return r;
}

}  // namespace eval_common
