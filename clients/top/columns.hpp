// What compass-top shows of a device: the full screen's columns (header, width, cell text, sort
// key, colour) and the named fields of the plain and JSON snapshots. One place decides how a
// figure is read from the samples, so the screen, --once and --json agree.
#pragma once

#include "fleet_model.hpp"

#include <cstdint>
#include <string>
#include <variant>
#include <vector>

namespace compass::top {

// A device's figures as the snapshots name them (IDL member names where there is one).
// Unknown values (monostate, or a NaN number): --once prints "-", JSON null.
struct FieldValue {
  std::variant<std::monostate, std::string, double, bool, uint64_t> value;
  int decimals = 1;  // --once precision for doubles
};
struct Field {
  const char* key;
  FieldValue v;
  bool in_once;  // also a column of the --once text (JSON has every field)
};
std::vector<Field> device_fields(const DeviceView& d);

// The heading shown for a device (the preferred attitude's), NaN when unknown.
double heading_magnetic_deg(const DeviceView& d);
double heading_true_deg(const DeviceView& d);  // NaN unless ATTITUDE_TRUE_HEADING
double heading_accuracy_deg(const DeviceView& d);

// Device ids and other strings from the network, safe to print: control characters become '?'
// (and, with no_space, blanks too, so a whitespace-separated line keeps its fields).
std::string printable(const std::string& s, bool no_space = false);

enum class Align { kLeft, kRight };
enum class Tone { kNormal, kGood, kWarn, kBad, kDim };

struct Column {
  const char* header;
  int width;  // 0: as wide as the widest cell (the device id)
  Align align;
  std::string (*text)(const DeviceView&);
  // Sort key: numbers sort before NaN; nullptr sorts by text.
  double (*number)(const DeviceView&);
  Tone (*tone)(const DeviceView&);
};

// Left to right in the order they are dropped from the right on a narrow terminal. DEVICE and LINK
// come first and are never dropped.
const std::vector<Column>& screen_columns();

}  // namespace compass::top
