// open(2) + termios for a compass link.
#include "service/tty_open.hpp"

#include <fcntl.h>
#include <linux/serial.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace compass::service {

namespace {
speed_t baud_constant(std::uint32_t baud) {
  switch (baud) {
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    case 460800: return B460800;
    case 921600: return B921600;
    default: return B0;
  }
}

// The usual causes where errno alone does not say them: a path that is a file, pipe or socket
// rather than a serial device, and a device node the daemon's user may not open.
TtyOpenResult fail(int fd, const std::string& what) {
  TtyOpenResult r;
  r.error = errno;
  r.message = what + ": " + std::strerror(r.error);
  if (r.error == ENOTTY) r.message += " (not a tty)";
  if (r.error == EACCES || r.error == EPERM) r.message += " (dialout group? udev rule?)";
  if (fd >= 0) close(fd);
  return r;
}
}  // namespace

TtyOpenResult open_tty(const std::string& path, std::uint32_t baud) {
  const int fd = open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return fail(-1, "open " + path);
  if (ioctl(fd, TIOCEXCL) != 0) return fail(fd, "TIOCEXCL " + path);
  termios tio{};
  if (tcgetattr(fd, &tio) != 0) return fail(fd, "tcgetattr " + path);
  cfmakeraw(&tio);  // 8 data bits, no parity, no echo, no line discipline
  tio.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | CRTSCTS | PARENB);
  tio.c_cflag |= CLOCAL | CREAD | CS8;
  tio.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  tio.c_cc[VMIN] = 1;
  tio.c_cc[VTIME] = 0;
  const speed_t speed = baud_constant(baud);
  if (speed == B0) {
    errno = EINVAL;
    return fail(fd, "baud " + std::to_string(baud));
  }
  cfsetispeed(&tio, speed);
  cfsetospeed(&tio, speed);
  if (tcsetattr(fd, TCSANOW, &tio) != 0) return fail(fd, "tcsetattr " + path);
  TtyOpenResult r;
  serial_struct serial{};
  if (ioctl(fd, TIOCGSERIAL, &serial) == 0) {
    serial.flags |= ASYNC_LOW_LATENCY;
    r.low_latency = ioctl(fd, TIOCSSERIAL, &serial) == 0;
  }
  tcflush(fd, TCIFLUSH);  // bytes queued before we opened carry stale timestamps
  r.fd = fd;
  return r;
}

}  // namespace compass::service
