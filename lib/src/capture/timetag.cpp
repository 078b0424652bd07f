// RTKLIB .tag reader and the logger-clock to GPS-time map (see timetag.hpp).
#include "ohby/capture/timetag.hpp"

#include <cmath>
#include <cstring>

#include <fmt/format.h>

#include "ohby/capture/rtklib.hpp"
#include "ohby/core/error.hpp"

namespace ohby::capture {

namespace {

constexpr std::size_t header_bytes = 64;
constexpr std::size_t start_bytes = 12;  // uint32 seconds + double fraction

template <class T>
T load(const std::uint8_t* p) {
    T v;
    std::memcpy(&v, p, sizeof v);
    return v;
}

}  // namespace

TimeTag read_time_tag(ByteReader& in) {
    TimeTag tag;
    const std::string where = in.name();
    tag.source = where;
    if (!in.ensure(header_bytes + start_bytes) || std::memcmp(in.data(), "TIMETAG", 7) != 0)
        throw core::DataError(where, "not an RTKLIB time-tag file (no \"TIMETAG\" header in the first 64 bytes)");
    const std::uint8_t* p = in.data();
    tag.header.assign(reinterpret_cast<const char*>(p), header_bytes - 4);
    tag.header.resize(std::strlen(tag.header.c_str()));
    tag.tick_f_ms = load<std::uint32_t>(p + header_bytes - 4);
    tag.start_s = load<std::uint32_t>(p + header_bytes);
    tag.start_frac_s = load<double>(p + header_bytes + 4);
    if (!(tag.start_frac_s >= 0.0 && tag.start_frac_s < 1.0))
        throw core::DataError(fmt::format("{}: byte {}", where, header_bytes + 4),
                              fmt::format("start time fraction {} s is not in [0, 1)", tag.start_frac_s));
    in.consume(header_bytes + start_bytes);
    // The records: read as 4-byte positions and as 8-byte ones at once; the size that divides the
    // body and keeps ticks and positions from going backwards is the file's.
    struct Reading {
        std::size_t bytes, records = 0;
        bool ok = true;
        std::uint64_t at = 0;  // bytes into the current record
        std::uint8_t rec[12] = {};
        std::uint32_t tick = 0;
        std::uint64_t pos = 0;
        std::uint64_t bad_byte = 0;
    };
    Reading r4{8}, r8{12};
    std::uint64_t offset = header_bytes + start_bytes;
    while (in.ensure(1)) {
        const std::size_t n = in.available();
        const std::uint8_t* d = in.data();
        for (std::size_t i = 0; i < n; ++i, ++offset) {
            for (Reading* r : {&r4, &r8}) {
                r->rec[r->at++] = d[i];
                if (r->at < r->bytes) continue;
                r->at = 0;
                const std::uint32_t tick = load<std::uint32_t>(r->rec);
                const std::uint64_t pos = r->bytes == 8 ? load<std::uint32_t>(r->rec + 4) : load<std::uint64_t>(r->rec + 4);
                if (r->ok && r->records > 0 && (tick < r->tick || pos < r->pos)) {
                    r->ok = false;
                    r->bad_byte = offset + 1 - r->bytes;
                }
                r->tick = tick;
                r->pos = pos;
                ++r->records;
            }
        }
        in.consume(n);
    }
    const bool fit4 = r4.ok && r4.at == 0, fit8 = r8.ok && r8.at == 0;
    const Reading* r = fit4 ? &r4 : fit8 ? &r8 : nullptr;
    if (!r) {
        if (r4.at == 0 && !r4.ok)
            throw core::DataError(fmt::format("{}: byte {}", where, r4.bad_byte), "tick or file position goes backwards");
        throw core::DataError(where, fmt::format("{} bytes of records are a whole number neither of 8-byte nor of 12-byte records",
                                                 offset - header_bytes - start_bytes));
    }
    tag.position_bytes = r == &r4 ? 4 : 8;
    tag.records = r->records;
    tag.last_tick_ms = r->tick;
    tag.last_position = r->pos;
    return tag;
}

TagTimeMap tag_time_map(const TimeTag& tag, double first_s, double last_s) {
    const std::string where = tag.source.empty() ? std::string("time tag") : tag.source;
    if (tag.records == 0) throw core::DataError(where, "the tag file has no records: no end time to scale the logger clock to");
    if (!(last_s > first_s))
        throw core::DataError(where, fmt::format("the log's last time {} s is not after its first {} s", last_s, first_s));
    if (tag.start_s < static_cast<std::uint64_t>(gps_epoch_1970_s))
        throw core::DataError(where, fmt::format("start time {} s since 1970 is before the GPS epoch", tag.start_s));
    TagTimeMap m;
    m.logger_first_s = first_s;
    m.logger_last_s = last_s;
    const auto week_s = static_cast<std::uint64_t>(s_per_week);
    // Whole seconds of the week first, then the fraction: the 1.7e9 s since 1970 cost no precision.
    m.gps_first_sow_s = static_cast<double>((tag.start_s - static_cast<std::uint64_t>(gps_epoch_1970_s)) % week_s) + tag.start_frac_s;
    m.span_s = tag.last_tick_ms * 1e-3;
    m.scale = m.span_s / (last_s - first_s);
    return m;
}

}  // namespace ohby::capture
