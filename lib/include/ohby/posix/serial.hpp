// Serial ports in raw 8N1 mode (termios), shared by imu-capture's device source and the MAVLink
// serial transport.
#pragma once

#include <cstdint>
#include <string>

namespace ohby::posix {

/// True when `baud` is a standard termios rate on this system (50 ... 4000000 on Linux).
bool standard_baud(std::uint32_t baud);

/// Outcome of open_raw_serial.
struct SerialOpen {
    enum class Stage { ok, open, not_serial, configure };
    int fd = -1;                ///< the open descriptor (Stage::ok), else -1
    Stage stage = Stage::open;  ///< where it failed
    int error = 0;              ///< errno of the failure
};

/// Opens `device` with `access` (O_RDONLY or O_RDWR; O_NOCTTY, O_NONBLOCK and O_CLOEXEC are added)
/// and sets it to raw mode at `baud`, as cfmakeraw: no echo, no canonical lines, no signals, no
/// CR/NL translation; 8 data bits, no parity, 1 stop bit, receiver on, modem lines ignored, no
/// hardware or software flow control; VMIN `vmin`, VTIME 0. The caller checks standard_baud
/// first. On failure nothing stays open.
SerialOpen open_raw_serial(const std::string& device, int access, std::uint32_t baud, unsigned char vmin);

}  // namespace ohby::posix
