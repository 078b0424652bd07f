// Live serial capture over a real pty pair made by socat: raw mode, raw log, duration, stop flag,
// a device that vanishes (socat killed), timeouts; and the imu-capture tool under SIGINT.
#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <csignal>
#include <cstdlib>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <functional>
#include <spawn.h>
#include <sstream>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

#include "ohby/capture/gpsd.hpp"
#include "ohby/capture/nmea.hpp"
#include "ohby/capture/profile.hpp"
#include "ohby/capture/serial.hpp"
#include "ohby/core/error.hpp"

extern char** environ;

using namespace ohby;
using namespace ohby::capture;
namespace fs = std::filesystem;

namespace {

std::string slurp(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    std::ostringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

bool have_socat() { return std::system("command -v socat >/dev/null 2>&1") == 0; }

pid_t spawn(const std::vector<std::string>& args, const std::string& out = "/dev/null", const std::string& err = "/dev/null") {
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    pid_t pid = -1;
    // Signals the test harness may ignore are restored to their defaults in the child.
    posix_spawnattr_t at;
    posix_spawnattr_init(&at);
    sigset_t def;
    sigemptyset(&def);
    sigaddset(&def, SIGINT);
    sigaddset(&def, SIGTERM);
    posix_spawnattr_setsigdefault(&at, &def);
    posix_spawnattr_setflags(&at, POSIX_SPAWN_SETSIGDEF);
    int rc = posix_spawnp(&pid, argv[0], &fa, &at, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    posix_spawnattr_destroy(&at);
    return rc == 0 ? pid : -1;
}

/// Waits for the process at most timeout_s; kills it after that. Returns the exit status, or
/// -1 when it had to be killed or died by a signal.
int wait_for(pid_t pid, double timeout_s) {
    auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    for (;;) {
        int st = 0;
        pid_t r = ::waitpid(pid, &st, WNOHANG);
        if (r == pid) return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
        if (std::chrono::steady_clock::now() > end) {
            ::kill(pid, SIGKILL);
            ::waitpid(pid, &st, 0);
            return -1;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
}

bool wait_until(const std::function<bool()>& cond, double timeout_s) {
    auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (!cond()) {
        if (std::chrono::steady_clock::now() > end) return false;
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return true;
}

/// A pty pair linked as dir/ttyA (the device under test) and dir/ttyB (where the test writes).
struct PtyPair {
    fs::path dir, a, b;
    pid_t socat = -1;
    explicit PtyPair(const std::string& tag) {
        dir = fs::temp_directory_path() / ("ohby-serial-" + tag + "-" + std::to_string(::getpid()));
        fs::remove_all(dir);
        fs::create_directories(dir);
        a = dir / "ttyA";
        b = dir / "ttyB";
        socat = spawn({"socat", "pty,raw,echo=0,link=" + a.string(), "pty,raw,echo=0,link=" + b.string()});
        REQUIRE(socat > 0);
        REQUIRE(wait_until([&] { return fs::exists(a) && fs::exists(b); }, 5.0));
    }
    void write_b(const std::string& bytes) {
        int fd = ::open(b.c_str(), O_WRONLY | O_NOCTTY);
        REQUIRE(fd >= 0);
        std::size_t off = 0;
        while (off < bytes.size()) {
            ssize_t w = ::write(fd, bytes.data() + off, bytes.size() - off);
            REQUIRE(w > 0);
            off += static_cast<std::size_t>(w);
        }
        ::close(fd);
    }
    /// A new socat pair at the same paths: the device is back (as a USB adapter plugged in again).
    void restart() {
        kill_socat();
        std::error_code ec;
        fs::remove(a, ec);
        fs::remove(b, ec);
        socat = spawn({"socat", "pty,raw,echo=0,link=" + a.string(), "pty,raw,echo=0,link=" + b.string()});
        REQUIRE(socat > 0);
        REQUIRE(wait_until([&] { return fs::exists(a) && fs::exists(b); }, 5.0));
    }
    void kill_socat() {
        if (socat > 0) {
            ::kill(socat, SIGTERM);
            wait_for(socat, 5.0);
            socat = -1;
        }
    }
    ~PtyPair() {
        kill_socat();
        std::error_code ec;
        fs::remove_all(dir, ec);
    }
};

struct Collect : Sink {
    std::vector<rec::Gps> gpss;
    void gps(const rec::Gps& g) override { gpss.push_back(g); }
};

const std::string nmea_path = std::string(OHBY_TEST_DATA) + "/capture/neo-m8n.log";

// A capture that starts mid-sentence, as a live one does: from byte 37 of the gpsd log.
std::string nmea_bytes(std::size_t n) { return slurp(nmea_path).substr(37, n); }

NmeaStats decode_file(const std::string& path, Collect& c) {
    FdSource src(path);
    ByteReader in(src);
    return decode_nmea(in, c);
}

fs::path tool_path() {
    // Tests live in <build>/tests, tools in <build>/tools.
    return fs::read_symlink("/proc/self/exe").parent_path().parent_path() / "tools" / "imu-capture";
}

}  // namespace

TEST_CASE("serial: options are checked before anything is opened") {
    SerialOptions o;
    o.baud = 12345;
    CHECK_THROWS_AS(SerialSource("/dev/null", o), core::UsageError);
    CHECK(serial_baud_supported(9600));
    CHECK(serial_baud_supported(921600));
    CHECK_FALSE(serial_baud_supported(100000));
    o.baud = 9600;
    CHECK_THROWS_AS(SerialSource("/nonexistent/ttyUSB9", o), core::UnavailableError);
    // Not a tty: tcgetattr fails.
    CHECK_THROWS_AS(SerialSource("/dev/null", o), core::UnavailableError);
}

TEST_CASE("serial: a pty pair carries NMEA; the raw log holds the exact bytes and replays the same records") {
    if (!have_socat()) {
        WARN("socat not installed: live serial tests skipped");
        return;
    }
    PtyPair pty("nmea");
    std::string sent = nmea_bytes(12000);
    SerialOptions o;
    o.baud = 9600;
    o.duration_s = 1.5;
    o.raw_log = (pty.dir / "raw.nmea").string();
    Collect live;
    NmeaStats st;
    {
        SerialSource src(pty.a.string(), o);
        std::thread writer([&] { pty.write_b(sent); });
        ByteReader in(src);
        auto t0 = std::chrono::steady_clock::now();
        st = decode_nmea(in, live);
        double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        writer.join();
        CHECK(src.expired());
        CHECK_FALSE(src.stopped());
        CHECK(src.lost().empty());
        CHECK(src.received() == sent.size());
        CHECK(took == Approx(1.5).margin(0.3));
    }
    CHECK(slurp(o.raw_log) == sent);
    CHECK(st.partial_lines >= 1);  // the first line starts mid-sentence
    CHECK(st.bad() == 0);
    REQUIRE(live.gpss.size() > 10);
    Collect replay;
    NmeaStats st2 = decode_file(o.raw_log, replay);
    CHECK(st2.sentences == st.sentences);
    REQUIRE(replay.gpss.size() == live.gpss.size());
    for (std::size_t i = 0; i < live.gpss.size(); ++i) {
        CHECK(replay.gpss[i].t_s == live.gpss[i].t_s);
        CHECK(replay.gpss[i].lat_rad == live.gpss[i].lat_rad);
        CHECK(replay.gpss[i].h_m == live.gpss[i].h_m);
    }
}

TEST_CASE("serial: the stop flag ends the input; a vanishing device is reported; silence times out") {
    if (!have_socat()) {
        WARN("socat not installed: live serial tests skipped");
        return;
    }
    SECTION("stop flag") {
        PtyPair pty("stop");
        volatile std::sig_atomic_t stop = 0;
        SerialOptions o;
        o.stop = &stop;
        SerialSource src(pty.a.string(), o);
        std::thread t([&] {
            pty.write_b("$GPZDA,1*00\r\n");
            std::this_thread::sleep_for(std::chrono::milliseconds(300));
            stop = 1;
        });
        char buf[256];
        std::size_t total = 0, n;
        auto t0 = std::chrono::steady_clock::now();
        while ((n = src.read_some(buf, sizeof buf)) > 0) total += n;
        double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        t.join();
        CHECK(total == 13);
        CHECK(src.stopped());
        CHECK(took < 1.0);
    }
    SECTION("device vanishes: socat killed mid-stream") {
        PtyPair pty("vanish");
        SerialOptions o;
        SerialSource src(pty.a.string(), o);
        std::string sent = nmea_bytes(3000);
        pty.write_b(sent);
        char buf[4096];
        std::size_t total = 0;
        while (total < sent.size()) {
            std::size_t n = src.read_some(buf, sizeof buf);
            REQUIRE(n > 0);
            total += n;
        }
        pty.kill_socat();
        auto t0 = std::chrono::steady_clock::now();
        CHECK(src.read_some(buf, sizeof buf) == 0);
        CHECK(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < 2.0);
        CHECK_THAT(src.lost(), Catch::Contains("device disappeared after 3000 bytes"));
        CHECK(src.read_some(buf, sizeof buf) == 0);
    }
    SECTION("silence longer than the timeout") {
        PtyPair pty("timeout");
        SerialOptions o;
        o.timeout_s = 0.3;
        SerialSource src(pty.a.string(), o);
        char buf[16];
        auto t0 = std::chrono::steady_clock::now();
        CHECK_THROWS_AS(src.read_some(buf, sizeof buf), core::TimeoutError);
        CHECK(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() == Approx(0.3).margin(0.2));
    }
}

TEST_CASE("serial: imu-capture --device stops cleanly on SIGINT and reports a vanished device (exit 74)") {
    if (!have_socat()) {
        WARN("socat not installed: live serial tests skipped");
        return;
    }
    fs::path tool = tool_path();
    if (!fs::exists(tool)) {
        WARN("imu-capture not built (" << tool << "): tool-level serial tests skipped");
        return;
    }
    std::string sent = nmea_bytes(8000);
    for (int signal_no : {SIGINT, SIGTERM, 0}) {
        PtyPair pty("tool" + std::to_string(signal_no));
        std::string out = (pty.dir / "live.jsonl").string(), err = (pty.dir / "live.err").string();
        std::string raw = (pty.dir / "raw.nmea").string();
        pid_t pid = spawn({tool.string(), "--device", pty.a.string(), "--baud", "38400", "--raw-log", raw, "-v", "-o", out},
                          "/dev/null", err);
        REQUIRE(pid > 0);
        REQUIRE(wait_until([&] { return slurp(err).find("open at 38400 baud") != std::string::npos; }, 5.0));
        pty.write_b(sent);
        REQUIRE(wait_until([&] { return slurp(raw).size() == sent.size(); }, 5.0));
        // Live output is flushed record by record: records are there before the capture ends.
        REQUIRE(wait_until([&] { return slurp(out).find("\"type\":\"gps\"") != std::string::npos; }, 5.0));
        int status;
        if (signal_no != 0) {
            ::kill(pid, signal_no);
            status = wait_for(pid, 5.0);
            CHECK(status == 0);
            CHECK_THAT(slurp(err), Catch::Contains("stopped by signal after 8000 bytes"));
        } else {
            pty.kill_socat();
            status = wait_for(pid, 5.0);
            CHECK(status == 74);
            CHECK_THAT(slurp(err), Catch::Contains("device disappeared after 8000 bytes"));
        }
        CHECK(slurp(raw) == sent);
        // Replay of the raw log gives the same records (and the same header).
        std::string rout = (pty.dir / "replay.jsonl").string();
        pid_t rp = spawn({tool.string(), "--file", raw, "-o", rout});
        CHECK(wait_for(rp, 10.0) == 0);
        std::string live_text = slurp(out);
        CHECK(std::count(live_text.begin(), live_text.end(), '\n') == 11);  // header + 10 fixes
        CHECK(slurp(rout) == live_text);
    }
}

TEST_CASE("serial: imu-capture --device --profile: a binary IMU stream over a pty, SIGINT, replay") {
    if (!have_socat()) {
        WARN("socat not installed: live serial tests skipped");
        return;
    }
    fs::path tool = tool_path();
    if (!fs::exists(tool)) {
        WARN("imu-capture not built (" << tool << "): tool-level serial tests skipped");
        return;
    }
    const std::string profile = std::string(OHBY_TEST_DATA) + "/../../examples/devices/example-binary-imu.json";
    // 200 frames of the example layout at 200 Hz, joined mid-frame.
    std::string sent = "\x01\x02\x03";
    for (std::uint32_t k = 0; k < 200; ++k) {
        std::string f(24, '\0');
        f[0] = '\xAA';
        f[1] = '\x55';
        std::uint32_t t = 5000000u + 5000u * k;
        std::memcpy(&f[2], &t, 4);
        std::int16_t v[8] = {static_cast<std::int16_t>(k), -200, 300, 10, -20, -2000, 2500, static_cast<std::int16_t>(k)};
        std::memcpy(&f[6], v, 16);
        std::uint16_t crc = checksum_crc16_ccitt(reinterpret_cast<const std::uint8_t*>(f.data()) + 2, 20);
        std::memcpy(&f[22], &crc, 2);
        sent += f;
    }
    PtyPair pty("profile");
    std::string out = (pty.dir / "live.jsonl").string(), err = (pty.dir / "live.err").string();
    std::string raw = (pty.dir / "raw.bin").string();
    pid_t pid = spawn({tool.string(), "--device", pty.a.string(), "--baud", "921600", "--profile", profile, "--raw-log", raw,
                       "-v", "-o", out},
                      "/dev/null", err);
    REQUIRE(pid > 0);
    REQUIRE(wait_until([&] { return slurp(err).find("open at 921600 baud") != std::string::npos; }, 5.0));
    pty.write_b(sent);
    REQUIRE(wait_until([&] { return slurp(raw).size() == sent.size(); }, 5.0));
    REQUIRE(wait_until([&] {
        std::string text = slurp(out);
        return std::count(text.begin(), text.end(), '\n') >= 200;
    }, 5.0));
    ::kill(pid, SIGINT);
    CHECK(wait_for(pid, 5.0) == 0);
    CHECK(slurp(raw) == sent);
    std::string live_text = slurp(out);
    CHECK(std::count(live_text.begin(), live_text.end(), '\n') == 200);  // header + 199 (the first starts the clock)
    std::string rout = (pty.dir / "replay.jsonl").string();
    pid_t rp = spawn({tool.string(), "--file", raw, "--profile", profile, "-o", rout});
    CHECK(wait_for(rp, 10.0) == 0);
    CHECK(slurp(rout) == live_text);
}

TEST_CASE("gpsd: a real gpsd reading NMEA from a socat pty, through gpspipe -w on loopback") {
    if (!have_socat() || std::system("command -v gpsd >/dev/null 2>&1 && command -v gpspipe >/dev/null 2>&1") != 0) {
        WARN("socat, gpsd or gpspipe (Debian gpsd, gpsd-clients) not installed: real-gpsd test skipped");
        return;
    }
    std::string text = slurp(nmea_path);
    std::string nmea;  // the sentences without gpsd's '#' comment lines
    {
        std::istringstream ss(text);
        for (std::string l; std::getline(ss, l);)
            if (!l.empty() && l[0] != '#') nmea += l + "\n";
    }
    PtyPair pty("gpsd");
    const std::string port = std::to_string(20000 + ::getpid() % 20000);
    std::string gout = (pty.dir / "gpsd.err").string();
    // -N foreground, -n poll at once, -b read-only, -S port (loopback only by default), -F control socket.
    pid_t gp = spawn({"gpsd", "-N", "-n", "-b", "-S", port, "-F", (pty.dir / "gpsd.sock").string(), pty.a.string()}, "/dev/null", gout);
    REQUIRE(gp > 0);
    std::string pipe_out = (pty.dir / "pipe.jsonl").string();
    pid_t pp = -1;
    // gpspipe exits after 60 reports, or after 20 s at most.
    bool connected = wait_until([&] {
        if (pp > 0 && ::waitpid(pp, nullptr, WNOHANG) == 0) return slurp(pipe_out).find("\"WATCH\"") != std::string::npos;
        if (pp > 0) ::waitpid(pp, nullptr, 0);
        pp = spawn({"gpspipe", "-w", "-n", "60", "-x", "20", "localhost:" + port}, pipe_out);
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
        return slurp(pipe_out).find("\"WATCH\"") != std::string::npos;
    }, 10.0);
    if (!connected) {
        ::kill(gp, SIGTERM);
        wait_for(gp, 5.0);
        if (pp > 0) wait_for(pp, 1.0);
        FAIL("gpspipe could not connect to gpsd on port " << port << ": " << slurp(gout));
    }
    {
        // Paced like a receiver's burst: gpsd reads the pty as the bytes come.
        int fd = ::open(pty.b.c_str(), O_WRONLY | O_NOCTTY);
        REQUIRE(fd >= 0);
        std::istringstream ss(nmea);
        for (std::string l; std::getline(ss, l);) {
            l += "\n";
            REQUIRE(::write(fd, l.data(), l.size()) == static_cast<ssize_t>(l.size()));
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
        }
        ::close(fd);
    }
    // gpsd reports each epoch when the next begins: 23 epochs give 23 TPV (the first has no time).
    wait_until([&] {
        std::string t = slurp(pipe_out);
        std::size_t n = 0;
        for (std::size_t k = t.find("\"TPV\""); k != std::string::npos; k = t.find("\"TPV\"", k + 1)) ++n;
        return n >= 23;
    }, 8.0);
    ::kill(pp, SIGTERM);
    wait_for(pp, 5.0);
    ::kill(gp, SIGTERM);
    wait_for(gp, 5.0);

    Collect from_gpsd, from_nmea;
    GpsdStats st;
    {
        FdSource src(pipe_out);
        ByteReader in(src);
        st = decode_gpsd(in, from_gpsd);
    }
    {
        MemorySource src(nmea, "neo-m8n.log");
        ByteReader in(src);
        decode_nmea(in, from_nmea);
    }
    CHECK(st.bad == 0);
    CHECK(st.tpv > 0);
    // gpsd reports an epoch when the next begins: at most the last NMEA fix is unreported.
    CHECK(from_gpsd.gpss.size() + 1 >= from_nmea.gpss.size());
    REQUIRE(!from_gpsd.gpss.empty());
    const double week1024_s = 1024.0 * 7 * 86400;
    std::size_t matched = 0;
    for (const rec::Gps& g : from_gpsd.gpss) {
        for (const rec::Gps& n : from_nmea.gpss) {
            // gpsd moves this 2015 log by 1024 GPS weeks (to 2034).
            if (std::abs(g.t_s - n.t_s) > 1e-6 && std::abs(g.t_s - week1024_s - n.t_s) > 1e-6) continue;
            ++matched;
            CHECK(g.lat_rad == Approx(n.lat_rad).margin(1e-12));
            CHECK(g.lon_rad == Approx(n.lon_rad).margin(1e-12));
            CHECK(g.h_m == Approx(n.h_m).margin(1e-3));
        }
    }
    CHECK(matched == from_gpsd.gpss.size());
    WARN("real gpsd 3.x: " << st.tpv << " TPV, " << from_gpsd.gpss.size() << " fixes, " << from_nmea.gpss.size()
                           << " NMEA fixes, matched " << matched);
}

TEST_CASE("serial: --reconnect reopens a device that vanishes and comes back at the same path") {
    if (!have_socat()) {
        WARN("socat not installed: live serial tests skipped");
        return;
    }
    SECTION("the source reads on after the device is back") {
        PtyPair pty("reconnect");
        SerialOptions o;
        o.reconnect = true;
        o.reconnect_timeout_s = 10.0;
        std::vector<std::string> events;
        o.on_event = [&](const std::string& m) { events.push_back(m); };
        SerialSource src(pty.a.string(), o);
        const std::string all = nmea_bytes(6000);
        const std::string first = all.substr(0, 2500), second = all.substr(2500);
        pty.write_b(first);
        char buf[4096];
        std::string got;
        while (got.size() < first.size()) {
            std::size_t n = src.read_some(buf, sizeof buf);
            REQUIRE(n > 0);
            got.append(buf, n);
        }
        // The device vanishes while the reader waits, and is back 0.5 s later.
        std::thread back([&] {
            std::this_thread::sleep_for(std::chrono::milliseconds(200));
            pty.kill_socat();
            std::this_thread::sleep_for(std::chrono::milliseconds(500));
            pty.restart();
            // The reader opens the new pty within 100 ms; written before that, bytes would be lost.
            std::this_thread::sleep_for(std::chrono::milliseconds(400));
            pty.write_b(second);
        });
        while (got.size() < all.size()) {
            std::size_t n = src.read_some(buf, sizeof buf);
            if (n == 0) break;
            got.append(buf, n);
        }
        back.join();
        CHECK(got == all);
        CHECK(src.lost().empty());
        CHECK(src.reconnects() == 1);
        CHECK(src.received() == all.size());
        REQUIRE(events.size() == 2);
        CHECK_THAT(events[0], Catch::Contains("device disappeared after 2500 bytes") && Catch::Contains("reconnecting"));
        CHECK_THAT(events[1], Catch::Contains("device back after") && Catch::Contains("reconnection 1"));
    }
    SECTION("a device that stays away ends the input after the reconnect timeout") {
        PtyPair pty("reconnect-timeout");
        SerialOptions o;
        o.reconnect = true;
        o.reconnect_timeout_s = 0.5;
        SerialSource src(pty.a.string(), o);
        pty.write_b("$GPZDA,1*00\r\n");
        char buf[64];
        CHECK(src.read_some(buf, sizeof buf) == 13);
        pty.kill_socat();
        auto t0 = std::chrono::steady_clock::now();
        CHECK(src.read_some(buf, sizeof buf) == 0);
        double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        CHECK(took == Approx(0.5).margin(0.3));
        CHECK_THAT(src.lost(), Catch::Contains("device disappeared after 13 bytes") && Catch::Contains("not back within 0.5 s"));
        CHECK(src.reconnects() == 0);
    }
    SECTION("the stop flag ends the wait for a device") {
        PtyPair pty("reconnect-stop");
        volatile std::sig_atomic_t stop = 0;
        SerialOptions o;
        o.reconnect = true;
        o.reconnect_timeout_s = 0;  // for ever
        o.stop = &stop;
        SerialSource src(pty.a.string(), o);
        pty.kill_socat();
        std::thread t([&] {
            std::this_thread::sleep_for(std::chrono::milliseconds(400));
            stop = 1;
        });
        char buf[64];
        auto t0 = std::chrono::steady_clock::now();
        CHECK(src.read_some(buf, sizeof buf) == 0);
        t.join();
        CHECK(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < 1.5);
        CHECK(src.stopped());
        CHECK(src.lost().empty());
    }
}

TEST_CASE("serial: imu-capture --device --reconnect goes on after the device is back; replay gives the same records") {
    if (!have_socat()) {
        WARN("socat not installed: live serial tests skipped");
        return;
    }
    fs::path tool = tool_path();
    if (!fs::exists(tool)) {
        WARN("imu-capture not built (" << tool << "): tool-level serial tests skipped");
        return;
    }
    const std::string all = nmea_bytes(8000);
    const std::string first = all.substr(0, 4000), second = all.substr(4000);
    PtyPair pty("tool-reconnect");
    std::string out = (pty.dir / "live.jsonl").string(), err = (pty.dir / "live.err").string();
    std::string raw = (pty.dir / "raw.nmea").string();
    pid_t pid = spawn({tool.string(), "--device", pty.a.string(), "--reconnect", "--reconnect-timeout-s", "20", "--raw-log", raw,
                       "-v", "-o", out},
                      "/dev/null", err);
    REQUIRE(pid > 0);
    REQUIRE(wait_until([&] { return slurp(err).find("open at 115200 baud") != std::string::npos; }, 5.0));
    pty.write_b(first);
    REQUIRE(wait_until([&] { return slurp(raw).size() == first.size(); }, 5.0));
    REQUIRE(wait_until([&] { return slurp(out).find("\"type\":\"gps\"") != std::string::npos; }, 5.0));
    const std::string before_text = slurp(out);
    const auto before = std::count(before_text.begin(), before_text.end(), '\n');
    pty.kill_socat();
    REQUIRE(wait_until([&] { return slurp(err).find("reconnecting") != std::string::npos; }, 5.0));
    pty.restart();
    REQUIRE(wait_until([&] { return slurp(err).find("device back after") != std::string::npos; }, 5.0));
    pty.write_b(second);
    REQUIRE(wait_until([&] { return slurp(raw).size() == all.size(); }, 5.0));
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    ::kill(pid, SIGINT);
    // A reconnection means bytes may be missing: the capture finishes with status 1.
    CHECK(wait_for(pid, 5.0) == 1);
    const std::string e = slurp(err);
    CHECK_THAT(e, Catch::Contains("device disappeared after 4000 bytes"));
    CHECK_THAT(e, Catch::Contains("1 reconnection(s)"));
    CHECK_THAT(e, Catch::Contains("stopped by signal after 8000 bytes"));
    CHECK(slurp(raw) == all);
    const std::string live_text = slurp(out);
    CHECK(std::count(live_text.begin(), live_text.end(), '\n') > before);
    // Replay of the raw log (both halves, as received) gives the same records.
    std::string rout = (pty.dir / "replay.jsonl").string();
    pid_t rp = spawn({tool.string(), "--file", raw, "-o", rout});
    CHECK(wait_for(rp, 10.0) == 0);
    CHECK(slurp(rout) == live_text);
}
