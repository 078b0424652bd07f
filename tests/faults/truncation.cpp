// Truncated logs at every byte offset: a ULog, a DataFlash log and a MAVLink capture, each cut at
// every offset and decoded. Never a crash, a hang or an unexpected exception; a cut log is either
// decoded (keep-going, or a cut at a message boundary) or refused with a core::DataError naming the
// byte offset (exit 65 in imu-capture); every record delivered before the cut equals the same record
// of the whole decode, so a cut never corrupts what came before it.
//
//   fault_truncation [--table] [--stride N]      (every N-th offset; default 23, 1: every offset)
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "ohby/capture/bytes.hpp"
#include "ohby/capture/dataflash.hpp"
#include "ohby/capture/sink.hpp"
#include "ohby/capture/ulog.hpp"
#include "ohby/core/error.hpp"
#include "ohby/io/records.hpp"
#include "ohby/link/frame.hpp"

namespace {

using namespace ohby;

std::string slurp(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    std::ostringstream s;
    s << f.rdbuf();
    return s.str();
}

/// Every record a decoder delivers, as its JSON line.
struct Collect : capture::Sink {
    std::vector<std::string> out;
    void imu(const rec::Imu& r) override { out.push_back(io::to_json(r)); }
    void gps(const rec::Gps& r) override { out.push_back(io::to_json(r)); }
    void nav(const rec::Nav& r) override { out.push_back(io::to_json(r)); }
};

struct Tally {
    std::vector<std::size_t> refused_at;  ///< the first few refused cuts
    std::size_t cuts = 0, decoded = 0, refused = 0, refused_unnamed = 0, other = 0, mismatched = 0;
    std::size_t records_full = 0;
    std::string first_problem;
    double seconds = 0;
    bool ok() const { return other == 0 && mismatched == 0 && refused_unnamed == 0; }
};

using Decode = std::function<void(const std::string& bytes, Collect& sink)>;

/// Decodes every prefix of `bytes` (offsets 0, stride, 2 stride, ..., size).
Tally every_prefix(const std::string& bytes, const Decode& decode, std::size_t stride) {
    Tally t;
    const auto t0 = std::chrono::steady_clock::now();
    Collect full;
    decode(bytes, full);
    t.records_full = full.out.size();
    for (std::size_t cut = 0; cut <= bytes.size(); cut += stride) {
        ++t.cuts;
        Collect got;
        try {
            decode(bytes.substr(0, cut), got);
            ++t.decoded;
        } catch (const core::DataError& e) {
            ++t.refused;
            if (t.refused_at.size() < 4) t.refused_at.push_back(cut);
            // The message names where: "byte N" or the source and offset.
            if (std::string(e.what()).find("byte") == std::string::npos) {
                if (t.refused_unnamed++ == 0) t.first_problem = fmt::format("cut {}: {}", cut, e.what());
            }
        } catch (const std::exception& e) {
            if (t.other++ == 0) t.first_problem = fmt::format("cut {}: unexpected {}", cut, e.what());
        }
        bool same = got.out.size() <= full.out.size();
        for (std::size_t i = 0; same && i < got.out.size(); ++i) same = got.out[i] == full.out[i];
        if (!same && t.mismatched++ == 0) {
            t.first_problem = fmt::format("cut {}: {} records, not a prefix of the {} of the whole log", cut,
                                          got.out.size(), full.out.size());
        }
    }
    t.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return t;
}

/// The first messages of a ULog up to the first message boundary at or after `min_bytes` of data
/// messages past the definitions: a small, valid log of the real file's layout.
std::string ulog_head(const std::string& log, std::size_t data_bytes) {
    std::size_t at = 16, data_start = 0;
    while (at + 3 <= log.size()) {
        const std::size_t size = static_cast<unsigned char>(log[at]) | (static_cast<unsigned char>(log[at + 1]) << 8);
        const char type = log[at + 2];
        if (type == 'D' && data_start == 0) data_start = at;
        at += 3 + size;
        if (data_start != 0 && at - data_start >= data_bytes) break;
    }
    return log.substr(0, std::min(at, log.size()));
}

/// A MAVLink capture: the golden frames (both directions) of tests/data/mavlink, three times over.
std::string mavlink_capture(const std::string& golden) {
    std::string bytes;
    std::istringstream in(golden);
    std::string line;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#') continue;
        const std::string hex = line.substr(line.find_last_of(' ') + 1);
        for (std::size_t i = 0; i + 1 < hex.size(); i += 2) bytes.push_back(static_cast<char>(std::stoi(hex.substr(i, 2), nullptr, 16)));
    }
    return bytes + bytes + bytes;
}

struct Row {
    std::string name, command;
    bool keep_going;
    std::size_t header_bytes;  ///< shorter cuts cannot be told to be this format: refused even with -k
    Tally t;
};

}  // namespace

int main(int argc, char** argv) {
    bool table = false;
    std::size_t stride = 23;  // ctest; examples/reliability.sh gives 1
    for (int i = 1; i < argc; ++i) {
        if (std::strcmp(argv[i], "--table") == 0) table = true;
        else if (std::strcmp(argv[i], "--stride") == 0 && i + 1 < argc) stride = std::stoul(argv[++i]);
    }
    const std::string data = OHBY_TEST_DATA;
    const std::string ulog = ulog_head(slurp(data + "/capture/pyulog_sample_log_small.ulg"), 16 * 1024);
    // The DataFlash log up to its last whole message (the longest prefix that decodes without
    // keep_going).
    const std::string df_all = slurp(data + "/capture/pymavlink_test.BIN");
    std::string df;
    for (std::size_t n = df_all.size(); n >= 1024 && df.empty(); --n) {
        try {
            capture::MemorySource src(df_all.substr(0, n), "log.bin");
            capture::ByteReader in(src, 1 << 17);
            Collect c;
            capture::decode_dataflash(in, c, {});
            df = df_all.substr(0, n);
        } catch (const core::DataError&) {
        }
    }
    const std::string mav = mavlink_capture(slurp(data + "/mavlink/golden-frames.txt"));

    std::vector<Row> rows;
    for (bool k : {false, true}) {
        Row r{fmt::format("truncated ULog ({} bytes{})", ulog.size(), k ? ", -k" : ""),
              fmt::format("decode_ulog on every prefix{}", k ? ", keep_going" : ""), k, 16, {}};
        r.t = every_prefix(ulog, [k](const std::string& b, Collect& s) {
            capture::MemorySource src(b, "log.ulg");
            capture::ByteReader in(src, 1 << 17);
            capture::UlogOptions o;
            o.keep_going = k;
            o.nav_topics = {"vehicle_attitude", "vehicle_global_position"};
            capture::decode_ulog(in, s, o);
        }, stride);
        rows.push_back(r);
    }
    for (bool k : {false, true}) {
        Row r{fmt::format("truncated DataFlash ({} bytes{})", df.size(), k ? ", -k" : ""),
              fmt::format("decode_dataflash on every prefix{}", k ? ", keep_going" : ""), k, 3, {}};
        r.t = every_prefix(df, [k](const std::string& b, Collect& s) {
            capture::MemorySource src(b, "log.bin");
            capture::ByteReader in(src, 1 << 17);
            capture::DataflashOptions o;
            o.keep_going = k;
            o.nav_message = "NKF1";
            capture::decode_dataflash(in, s, o);
        }, stride);
        rows.push_back(r);
    }
    {
        // The stream decoder has no error: a cut frame stays buffered. Frames out are compared
        // (raw bytes), fed in chunks of 7 bytes.
        Row r{fmt::format("truncated MAVLink capture ({} bytes)", mav.size()), "link::Parser::feed on every prefix", true, 0, {}};
        r.t = every_prefix(mav, [](const std::string& b, Collect& s) {
            link::Parser p;
            for (std::size_t i = 0; i < b.size(); i += 7) {
                const std::size_t n = std::min<std::size_t>(7, b.size() - i);
                for (const auto& f : p.feed(reinterpret_cast<const std::uint8_t*>(b.data()) + i, n)) {
                    s.out.emplace_back(f.raw.begin(), f.raw.end());
                }
            }
            if (p.stats().bad_crc != 0 || p.stats().bad_length != 0) {
                throw std::runtime_error(fmt::format("{} bad CRC, {} bad length in golden frames", p.stats().bad_crc, p.stats().bad_length));
            }
        }, 1);  // small: every offset always
        rows.push_back(r);
    }

    bool all_ok = true;
    for (const Row& r : rows) {
        const Tally& t = r.t;
        // With keep_going every cut must decode; without, a cut log is decoded or refused.
        bool ok = t.ok() && t.records_full > 0;
        if (r.keep_going) {
            for (std::size_t cut : t.refused_at) ok = ok && cut < r.header_bytes;
            ok = ok && t.refused <= r.header_bytes;
        }
        all_ok = all_ok && ok;
        const std::string got = fmt::format("{} cuts: {} decoded, {} refused (DataError naming the byte), {} other errors, {} with "
                                            "records not a prefix of the {} of the whole log; {:.1f} s{}",
                                            t.cuts, t.decoded, t.refused, t.other, t.mismatched, t.records_full, t.seconds,
                                            t.first_problem.empty() ? "" : "; " + t.first_problem);
        const std::string want = r.keep_going ? fmt::format("every cut of {}+ bytes decoded, records a prefix", r.header_bytes)
                                              : "decoded or refused (65), records a prefix";
        if (table) {
            std::printf("| %s | `%s` | %s | %s: %s |\n", r.name.c_str(), r.command.c_str(), want.c_str(), ok ? "ok" : "FAIL", got.c_str());
        } else {
            std::printf("%s  %s: %s\n", ok ? "ok  " : "FAIL", r.name.c_str(), got.c_str());
            if (!t.refused_at.empty()) std::printf("      first refused cuts: %s\n", fmt::format("{}", fmt::join(t.refused_at, " ")).c_str());
        }
    }
    return all_ok ? 0 : 1;
}
