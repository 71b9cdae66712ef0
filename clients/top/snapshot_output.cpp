#include "snapshot_output.hpp"

#include "columns.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace compass::top {

namespace {

std::string once_text(const FieldValue& f) {
  if (std::holds_alternative<std::monostate>(f.value)) return "-";
  if (const auto* s = std::get_if<std::string>(&f.value)) return printable(s->empty() ? "-" : *s, true);
  if (const auto* b = std::get_if<bool>(&f.value)) return *b ? "true" : "false";
  if (const auto* n = std::get_if<uint64_t>(&f.value)) return std::to_string(*n);
  const double v = std::get<double>(f.value);
  if (!std::isfinite(v)) return "-";
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", f.decimals, v);
  return buf;
}

nlohmann::ordered_json json_value(const FieldValue& f) {
  if (std::holds_alternative<std::monostate>(f.value)) return nullptr;
  if (const auto* s = std::get_if<std::string>(&f.value)) return *s;
  if (const auto* b = std::get_if<bool>(&f.value)) return *b;
  if (const auto* n = std::get_if<uint64_t>(&f.value)) return *n;
  const double v = std::get<double>(f.value);
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}

}  // namespace

std::string snapshot_text(const std::vector<DeviceView>& rows) {
  // Columns padded to their widest cell for a reader; whitespace still separates every field.
  std::vector<std::vector<std::string>> table;
  std::vector<std::string> header;
  for (const Field& f : device_fields(DeviceView{}))
    if (f.in_once) header.push_back(f.key);
  table.push_back(header);
  for (const auto& d : rows) {
    std::vector<std::string> line;
    for (const Field& f : device_fields(d))
      if (f.in_once) line.push_back(once_text(f.v));
    table.push_back(std::move(line));
  }
  std::vector<size_t> width(header.size(), 0);
  for (const auto& line : table)
    for (size_t i = 0; i < line.size(); ++i) width[i] = std::max(width[i], line[i].size());
  std::string out;
  for (const auto& line : table) {
    for (size_t i = 0; i < line.size(); ++i) {
      out += line[i];
      if (i + 1 < line.size()) out += std::string(width[i] - line[i].size() + 1, ' ');
    }
    out += '\n';
  }
  return out;
}

std::string snapshot_json(const std::vector<DeviceView>& rows) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (const auto& d : rows) {
    nlohmann::ordered_json o = nlohmann::ordered_json::object();
    for (const Field& f : device_fields(d)) o[f.key] = json_value(f.v);
    a.push_back(std::move(o));
  }
  return a.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

}  // namespace compass::top
