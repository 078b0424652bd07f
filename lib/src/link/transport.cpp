// Link URL parsing and the UDP, TCP and serial transports (POSIX sockets, termios).
#include "ohby/link/transport.hpp"

#include <cerrno>
#include <cstring>
#include <string>

#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include "ohby/core/error.hpp"
#include "ohby/posix/serial.hpp"

namespace ohby::link {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

std::string quoted(std::string_view s) { return "\"" + std::string(s) + "\""; }

[[noreturn]] void bad_url(std::string_view url, const std::string& what) {
    throw core::UsageError("link " + quoted(url) + ": " + what);
}

// Strict decimal parse of a port or baud rate.
std::uint64_t parse_number(std::string_view url, std::string_view s, const char* what) {
    if (s.empty()) bad_url(url, std::string("missing ") + what);
    if (s.size() > 10) bad_url(url, std::string(what) + " " + quoted(s) + " is too large");
    std::uint64_t v = 0;
    for (char c : s) {
        if (c < '0' || c > '9') bad_url(url, std::string(what) + " " + quoted(s) + " is not a number");
        v = v * 10 + static_cast<std::uint64_t>(c - '0');
    }
    return v;
}

std::uint16_t parse_port(std::string_view url, std::string_view s, bool allow_zero) {
    const std::uint64_t v = parse_number(url, s, "port");
    if (v > 65535 || (v == 0 && !allow_zero))
        bad_url(url, "port " + std::string(s) + " out of range " + (allow_zero ? "0" : "1") + "..65535");
    return static_cast<std::uint16_t>(v);
}

std::string errno_text(int e) { return std::strerror(e); }

// Lower-case first letter of strerror text, for GNU-style messages.
std::string err(int e) {
    std::string s = errno_text(e);
    if (!s.empty() && s[0] >= 'A' && s[0] <= 'Z' && !(s.size() > 1 && s[1] >= 'A' && s[1] <= 'Z'))
        s[0] = static_cast<char>(s[0] - 'A' + 'a');
    return s;
}

struct AddrInfo {
    addrinfo* list = nullptr;
    ~AddrInfo() { if (list) freeaddrinfo(list); }
};

// Resolve host:port; an empty host with `passive` means any address.
void resolve(AddrInfo& out, const std::string& host, std::uint16_t port, int socktype, bool passive,
             const std::string& name) {
    addrinfo hints{};
    hints.ai_family = AF_INET;  // IPv4: what radios, SITL and QGroundControl links use
    hints.ai_socktype = socktype;
    hints.ai_flags = passive ? AI_PASSIVE : 0;
    const std::string service = std::to_string(port);
    const int rc = getaddrinfo(host.empty() ? nullptr : host.c_str(), service.c_str(), &hints, &out.list);
    if (rc != 0 || !out.list)
        throw core::UnavailableError(name, "cannot resolve host " + quoted(host) + ": " + gai_strerror(rc));
}

// Wait until `fd` is readable (or writable); false on timeout. Retries on EINTR.
bool wait_fd(int fd, short events, milliseconds timeout, const std::string& name) {
    const auto deadline = Clock::now() + timeout;
    for (;;) {
        const auto left = std::chrono::duration_cast<milliseconds>(deadline - Clock::now()).count();
        pollfd p{fd, events, 0};
        const int rc = ::poll(&p, 1, left > 0 ? static_cast<int>(left) : 0);
        if (rc > 0) return true;
        if (rc == 0) return false;
        if (errno != EINTR) throw core::IoError(name, std::string("poll failed: ") + err(errno));
    }
}

std::uint16_t port_of(int fd) {
    sockaddr_storage ss{};
    socklen_t len = sizeof ss;
    if (getsockname(fd, reinterpret_cast<sockaddr*>(&ss), &len) != 0) return 0;
    if (ss.ss_family == AF_INET) return ntohs(reinterpret_cast<sockaddr_in*>(&ss)->sin_port);
    if (ss.ss_family == AF_INET6) return ntohs(reinterpret_cast<sockaddr_in6*>(&ss)->sin6_port);
    return 0;
}

// Write all bytes to a stream fd, waiting while it is full. MSG_NOSIGNAL for sockets so a
// closed peer gives EPIPE, not SIGPIPE.
void write_all(int fd, const std::uint8_t* data, std::size_t n, bool socket, const std::string& name) {
    while (n > 0) {
        const ssize_t w = socket ? ::send(fd, data, n, MSG_NOSIGNAL) : ::write(fd, data, n);
        if (w > 0) {
            data += w;
            n -= static_cast<std::size_t>(w);
            continue;
        }
        if (w < 0 && errno == EINTR) continue;
        if (w < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
            if (!wait_fd(fd, POLLOUT, std::chrono::seconds(5), name))
                throw core::IoError(name, "write stalled for 5 s");
            continue;
        }
        throw core::IoError(name, std::string("write failed: ") + err(w < 0 ? errno : EIO));
    }
}

}  // namespace

// --- URL ---------------------------------------------------------------------------------------

LinkUrl parse_link_url(std::string_view url) {
    LinkUrl u;
    u.text = std::string(url);
    const auto colon = url.find(':');
    if (colon == std::string_view::npos)
        bad_url(url, "expected udp:HOST:PORT, udpin:PORT, tcp:HOST:PORT, tcpin:PORT or serial:DEVICE:BAUD");
    const std::string_view scheme = url.substr(0, colon);
    const std::string_view rest = url.substr(colon + 1);
    if (scheme == "serial") {
        const auto last = rest.rfind(':');
        if (last == std::string_view::npos || last == 0)
            bad_url(url, "expected serial:DEVICE:BAUD, e.g. serial:/dev/ttyUSB0:57600");
        u.kind = LinkUrl::Kind::serial;
        u.device = std::string(rest.substr(0, last));
        const std::uint64_t baud = parse_number(url, rest.substr(last + 1), "baud rate");
        if (baud > 0xFFFFFFFFu || !posix::standard_baud(static_cast<std::uint32_t>(baud)))
            bad_url(url, "unsupported baud rate " + std::string(rest.substr(last + 1)));
        u.baud = static_cast<std::uint32_t>(baud);
        return u;
    }
    const bool listening = scheme == "udpin" || scheme == "tcpin";
    if (scheme == "udp" || scheme == "udpout") u.kind = LinkUrl::Kind::udp;
    else if (scheme == "udpin") u.kind = LinkUrl::Kind::udpin;
    else if (scheme == "tcp") u.kind = LinkUrl::Kind::tcp;
    else if (scheme == "tcpin") u.kind = LinkUrl::Kind::tcpin;
    else bad_url(url, "unknown link type " + quoted(scheme) + " (udp, udpin, tcp, tcpin, serial)");
    const auto last = rest.rfind(':');
    if (last == std::string_view::npos) {
        if (!listening) bad_url(url, "expected " + std::string(scheme) + ":HOST:PORT");
        u.port = parse_port(url, rest, true);
        return u;
    }
    u.host = std::string(rest.substr(0, last));
    if (u.host.empty() && !listening) bad_url(url, "missing host");
    if (u.host.find(':') != std::string::npos) bad_url(url, "expected " + std::string(scheme) + (listening ? ":[HOST:]PORT" : ":HOST:PORT"));
    u.port = parse_port(url, rest.substr(last + 1), listening);
    return u;
}

std::vector<std::uint8_t> Transport::receive(milliseconds timeout) {
    auto bytes = try_receive(timeout);
    if (bytes.empty())
        throw core::TimeoutError(name(), "nothing received in " + std::to_string(timeout.count()) + " ms");
    return bytes;
}

std::unique_ptr<Transport> open_link(const LinkUrl& u) {
    switch (u.kind) {
        case LinkUrl::Kind::udp: return UdpTransport::connect(u.host, u.port, u.text);
        case LinkUrl::Kind::udpin: return UdpTransport::listen(u.host, u.port, u.text);
        case LinkUrl::Kind::tcp: return TcpTransport::connect(u.host, u.port, std::chrono::seconds(5), u.text);
        case LinkUrl::Kind::tcpin: return TcpTransport::listen(u.host, u.port, u.text);
        case LinkUrl::Kind::serial: return SerialTransport::open(u.device, u.baud, u.text);
    }
    throw core::InternalError("link kind out of range");
}

std::unique_ptr<Transport> open_link(std::string_view url) { return open_link(parse_link_url(url)); }

// --- UDP ---------------------------------------------------------------------------------------

UdpTransport::UdpTransport(int fd, bool listening, std::string name)
    : fd_(fd), listening_(listening), name_(std::move(name)) {}

UdpTransport::~UdpTransport() { ::close(fd_); }

std::unique_ptr<UdpTransport> UdpTransport::connect(const std::string& host, std::uint16_t port,
                                                    std::string name) {
    if (name.empty()) name = "udp:" + host + ":" + std::to_string(port);
    AddrInfo ai;
    resolve(ai, host, port, SOCK_DGRAM, false, name);
    const int fd = ::socket(ai.list->ai_family, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (fd < 0) throw core::UnavailableError(name, std::string("cannot create socket: ") + err(errno));
    std::unique_ptr<UdpTransport> t(new UdpTransport(fd, false, std::move(name)));
    std::memcpy(&t->peer_, ai.list->ai_addr, ai.list->ai_addrlen);
    t->peer_len_ = ai.list->ai_addrlen;
    t->has_peer_ = true;
    return t;
}

std::unique_ptr<UdpTransport> UdpTransport::listen(const std::string& bind_host, std::uint16_t port,
                                                   std::string name) {
    if (name.empty()) name = "udpin:" + (bind_host.empty() ? "" : bind_host + ":") + std::to_string(port);
    AddrInfo ai;
    resolve(ai, bind_host, port, SOCK_DGRAM, true, name);
    const int fd = ::socket(ai.list->ai_family, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (fd < 0) throw core::UnavailableError(name, std::string("cannot create socket: ") + err(errno));
    // No SO_REUSEADDR: on Linux it would let a second udpin share the port and split traffic.
    if (::bind(fd, ai.list->ai_addr, ai.list->ai_addrlen) != 0) {
        const int e = errno;
        ::close(fd);
        throw core::UnavailableError(name, "cannot listen on port " + std::to_string(port) + ": " + err(e));
    }
    return std::unique_ptr<UdpTransport>(new UdpTransport(fd, true, std::move(name)));
}

std::uint16_t UdpTransport::local_port() const { return port_of(fd_); }

void UdpTransport::send(const std::uint8_t* data, std::size_t n) {
    if (!has_peer_) return;  // udpin before the first datagram: nobody to send to
    for (;;) {
        const ssize_t w = ::sendto(fd_, data, n, 0, reinterpret_cast<const sockaddr*>(&peer_), peer_len_);
        if (w == static_cast<ssize_t>(n)) return;
        if (w < 0 && errno == EINTR) continue;
        // A peer that is not (yet) listening shows up as ECONNREFUSED from an earlier ICMP
        // error; the datagram is lost either way, as on any UDP link.
        if (w < 0 && errno == ECONNREFUSED) return;
        throw core::IoError(name_, std::string("send failed: ") + err(w < 0 ? errno : EMSGSIZE));
    }
}

std::vector<std::uint8_t> UdpTransport::try_receive(milliseconds timeout) {
    const auto deadline = Clock::now() + timeout;
    for (;;) {
        const auto left = std::chrono::duration_cast<milliseconds>(deadline - Clock::now());
        if (!wait_fd(fd_, POLLIN, left.count() > 0 ? left : milliseconds(0), name_)) return {};
        std::vector<std::uint8_t> buf(65536);
        sockaddr_storage from{};
        socklen_t from_len = sizeof from;
        const ssize_t r = ::recvfrom(fd_, buf.data(), buf.size(), 0, reinterpret_cast<sockaddr*>(&from), &from_len);
        if (r < 0) {
            if (errno == EINTR || errno == EAGAIN || errno == ECONNREFUSED) {
                if (Clock::now() >= deadline) return {};
                continue;
            }
            throw core::IoError(name_, std::string("receive failed: ") + err(errno));
        }
        if (listening_) {  // reply to whoever spoke last
            peer_ = from;
            peer_len_ = from_len;
            has_peer_ = true;
        }
        buf.resize(static_cast<std::size_t>(r));
        if (!buf.empty()) return buf;
        if (Clock::now() >= deadline) return {};
    }
}

// --- TCP ---------------------------------------------------------------------------------------

TcpTransport::TcpTransport(int listen_fd, int conn_fd, std::string name)
    : listen_fd_(listen_fd), conn_fd_(conn_fd), name_(std::move(name)) {}

TcpTransport::~TcpTransport() {
    if (conn_fd_ >= 0) ::close(conn_fd_);
    if (listen_fd_ >= 0) ::close(listen_fd_);
}

std::unique_ptr<TcpTransport> TcpTransport::connect(const std::string& host, std::uint16_t port,
                                                    milliseconds timeout, std::string name) {
    if (name.empty()) name = "tcp:" + host + ":" + std::to_string(port);
    AddrInfo ai;
    resolve(ai, host, port, SOCK_STREAM, false, name);
    const int fd = ::socket(ai.list->ai_family, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    if (fd < 0) throw core::UnavailableError(name, std::string("cannot create socket: ") + err(errno));
    int rc = ::connect(fd, ai.list->ai_addr, ai.list->ai_addrlen);
    if (rc != 0 && errno == EINPROGRESS) {
        if (!wait_fd(fd, POLLOUT, timeout, name)) {
            ::close(fd);
            throw core::UnavailableError(name, "cannot connect: no answer in " + std::to_string(timeout.count()) + " ms");
        }
        int so_error = 0;
        socklen_t len = sizeof so_error;
        ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &so_error, &len);
        if (so_error != 0) {
            ::close(fd);
            throw core::UnavailableError(name, "cannot connect: " + err(so_error));
        }
    } else if (rc != 0) {
        const int e = errno;
        ::close(fd);
        throw core::UnavailableError(name, "cannot connect: " + err(e));
    }
    const int one = 1;
    ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    return std::unique_ptr<TcpTransport>(new TcpTransport(-1, fd, std::move(name)));
}

std::unique_ptr<TcpTransport> TcpTransport::listen(const std::string& bind_host, std::uint16_t port,
                                                   std::string name) {
    if (name.empty()) name = "tcpin:" + (bind_host.empty() ? "" : bind_host + ":") + std::to_string(port);
    AddrInfo ai;
    resolve(ai, bind_host, port, SOCK_STREAM, true, name);
    const int fd = ::socket(ai.list->ai_family, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    if (fd < 0) throw core::UnavailableError(name, std::string("cannot create socket: ") + err(errno));
    const int one = 1;
    ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    if (::bind(fd, ai.list->ai_addr, ai.list->ai_addrlen) != 0 || ::listen(fd, 4) != 0) {
        const int e = errno;
        ::close(fd);
        throw core::UnavailableError(name, "cannot listen on port " + std::to_string(port) + ": " + err(e));
    }
    return std::unique_ptr<TcpTransport>(new TcpTransport(fd, -1, std::move(name)));
}

std::uint16_t TcpTransport::local_port() const { return port_of(listen_fd_ >= 0 ? listen_fd_ : conn_fd_); }

void TcpTransport::send(const std::uint8_t* data, std::size_t n) {
    if (conn_fd_ < 0) {
        if (listen_fd_ >= 0) return;  // server without a client
        throw core::IoError(name_, "connection closed");
    }
    try {
        write_all(conn_fd_, data, n, true, name_);
    } catch (const core::IoError&) {
        if (listen_fd_ < 0) throw;
        ::close(conn_fd_);  // server: the client went away; wait for the next one
        conn_fd_ = -1;
    }
}

std::vector<std::uint8_t> TcpTransport::try_receive(milliseconds timeout) {
    const auto deadline = Clock::now() + timeout;
    for (;;) {
        const auto left = std::chrono::duration_cast<milliseconds>(deadline - Clock::now());
        const milliseconds wait = left.count() > 0 ? left : milliseconds(0);
        if (conn_fd_ < 0) {
            if (listen_fd_ < 0) throw core::IoError(name_, "connection closed");
            if (!wait_fd(listen_fd_, POLLIN, wait, name_)) return {};
            const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK);
            if (fd >= 0) {
                conn_fd_ = fd;
                const int one = 1;
                ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
            } else if (errno != EAGAIN && errno != EINTR && errno != ECONNABORTED) {
                throw core::IoError(name_, std::string("accept failed: ") + err(errno));
            }
            if (Clock::now() >= deadline && conn_fd_ < 0) return {};
            continue;
        }
        if (!wait_fd(conn_fd_, POLLIN, wait, name_)) return {};
        std::vector<std::uint8_t> buf(65536);
        const ssize_t r = ::recv(conn_fd_, buf.data(), buf.size(), 0);
        if (r > 0) {
            buf.resize(static_cast<std::size_t>(r));
            return buf;
        }
        if (r < 0 && (errno == EINTR || errno == EAGAIN)) {
            if (Clock::now() >= deadline) return {};
            continue;
        }
        const int e = r < 0 ? errno : 0;
        ::close(conn_fd_);
        conn_fd_ = -1;
        if (listen_fd_ < 0)
            throw core::IoError(name_, e ? "receive failed: " + err(e) : std::string("connection closed by peer"));
        if (Clock::now() >= deadline) return {};
    }
}

// --- serial ------------------------------------------------------------------------------------

SerialTransport::SerialTransport(int fd, std::string name) : fd_(fd), name_(std::move(name)) {}

SerialTransport::~SerialTransport() { ::close(fd_); }

std::unique_ptr<SerialTransport> SerialTransport::open(const std::string& device, std::uint32_t baud,
                                                       std::string name) {
    if (name.empty()) name = "serial:" + device + ":" + std::to_string(baud);
    if (!posix::standard_baud(baud)) throw core::UsageError(name, "unsupported baud rate " + std::to_string(baud));
    const posix::SerialOpen o = posix::open_raw_serial(device, O_RDWR, baud, 0);
    switch (o.stage) {
        case posix::SerialOpen::Stage::ok: break;
        case posix::SerialOpen::Stage::open: throw core::UnavailableError(name, "cannot open " + device + ": " + err(o.error));
        case posix::SerialOpen::Stage::not_serial:
            throw core::UnavailableError(name, device + " is not a serial port: " + err(o.error));
        case posix::SerialOpen::Stage::configure:
            throw core::UnavailableError(name, "cannot configure " + device + ": " + err(o.error));
    }
    const int fd = o.fd;
    ::tcflush(fd, TCIFLUSH);
    return std::unique_ptr<SerialTransport>(new SerialTransport(fd, std::move(name)));
}

void SerialTransport::send(const std::uint8_t* data, std::size_t n) { write_all(fd_, data, n, false, name_); }

std::vector<std::uint8_t> SerialTransport::try_receive(milliseconds timeout) {
    const auto deadline = Clock::now() + timeout;
    for (;;) {
        const auto left = std::chrono::duration_cast<milliseconds>(deadline - Clock::now());
        if (!wait_fd(fd_, POLLIN, left.count() > 0 ? left : milliseconds(0), name_)) return {};
        std::vector<std::uint8_t> buf(4096);
        const ssize_t r = ::read(fd_, buf.data(), buf.size());
        if (r > 0) {
            buf.resize(static_cast<std::size_t>(r));
            return buf;
        }
        if (r < 0 && (errno == EINTR || errno == EAGAIN)) {
            if (Clock::now() >= deadline) return {};
            continue;
        }
        // r == 0 or EIO: the device went away (a pty whose other side closed, a USB unplug).
        throw core::IoError(name_, r == 0 ? std::string("device closed") : "read failed: " + err(errno));
    }
}

}  // namespace ohby::link
