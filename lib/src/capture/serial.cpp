// Serial device source: termios raw 8N1, poll-based reads with timeouts, raw byte log.
#include "ohby/capture/serial.hpp"

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <fmt/format.h>

#include "ohby/core/error.hpp"
#include "ohby/posix/serial.hpp"

namespace ohby::capture {

namespace {

double now_s() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

bool serial_baud_supported(int baud) { return baud > 0 && posix::standard_baud(static_cast<std::uint32_t>(baud)); }

SerialSource::SerialSource(const std::string& device, const SerialOptions& options) : name_(device), opt_(options) {
    if (!serial_baud_supported(opt_.baud))
        throw core::UsageError(fmt::format("--baud {}: not a standard rate (e.g. 9600, 115200, 921600)", opt_.baud));
    if (!(opt_.timeout_s >= 0) || !(opt_.duration_s >= 0) || !(opt_.reconnect_timeout_s >= 0))
        throw core::UsageError("serial timeout, duration and reconnect timeout must not be negative");
    open_device(false);
    if (!opt_.raw_log.empty()) {
        log_fd_ = ::open(opt_.raw_log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
        if (log_fd_ < 0) {
            int e = errno;
            ::close(fd_);
            fd_ = -1;
            throw core::CantCreateError(opt_.raw_log, fmt::format("cannot create raw log: {}", std::strerror(e)));
        }
    }
    start_s_ = now_s();
}

std::string SerialSource::open_device(bool quiet) {
    auto fail = [&](std::string why) -> std::string {
        if (quiet) return why;
        throw core::UnavailableError(name_, why);
    };
    const posix::SerialOpen o = posix::open_raw_serial(name_, O_RDONLY, static_cast<std::uint32_t>(opt_.baud), 1);
    fd_ = o.fd;
    switch (o.stage) {
        case posix::SerialOpen::Stage::ok: break;
        case posix::SerialOpen::Stage::open: return fail(fmt::format("cannot open device: {}", std::strerror(o.error)));
        case posix::SerialOpen::Stage::not_serial:
            return fail(fmt::format("not a serial device: {}", std::strerror(o.error)));
        case posix::SerialOpen::Stage::configure:
            return fail(fmt::format("cannot configure {} baud 8N1 raw: {}", opt_.baud, std::strerror(o.error)));
    }
    return {};
}

bool SerialSource::wait_for_device(const std::string& why) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
    if (!opt_.reconnect) {
        lost_ = why;
        return false;
    }
    if (opt_.on_event) opt_.on_event(fmt::format("{}; reconnecting (for up to {} s)", why, opt_.reconnect_timeout_s));
    const double lost_at = now_s();
    std::string last_error;
    for (;;) {
        if (opt_.stop && *opt_.stop) {
            stopped_ = true;
            return false;
        }
        const double t = now_s();
        if (opt_.duration_s > 0 && t - start_s_ >= opt_.duration_s) {
            expired_ = true;
            return false;
        }
        if (opt_.reconnect_timeout_s > 0 && t - lost_at >= opt_.reconnect_timeout_s) {
            lost_ = fmt::format("{}; not back within {} s ({})", why, opt_.reconnect_timeout_s, last_error);
            return false;
        }
        last_error = open_device(true);
        if (last_error.empty()) {
            ++reconnects_;
            if (opt_.on_event)
                opt_.on_event(fmt::format("device back after {:.1f} s (reconnection {}); capture goes on", now_s() - lost_at,
                                          reconnects_));
            return true;
        }
        // A signal (SIGINT) cuts the sleep short: the loop looks at the stop flag at once.
        ::usleep(100000);
    }
}

SerialSource::~SerialSource() {
    if (fd_ >= 0) ::close(fd_);
    if (log_fd_ >= 0) ::close(log_fd_);
}

std::size_t SerialSource::read_some(char* dst, std::size_t n) {
    if (stopped_ || expired_ || !lost_.empty()) return 0;
    double last = now_s();
    for (;;) {
        if (opt_.stop && *opt_.stop) {
            stopped_ = true;
            return 0;
        }
        double t = now_s();
        if (opt_.duration_s > 0 && t - start_s_ >= opt_.duration_s) {
            expired_ = true;
            return 0;
        }
        if (opt_.timeout_s > 0 && t - last >= opt_.timeout_s)
            throw core::TimeoutError(name_, fmt::format("no data for {} s", opt_.timeout_s));
        // Wake at least every 100 ms to look at the stop flag, the duration and the timeout.
        double wait_s = 0.1;
        if (opt_.duration_s > 0) wait_s = std::min(wait_s, opt_.duration_s - (t - start_s_));
        pollfd p{fd_, POLLIN, 0};
        int r = ::poll(&p, 1, static_cast<int>(std::ceil(std::max(wait_s, 0.0) * 1000.0)));
        if (r < 0) {
            if (errno == EINTR) continue;
            throw core::IoError(name_, fmt::format("poll: {}", std::strerror(errno)));
        }
        if (r == 0) continue;
        if (p.revents & POLLIN) {
            ssize_t got = ::read(fd_, dst, n);
            if (got > 0) {
                received_ += static_cast<std::uint64_t>(got);
                if (log_fd_ >= 0) {
                    const char* q = dst;
                    std::size_t left = static_cast<std::size_t>(got);
                    while (left > 0) {
                        ssize_t w = ::write(log_fd_, q, left);
                        if (w < 0 && errno == EINTR) continue;
                        if (w < 0) throw core::IoError(opt_.raw_log, fmt::format("write error: {}", std::strerror(errno)));
                        q += w;
                        left -= static_cast<std::size_t>(w);
                    }
                }
                return static_cast<std::size_t>(got);
            }
            if (got < 0 && (errno == EAGAIN || errno == EINTR)) continue;
            std::string why = got < 0 ? fmt::format("device disappeared after {} bytes: {}", received_, std::strerror(errno))
                                      : fmt::format("device disappeared after {} bytes (end of file)", received_);
            if (!wait_for_device(why)) return 0;
            last = now_s();
            continue;
        }
        if (p.revents & (POLLHUP | POLLERR | POLLNVAL)) {
            if (!wait_for_device(fmt::format("device disappeared after {} bytes (hang-up)", received_))) return 0;
            last = now_s();
            continue;
        }
    }
}

}  // namespace ohby::capture
