// Serial ports in raw 8N1 mode (termios).
#include "ohby/posix/serial.hpp"

#include <cerrno>
#include <fcntl.h>
#include <termios.h>
#include <unistd.h>

namespace ohby::posix {

namespace {

speed_t speed_of(std::uint32_t baud) {
    switch (baud) {
        case 50: return B50;
        case 75: return B75;
        case 110: return B110;
        case 134: return B134;
        case 150: return B150;
        case 200: return B200;
        case 300: return B300;
        case 600: return B600;
        case 1200: return B1200;
        case 1800: return B1800;
        case 2400: return B2400;
        case 4800: return B4800;
        case 9600: return B9600;
        case 19200: return B19200;
        case 38400: return B38400;
        case 57600: return B57600;
        case 115200: return B115200;
        case 230400: return B230400;
#ifdef B460800
        case 460800: return B460800;
        case 500000: return B500000;
        case 576000: return B576000;
        case 921600: return B921600;
        case 1000000: return B1000000;
        case 1152000: return B1152000;
        case 1500000: return B1500000;
        case 2000000: return B2000000;
        case 2500000: return B2500000;
        case 3000000: return B3000000;
        case 3500000: return B3500000;
        case 4000000: return B4000000;
#endif
        default: return B0;
    }
}

}  // namespace

bool standard_baud(std::uint32_t baud) { return speed_of(baud) != B0; }

SerialOpen open_raw_serial(const std::string& device, int access, std::uint32_t baud, unsigned char vmin) {
    SerialOpen r;
    const int fd = ::open(device.c_str(), access | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) {
        r.error = errno;
        return r;
    }
    auto fail = [&](SerialOpen::Stage stage) {
        r.error = errno;
        r.stage = stage;
        ::close(fd);
        return r;
    };
    termios t{};
    if (::tcgetattr(fd, &t) != 0) return fail(SerialOpen::Stage::not_serial);
    ::cfmakeraw(&t);
    t.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB | CSIZE | CRTSCTS);
    t.c_cflag |= CS8 | CREAD | CLOCAL;
    t.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
    t.c_cc[VMIN] = vmin;
    t.c_cc[VTIME] = 0;
    const speed_t speed = speed_of(baud);
    if (speed == B0) {
        errno = EINVAL;
        return fail(SerialOpen::Stage::configure);
    }
    if (::cfsetispeed(&t, speed) != 0 || ::cfsetospeed(&t, speed) != 0 || ::tcsetattr(fd, TCSANOW, &t) != 0) {
        return fail(SerialOpen::Stage::configure);
    }
    r.fd = fd;
    r.stage = SerialOpen::Stage::ok;
    return r;
}

}  // namespace ohby::posix
