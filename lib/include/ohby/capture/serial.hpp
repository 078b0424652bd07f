// Live byte source: a serial device (termios raw 8N1) with read timeouts, a capture duration, a
// stop flag for signals, and a raw log of the exact bytes received.
#pragma once

#include <csignal>
#include <cstdint>
#include <functional>
#include <string>

#include "ohby/capture/bytes.hpp"

namespace ohby::capture {

struct SerialOptions {
    int baud = 115200;             ///< a standard rate: 50 ... 4000000 [bit/s]
    double timeout_s = 10.0;       ///< no byte for this long is an error (0: wait for ever) [s]
    double duration_s = 0.0;       ///< end of input after this long (0: until stopped) [s]
    std::string raw_log;           ///< file receiving every byte read, unbuffered ("" for none)
    /// Checked while waiting: non-zero ends the input (SIGINT/SIGTERM handler).
    const volatile std::sig_atomic_t* stop = nullptr;
    /// When the device disappears, try to reopen the same path (every 100 ms) and go on reading,
    /// instead of ending the input.
    bool reconnect = false;
    /// Give up reconnecting after this long without the device (0: never) [s].
    double reconnect_timeout_s = 30.0;
    /// Told of each loss and each reconnection (a line for the user), when set.
    std::function<void(const std::string&)> on_event;
};

/// True when `baud` is a rate termios defines (B50 ... B4000000).
bool serial_baud_supported(int baud);

/// A serial device (or pty) in raw mode, 8 data bits, no parity, 1 stop bit, no flow control.
/// read_some waits (poll) for bytes; it returns 0 (end of input) once the duration is over or the
/// stop flag is set, and also when the device disappears (read error, end of file or hang-up), so
/// that decoders finish what they hold; lost() then says why and the caller reports it
/// (core::IoError). With options.reconnect a vanished device is reopened at the same path
/// (same rate and mode) as soon as it is back, and reading goes on (reconnects() counts it); only
/// when it stays away for reconnect_timeout_s does the input end as above. While it is away the
/// stop flag and the duration still end the input; the silence timeout counts from the reconnection. Throws core::UsageError for an unsupported baud rate,
/// core::UnavailableError when the device cannot be opened or configured, core::TimeoutError when
/// nothing arrives for timeout_s, core::CantCreateError when the raw log cannot be created,
/// core::IoError when it cannot be written.
class SerialSource : public ByteSource {
public:
    SerialSource(const std::string& device, const SerialOptions& options);
    ~SerialSource() override;
    SerialSource(const SerialSource&) = delete;
    SerialSource& operator=(const SerialSource&) = delete;
    std::size_t read_some(char* dst, std::size_t n) override;
    const std::string& name() const override { return name_; }
    /// Bytes received so far.
    std::uint64_t received() const { return received_; }
    /// True when the input ended because of the stop flag.
    bool stopped() const { return stopped_; }
    /// True when the input ended because the duration was over.
    bool expired() const { return expired_; }
    /// Why the device was lost ("" while it is there).
    const std::string& lost() const { return lost_; }
    /// Times the device came back after vanishing (options.reconnect).
    std::size_t reconnects() const { return reconnects_; }

private:
    /// Opens and configures the device; returns "" or, when `quiet`, why it failed (else throws).
    std::string open_device(bool quiet);
    /// After a loss: waits for the device to come back; false when it did not (lost_ is set).
    bool wait_for_device(const std::string& why);

    int fd_ = -1;
    int log_fd_ = -1;
    std::string name_;
    SerialOptions opt_;
    double start_s_ = 0.0;
    std::uint64_t received_ = 0;
    bool stopped_ = false, expired_ = false;
    std::string lost_;
    std::size_t reconnects_ = 0;
};

}  // namespace ohby::capture
