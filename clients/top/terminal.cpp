#include "terminal.hpp"

#include <poll.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cerrno>

namespace compass::top {

std::vector<KeyPress> decode_keys(const std::string& b) {
  std::vector<KeyPress> keys;
  for (size_t i = 0; i < b.size(); ++i) {
    const char c = b[i];
    if (c == '\x1b') {
      if (i + 1 >= b.size() || (b[i + 1] != '[' && b[i + 1] != 'O')) {
        keys.push_back({Key::kEscape, 0});
        continue;
      }
      // CSI or SS3: parameters, then one final byte.
      size_t j = i + 2;
      std::string params;
      while (j < b.size() && b[j] >= 0x20 && b[j] <= 0x3f) params += b[j++];
      if (j >= b.size()) break;
      const char final_byte = b[j];
      i = j;
      Key k = Key::kNone;
      switch (final_byte) {
        case 'A': k = Key::kUp; break;
        case 'B': k = Key::kDown; break;
        case 'H': k = Key::kHome; break;
        case 'F': k = Key::kEnd; break;
        case '~':
          if (params == "5") k = Key::kPageUp;
          if (params == "6") k = Key::kPageDown;
          if (params == "1" || params == "7") k = Key::kHome;
          if (params == "4" || params == "8") k = Key::kEnd;
          break;
        default: break;
      }
      if (k != Key::kNone) keys.push_back({k, 0});
      continue;
    }
    if (c == '\r' || c == '\n') {
      keys.push_back({Key::kEnter, 0});
    } else if (c == 0x7f || c == '\b') {
      keys.push_back({Key::kBackspace, 0});
    } else {
      keys.push_back({Key::kChar, c});
    }
  }
  return keys;
}

Terminal::Terminal(int in, int out) : in_(in), out_(out) {
  if (isatty(in_) && tcgetattr(in_, &saved_) == 0) {
    termios raw = saved_;
    // No echo, no line editing; signals (Ctrl-C) stay, so the program's handler still runs.
    raw.c_lflag &= static_cast<tcflag_t>(~(ECHO | ICANON | IEXTEN));
    raw.c_iflag &= static_cast<tcflag_t>(~(IXON | ICRNL));
    raw.c_cc[VMIN] = 0;
    raw.c_cc[VTIME] = 0;
    raw_ = tcsetattr(in_, TCSAFLUSH, &raw) == 0;
  }
  write_all("\x1b[?1049h\x1b[?25l\x1b[2J");  // alternate screen, cursor hidden
}

Terminal::~Terminal() {
  write_all("\x1b[0m\x1b[?25h\x1b[?1049l");
  if (raw_) (void)tcsetattr(in_, TCSAFLUSH, &saved_);
}

void Terminal::size(int& width, int& height) const {
  winsize ws{};
  if (ioctl(out_, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0 && ws.ws_row > 0) {
    width = ws.ws_col;
    height = ws.ws_row;
  } else {
    width = 80;
    height = 24;
  }
}

std::vector<KeyPress> Terminal::read_keys(std::chrono::milliseconds timeout) {
  pollfd p{in_, POLLIN, 0};
  if (poll(&p, 1, static_cast<int>(timeout.count())) <= 0 || (p.revents & POLLIN) == 0) {
    // A closed input (POLLHUP) would wake poll at once: wait the time out instead of spinning.
    if (p.revents & (POLLHUP | POLLERR | POLLNVAL)) {
      (void)poll(nullptr, 0, static_cast<int>(timeout.count()));
    }
    return {};
  }
  char buf[256];
  const ssize_t n = read(in_, buf, sizeof buf);
  if (n <= 0) {
    (void)poll(nullptr, 0, static_cast<int>(timeout.count()));
    return {};
  }
  return decode_keys(std::string(buf, static_cast<size_t>(n)));
}

void Terminal::draw(const std::vector<std::string>& lines, int width) {
  std::string frame = "\x1b[H";
  for (size_t i = 0; i < lines.size(); ++i) {
    frame += lines[i];
    // Erase the rest of a short line. A full-width line is left as it is: the cursor sits in the
    // last column there and an erase would take that character.
    if (visible_width(lines[i]) < width) frame += "\x1b[K";
    if (i + 1 < lines.size()) frame += "\r\n";
  }
  if (lines.empty() || visible_width(lines.back()) < width) frame += "\x1b[J";
  write_all(frame);
}

void Terminal::write_all(const std::string& s) {
  size_t done = 0;
  while (done < s.size()) {
    const ssize_t n = write(out_, s.data() + done, s.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;
    done += static_cast<size_t>(n);
  }
}

}  // namespace compass::top
