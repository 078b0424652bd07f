// bench_io: records/s of the JSONL and CSV readers and writers, per record type, against a
// baseline (reading the same bytes and scanning them for newlines) run in the same process.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <string>
#include <unistd.h>

#include <fmt/format.h>

#include "ohby/io/records.hpp"

using namespace ohby;
using Clock = std::chrono::steady_clock;

namespace {

double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

template <class T>
T make(std::size_t i);

template <>
rec::Imu make<rec::Imu>(std::size_t i) {
    double t = static_cast<double>(i) * 0.005;
    return {100.0 + t, 0.005, 0.01 * std::sin(t), -0.02 * std::cos(t), 0.003 * t, 0.1 + std::sin(3 * t),
            -0.2 * std::cos(t), -9.80665 + 0.01 * std::sin(7 * t)};
}

template <>
rec::Gps make<rec::Gps>(std::size_t i) {
    rec::Gps g;
    double t = static_cast<double>(i) * 0.2;
    g.t_s = 100 + t;
    g.lat_rad = -0.6617 + 1e-7 * t;
    g.lon_rad = 2.533 + 2e-7 * std::sin(t);
    g.h_m = 90 + std::sin(t);
    g.vn_mps = 1.5 * std::cos(t);
    g.ve_mps = 2.5 * std::sin(t);
    g.vd_mps = -0.1;
    g.pos_n_std_m = g.pos_e_std_m = 1.2;
    g.pos_d_std_m = 2.5;
    g.fix = "3d";
    g.sats = 11;
    g.hdop = 0.8;
    return g;
}

template <>
rec::Nav make<rec::Nav>(std::size_t i) {
    rec::Nav n;
    double t = static_cast<double>(i) * 0.005;
    n.t_s = 100 + t;
    n.lat_rad = -0.6617 + 1e-7 * t;
    n.lon_rad = 2.533 + 2e-7 * std::sin(t);
    n.h_m = 90 + std::sin(t);
    n.vn_mps = 1.5 * std::cos(t);
    n.ve_mps = 2.5 * std::sin(t);
    n.vd_mps = -0.1 * t;
    n.roll_rad = 0.1 * std::sin(t);
    n.pitch_rad = 0.05 * std::cos(t);
    n.yaw_rad = std::fmod(t, 6.28) - 3.14;
    n.source = "ins";
    return n;
}

template <>
rec::Waypoint make<rec::Waypoint>(std::size_t i) {
    rec::Waypoint w;
    w.seq = static_cast<std::int64_t>(i);
    w.lat_rad = -0.6617 + 1e-6 * static_cast<double>(i % 1000);
    w.lon_rad = 2.533 + 1e-6 * static_cast<double>(i % 777);
    w.alt_m = 20 + static_cast<double>(i % 50);
    w.task = i % 3 ? "none" : "hover";
    w.hold_s = 5;
    return w;
}

/// Baseline: read the file and count newlines (what any line-oriented reader must at least do).
double baseline_s(const std::string& path, std::size_t& lines) {
    auto t0 = Clock::now();
    int fd = ::open(path.c_str(), O_RDONLY);
    static char buf[1 << 18];
    lines = 0;
    ssize_t n;
    while ((n = ::read(fd, buf, sizeof buf)) > 0) {
        const char* p = buf;
        const char* end = buf + n;
        while ((p = static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p))))) {
            ++lines;
            ++p;
        }
    }
    ::close(fd);
    return seconds_since(t0);
}

template <class T>
void bench(const char* type, std::size_t n, io::Format fmt, const std::string& path, const char* only) {
    if (only && std::string(only) != std::string(type) + "/" + std::string(io::format_name(fmt))) return;
    // Write.
    auto t0 = Clock::now();
    {
        io::Output out(path);
        io::WriterOptions wo;
        wo.format = fmt;
        io::RecordWriter w(out, rec::Header{"ohby/bench/1", "bench_io", {}, {}}, wo);
        for (std::size_t i = 0; i < n; ++i) w.write(rec::Record(make<T>(i)));
        w.finish();
        out.close();
    }
    double tw = seconds_since(t0);
    // Read.
    t0 = Clock::now();
    std::size_t got = 0;
    {
        io::LineReader lr(path);
        io::ReaderOptions ro;
        ro.format = fmt;
        io::RecordReader rd(lr, ro);
        rec::Record r;
        while (rd.next(r)) ++got;
    }
    double tr = seconds_since(t0);
    if (got != n) {
        std::fprintf(stderr, "bench_io: read %zu of %zu records\n", got, n);
        std::exit(1);
    }
    std::size_t lines = 0;
    double tb = baseline_s(path, lines);
    std::printf("%-9s %-6s %9.0f %9.0f %9.0f %8.1f\n", type, std::string(io::format_name(fmt)).c_str(),
                static_cast<double>(n) / tw, static_cast<double>(n) / tr, static_cast<double>(n) / (tw + tr),
                (tw + tr) / tb);
}

}  // namespace

int main(int argc, char** argv) {
    // usage: bench_io [RECORDS [TYPE/FORMAT]], e.g. `bench_io 200000 imu/csv` runs one row.
    std::size_t n = argc > 1 ? std::strtoul(argv[1], nullptr, 10) : 1000000;
    const char* only = argc > 2 ? argv[2] : nullptr;
    std::string path = fmt::format("/tmp/ohby-bench-io-{}", ::getpid());
    std::printf("bench_io: %zu records per run; rates in records/s; 'x baseline' = time of write+read\n"
                "over time of reading the same file and counting its newlines\n", n);
    std::printf("%-9s %-6s %9s %9s %9s %8s\n", "type", "format", "write", "read", "read+write", "x baseline");
    for (io::Format f : {io::Format::csv, io::Format::jsonl}) {
        bench<rec::Imu>("imu", n, f, path, only);
        bench<rec::Gps>("gps", n, f, path, only);
        bench<rec::Nav>("nav", n, f, path, only);
        bench<rec::Waypoint>("waypoint", n, f, path, only);
    }
    std::remove(path.c_str());
    return 0;
}
