// The full screen as text: what the operator chose (sort column, filter, selected device, detail
// pane) and the frame drawn from a snapshot at a given size. Drawing is a pure function of the
// two, so it is the same whether the terminal is fast or slow, and testable without one.
#pragma once

#include "fleet_model.hpp"

#include <string>
#include <vector>

namespace compass::top {

struct ViewState {
  size_t sort_column = 0;  // index into screen_columns()
  bool descending = false;
  std::string filter;      // case-insensitive substring of device_id, name, port or link state
  bool editing_filter = false;
  std::string selected;    // device_id; empty: the first row
  bool detail = false;
  std::string device;      // --device: only devices it matches
};

// What a key does to the state. Returns false when the program should quit.
enum class Key { kNone, kUp, kDown, kPageUp, kPageDown, kHome, kEnd, kEnter, kEscape, kBackspace, kChar };
bool apply_key(ViewState& state, Key key, char c, const std::vector<DeviceView>& rows);

// The rows the state shows, filtered and sorted.
std::vector<DeviceView> visible_rows(const ViewState& state, std::vector<DeviceView> all);

struct FrameStyle {
  bool colour = true;
  std::string title;  // left of the top line, e.g. "compass-top 0.1.0"
};

// width x height cells: the lines of the frame, each with its ANSI attributes (none when
// !style.colour, apart from reverse video for the header and the selection) and at most width
// visible characters.
std::vector<std::string> render(const ViewState& state, const std::vector<DeviceView>& rows, int width, int height,
                                const FrameStyle& style);

// Visible width of a line with escape sequences (UTF-8 code points, escapes count zero).
int visible_width(const std::string& line);

}  // namespace compass::top
