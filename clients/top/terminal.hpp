// The terminal under the full screen: raw keyboard input (termios), the alternate screen, its
// size, and the keys decoded from the bytes a terminal sends. Restores the terminal as it was on
// destruction, whatever made the program leave.
#pragma once

#include "table_view.hpp"

#include <chrono>
#include <string>
#include <vector>

#include <termios.h>

namespace compass::top {

struct KeyPress {
  Key key = Key::kNone;
  char c = 0;
};

// Decodes the bytes of one read into keys (arrows, page keys, Home/End as VT100/xterm send them;
// a lone ESC is Escape). Unknown sequences are dropped.
std::vector<KeyPress> decode_keys(const std::string& bytes);

class Terminal {
 public:
  // in/out: file descriptors (stdin, stdout). Raw mode only when in is a terminal.
  Terminal(int in, int out);
  ~Terminal();
  Terminal(const Terminal&) = delete;
  Terminal& operator=(const Terminal&) = delete;

  // Columns and lines (80x24 when the terminal does not say).
  void size(int& width, int& height) const;
  // Waits up to timeout for keys (or a signal); returns what arrived.
  std::vector<KeyPress> read_keys(std::chrono::milliseconds timeout);
  // Draws the frame over the previous one in a single write.
  void draw(const std::vector<std::string>& lines, int width);

 private:
  void write_all(const std::string& s);

  int in_, out_;
  bool raw_ = false;
  termios saved_{};
};

}  // namespace compass::top
