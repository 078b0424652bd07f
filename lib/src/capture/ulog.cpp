// PX4 ULog streaming decoder (PX4 "ULog File Format"; edge cases as pyulog's core.py).
#include "ohby/capture/ulog.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <memory>
#include <unordered_map>

#include <fmt/format.h>

#include "ohby/core/error.hpp"
#include "ohby/core/text.hpp"
#include "ohby/core/units.hpp"
#include "ohby/geo/wgs84.hpp"
#include "ohby/math/rotation.hpp"
#include "ohby/rec/fields.hpp"

#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "the ULog decoder reads little-endian values with memcpy: port it before use on big-endian hosts"
#endif

namespace ohby::capture {

namespace {

constexpr std::uint8_t sync_magic[8] = {0x2F, 0x73, 0x13, 0x20, 0x25, 0x0C, 0xBB, 0x12};
constexpr int max_nesting = 32;
// Bounds on what a log can make the decoder hold (real PX4 logs: ~50 info keys, ~1500
// parameters, ~300 formats and subscriptions). Info and parameters beyond them are counted and
// skipped; formats and subscriptions beyond them are an error (the data could not be decoded).
constexpr std::size_t max_info_keys = 1024;
constexpr std::size_t max_info_bytes = std::size_t{16} << 20;
constexpr std::size_t max_params = 100000;
constexpr std::size_t max_formats = 65536;
constexpr std::size_t max_subscriptions = 65536;
constexpr std::size_t max_flat_fields = 4000000;

enum class Basic : std::uint8_t { i8, u8, i16, u16, i32, u32, i64, u64, f32, f64, boolean, chr, none };

Basic basic_of(std::string_view t) {
    static const std::pair<std::string_view, Basic> table[] = {
        {"int8_t", Basic::i8},   {"uint8_t", Basic::u8},   {"int16_t", Basic::i16}, {"uint16_t", Basic::u16},
        {"int32_t", Basic::i32}, {"uint32_t", Basic::u32}, {"int64_t", Basic::i64}, {"uint64_t", Basic::u64},
        {"float", Basic::f32},   {"double", Basic::f64},   {"bool", Basic::boolean}, {"char", Basic::chr}};
    for (const auto& [n, b] : table)
        if (n == t) return b;
    return Basic::none;
}

std::size_t size_of(Basic b) {
    switch (b) {
        case Basic::i8: case Basic::u8: case Basic::boolean: case Basic::chr: return 1;
        case Basic::i16: case Basic::u16: return 2;
        case Basic::i32: case Basic::u32: case Basic::f32: return 4;
        case Basic::i64: case Basic::u64: case Basic::f64: return 8;
        case Basic::none: return 0;
    }
    return 0;
}

template <class T>
T load(const std::uint8_t* p) {
    T v;
    std::memcpy(&v, p, sizeof v);
    return v;
}

double value_at(const std::uint8_t* p, Basic b) {
    switch (b) {
        case Basic::i8: return load<std::int8_t>(p);
        case Basic::u8: case Basic::boolean: case Basic::chr: return load<std::uint8_t>(p);
        case Basic::i16: return load<std::int16_t>(p);
        case Basic::u16: return load<std::uint16_t>(p);
        case Basic::i32: return load<std::int32_t>(p);
        case Basic::u32: return load<std::uint32_t>(p);
        case Basic::i64: return static_cast<double>(load<std::int64_t>(p));
        case Basic::u64: return static_cast<double>(load<std::uint64_t>(p));
        case Basic::f32: return load<float>(p);
        case Basic::f64: return load<double>(p);
        case Basic::none: return 0.0;
    }
    return 0.0;
}

struct FormatField {
    std::string type;  ///< type name without the array part
    std::size_t count = 1;
    std::string name;
};

struct Format {
    std::vector<FormatField> fields;
};

/// One flattened basic field of a subscription: "gyro_rad[0]", "a.b[2].c".
struct Flat {
    std::string name;
    Basic type;
    std::size_t offset;
};

/// A field the roles read: where it is and how it is stored (absent when type is none).
struct Ref {
    Basic type = Basic::none;
    std::size_t offset = 0;
    bool present() const { return type != Basic::none; }
    double get(const std::uint8_t* d) const { return value_at(d + offset, type); }
    /// The field as an unsigned count (timestamps [us]): a u64 exactly; another type (a format
    /// that declares the field otherwise) when it is a finite value in range, else 0 ("no time"),
    /// so that the conversion is defined.
    std::uint64_t get_u64(const std::uint8_t* d) const {
        if (type == Basic::u64) return load<std::uint64_t>(d + offset);
        const double v = get(d);
        return v >= 0 && v < 18446744073709551616.0 ? static_cast<std::uint64_t>(v) : 0;
    }
    /// The field as an int (enumerations, counts), or `otherwise` when it is not a number in range.
    int get_int(const std::uint8_t* d, int otherwise) const {
        const double v = get(d);
        return v >= -2147483648.0 && v <= 2147483647.0 ? static_cast<int>(v) : otherwise;
    }
};

enum class Role { none, imu, gps, att, pos, lpos, mag, baro };


/// One field of a dumped topic: a basic value, or (count > 0) a char array given as a string.
struct DumpField {
    std::string name;
    Basic type;
    std::size_t offset;
    std::size_t chars = 0;  ///< char array length (type chr), else 0
};

/// The fields of a dumped topic: the flattened fields, with each char array made one string.
std::vector<DumpField> dump_fields(const std::vector<Flat>& flat) {
    std::vector<DumpField> out;
    for (std::size_t i = 0; i < flat.size(); ++i) {
        const Flat& f = flat[i];
        if (f.name.rfind("_padding", 0) == 0) continue;  // pyulog's ulog2csv leaves padding out
        const std::string_view first = "[0]";
        if (f.type == Basic::chr && core::ends_with(f.name, first)) {
            std::string base = f.name.substr(0, f.name.size() - first.size());
            std::size_t k = 1;
            while (i + k < flat.size() && flat[i + k].type == Basic::chr && flat[i + k].name == fmt::format("{}[{}]", base, k)) ++k;
            out.push_back({std::move(base), Basic::chr, f.offset, k});
            i += k - 1;
            continue;
        }
        out.push_back({f.name, f.type, f.offset, 0});
    }
    // A field named as one of the record's own keys is written with a leading underscore (PX4
    // names no field so but _padding, which is left out).
    for (DumpField& f : out)
        if (f.name == "type" || f.name == "t_s" || f.name == "topic" || f.name == "multi_id") f.name.insert(0, "_");
    return out;
}

/// Appends `s` as a JSON string; bytes outside printable ASCII are escaped (\u00XX, as Latin-1),
/// so that any logged bytes give valid JSON.
void append_json_string(std::string& out, std::string_view s) {
    out.push_back('"');
    for (char c : s) {
        const auto u = static_cast<unsigned char>(c);
        if (c == '"' || c == '\\') {
            out.push_back('\\');
            out.push_back(c);
        } else if (u < 0x20 || u >= 0x7f) {
            out += fmt::format("\\u{:04x}", u);
        } else {
            out.push_back(c);
        }
    }
    out.push_back('"');
}

/// A basic value as a raw JSON number (exact for integers, shortest round trip for floats), or
/// "" for NaN and infinities.
std::string json_number(const std::uint8_t* p, Basic b) {
    switch (b) {
        case Basic::i8: return fmt::format("{}", load<std::int8_t>(p));
        case Basic::u8: case Basic::boolean: case Basic::chr: return fmt::format("{}", load<std::uint8_t>(p));
        case Basic::i16: return fmt::format("{}", load<std::int16_t>(p));
        case Basic::u16: return fmt::format("{}", load<std::uint16_t>(p));
        case Basic::i32: return fmt::format("{}", load<std::int32_t>(p));
        case Basic::u32: return fmt::format("{}", load<std::uint32_t>(p));
        case Basic::i64: return fmt::format("{}", load<std::int64_t>(p));
        case Basic::u64: return fmt::format("{}", load<std::uint64_t>(p));
        case Basic::f32: {
            float v = load<float>(p);
            return std::isfinite(v) ? fmt::format("{}", v) : std::string();
        }
        case Basic::f64: {
            double v = load<double>(p);
            return std::isfinite(v) ? fmt::format("{}", v) : std::string();
        }
        case Basic::none: return {};
    }
    return {};
}

struct Sub {
    std::size_t topic = 0;  ///< index into stats.topics
    std::size_t min_size = 0, max_size = 0;
    Ref timestamp;
    Role role = Role::none;
    bool truth = false;     ///< a *_groundtruth topic
    bool trigger = false;   ///< each sample emits a nav record
    // imu
    Ref gyro[3], accel[3], gyro_dt, accel_dt;
    // gps
    Ref lat, lon, alt, alt_ell, lat_deg, lon_deg, alt_msl_m, alt_ell_m, eph, epv, sacc, hdop, vel[3], vel_valid,
        fix, sats, t_sample;
    // mag and baro
    Ref field[3], pressure, temperature, baro_alt;
    bool from_sensor = false;  ///< sensor_mag / sensor_baro (used only without the vehicle_ topic)
    // nav
    Ref q[4], glat, glon, galt, galt_ell, gvel[3], lvel[3], lpos[3], lref[3];
    bool gps_is_sensor_gps = false;
    // dump (UlogOptions::dump_topics)
    bool dumped = false;
    std::vector<DumpField> dump;
};

/// Latest state of one nav family (reference or truth).
struct NavState {
    bool have_att = false, have_pos = false, have_vel = false, vel_from_global = false, pos_from_global = false;
    double roll = 0, pitch = 0, yaw = 0;
    double lat_rad = 0, lon_rad = 0, h_m = 0;
    double vn = 0, ve = 0, vd = 0;
    std::optional<double> eph, epv;
};

std::string where_at(const ByteReader& in, std::uint64_t off) { return fmt::format("{}: byte {}", in.name(), off); }

std::string fmt_info_value(std::string_view type, const std::uint8_t* p, std::size_t n) {
    if (type.rfind("char[", 0) == 0) {
        std::string s(reinterpret_cast<const char*>(p), n);
        auto z = s.find('\0');
        if (z != std::string::npos) s.resize(z);
        return s;
    }
    Basic b = basic_of(type);
    if (b != Basic::none && size_of(b) == n) {
        double v = value_at(p, b);
        if (b == Basic::f32) return fmt::format("{}", load<float>(p));
        if (b == Basic::f64) return fmt::format("{}", v);
        if (b == Basic::u64) return fmt::format("{}", load<std::uint64_t>(p));
        if (b == Basic::i64) return fmt::format("{}", load<std::int64_t>(p));
        return fmt::format("{}", static_cast<long long>(v));
    }
    return fmt::format("<{} bytes>", n);
}

std::string level_name(std::uint8_t l) {
    static const char* const names[] = {"EMERGENCY", "ALERT", "CRITICAL", "ERROR", "WARNING", "NOTICE", "INFO", "DEBUG"};
    if (l >= '0' && l <= '7') return names[l - '0'];
    return "UNKNOWN";
}

std::string base_topic(const std::string& n) {
    const std::string_view gt = "_groundtruth";
    return core::ends_with(n, gt) ? n.substr(0, n.size() - gt.size()) : n;
}

class Decoder {
public:
    Decoder(ByteReader& in, Sink& sink, const UlogOptions& opt) : in_(in), sink_(sink), opt_(opt), index_(65536, -1) {}

    UlogStats run() {
        read_header();
        for (;;) {
            if (!boundaries_.empty() && in_.offset() >= boundaries_.front()) {
                boundaries_.erase(boundaries_.begin());
                continue;
            }
            if (!in_.ensure(3)) {
                if (in_.available() > 0) truncated(3);
                break;
            }
            const std::uint8_t* h = in_.data();
            std::size_t size = load<std::uint16_t>(h);
            std::uint8_t type = h[2];
            if (!boundaries_.empty() && in_.offset() + 3 + size > boundaries_.front()) {
                // pyulog: a message running past an appended offset is dropped; reading goes on there.
                std::uint64_t skip = boundaries_.front() - in_.offset();
                st_.skipped_bytes += skip;
                if (!in_.skip(skip)) break;
                continue;
            }
            if (!in_.ensure(3 + size)) {
                truncated(3 + size);
                break;
            }
            std::uint64_t at = in_.offset();
            if (!message(type, in_.data() + 3, size, at)) {
                // Corrupt: advance one byte and look for the sync magic.
                resync(at);
                continue;
            }
            in_.consume(3 + size);
        }
        st_.bytes = in_.offset();
        return std::move(st_);
    }

private:
    void read_header() {
        if (!in_.ensure(16) || std::memcmp(in_.data(), ulog_magic, 7) != 0)
            throw core::DataError(in_.name(), "not a ULog file (no \"ULog\" magic in the first 16 bytes)");
        st_.version = in_.data()[7];
        st_.start_us = load<std::uint64_t>(in_.data() + 8);
        st_.last_us = st_.start_us;
        in_.consume(16);
        sink_.time_base("boot");
    }

    void truncated(std::size_t need) {
        std::size_t have = in_.available();
        if (!opt_.keep_going)
            throw core::DataError(where_at(in_, in_.offset()),
                                  fmt::format("file ends inside a message ({} of {} bytes present)", have, need));
        st_.truncated_bytes = have;
        in_.consume(have);
    }

    [[noreturn]] void corrupt_error(std::uint64_t at, const std::string& what) { throw core::DataError(where_at(in_, at), what); }

    // Returns false for a corrupt message (only with keep_going; otherwise throws).
    bool corrupt(std::uint64_t at, const std::string& what) {
        if (!opt_.keep_going) corrupt_error(at, what);
        ++st_.corrupt;
        if (st_.corrupt == 1) sink_.warn(fmt::format("{}: {} (resynchronising)", where_at(in_, at), what));
        return false;
    }

    void resync(std::uint64_t at) {
        in_.consume(1);
        std::uint64_t skipped = 1;
        for (;;) {
            if (!in_.ensure(8)) {
                skipped += in_.available();
                in_.consume(in_.available());
                break;
            }
            const std::uint8_t* d = in_.data();
            std::size_t n = in_.available();
            const std::uint8_t* hit = nullptr;
            for (std::size_t i = 0; i + 8 <= n; ++i) {
                if (d[i] == sync_magic[0] && std::memcmp(d + i, sync_magic, 8) == 0) {
                    hit = d + i;
                    break;
                }
            }
            if (hit) {
                std::size_t k = static_cast<std::size_t>(hit - d) + 8;
                in_.consume(k);
                skipped += k;
                break;
            }
            in_.consume(n - 7);
            skipped += n - 7;
        }
        st_.skipped_bytes += skipped;
        (void)at;
    }

    bool message(std::uint8_t type, const std::uint8_t* p, std::size_t n, std::uint64_t at) {
        switch (type) {
            case 'D': return data(p, n, at);
            case 'F': return format(p, n, at);
            case 'A': in_data_ = true; return add_logged(p, n, at);
            case 'R':
                if (n < 2) return corrupt(at, "remove-logged message too short");
                index_[load<std::uint16_t>(p)] = -1;
                return true;
            case 'I': return info(p, n, at, false);
            case 'M': return info(p, n, at, true);
            case 'P': return param(p, n, at);
            case 'Q':
                if (n < 2) return corrupt(at, "default-parameter message too short");
                ++st_.default_params;
                return true;
            case 'L': case 'C': in_data_ = true; return logging(type, p, n, at);
            case 'O':
                if (n < 2) return corrupt(at, "dropout message too short");
                {
                    std::uint64_t ms = load<std::uint16_t>(p);
                    ++st_.dropouts;
                    st_.dropout_total_ms += ms;
                    st_.dropout_max_ms = std::max(st_.dropout_max_ms, ms);
                    sink_.warn(fmt::format("{}: logger dropout of {} ms", where_at(in_, at), ms));
                }
                return true;
            case 'S': ++st_.syncs; return true;
            case 'B': return flags(p, n, at);
            default:
                // pyulog: type 0, size 0 or size > 10000 is corruption; else a newer message type.
                if (type == 0 || n == 0 || n > 10000)
                    return corrupt(at, fmt::format("corrupt message header (type {}, {} bytes)", type, n));
                ++st_.unknown_messages;
                return true;
        }
    }

    bool flags(const std::uint8_t* p, std::size_t n, std::uint64_t at) {
        if (n < 40) return corrupt(at, fmt::format("flag-bits message of {} bytes, expected 40", n));
        std::memcpy(st_.compat_flags, p, 8);
        std::memcpy(st_.incompat_flags, p + 8, 8);
        if ((st_.incompat_flags[0] & ~1u) != 0 || std::any_of(st_.incompat_flags + 1, st_.incompat_flags + 8, [](auto b) { return b != 0; }))
            throw core::DataError(where_at(in_, at), "unknown incompatible flag bits set: the log cannot be decoded");
        for (int i = 0; i < 3; ++i) {
            std::uint64_t off = load<std::uint64_t>(p + 16 + 8 * i);
            if (off != 0) st_.appended_offsets.push_back(off);
        }
        if (st_.incompat_flags[0] & 1u) {
            boundaries_ = st_.appended_offsets;
            std::sort(boundaries_.begin(), boundaries_.end());
        }
        return true;
    }

    bool format(const std::uint8_t* p, std::size_t n, std::uint64_t at) {
        std::string_view s(reinterpret_cast<const char*>(p), n);
        auto colon = s.find(':');
        if (colon == std::string_view::npos || colon == 0) return corrupt(at, "format message without \"name:\"");
        Format f;
        std::string_view rest = s.substr(colon + 1);
        while (!rest.empty()) {
            auto semi = rest.find(';');
            std::string_view item = rest.substr(0, semi);
            rest = semi == std::string_view::npos ? std::string_view{} : rest.substr(semi + 1);
            if (item.empty()) continue;
            auto sp = item.find(' ');
            if (sp == std::string_view::npos)
                return corrupt(at, fmt::format("format field \"{}\" has no name", item));
            FormatField ff;
            std::string_view t = item.substr(0, sp);
            ff.name = std::string(item.substr(sp + 1));
            auto lb = t.find('[');
            if (lb != std::string_view::npos) {
                auto rb = t.find(']', lb);
                std::size_t cnt = 0;
                bool ok = rb != std::string_view::npos && rb > lb + 1;
                for (std::size_t i = lb + 1; ok && i < rb; ++i) {
                    if (t[i] < '0' || t[i] > '9') ok = false;
                    else cnt = cnt * 10 + static_cast<std::size_t>(t[i] - '0');
                    if (cnt > 65535) ok = false;
                }
                if (!ok) return corrupt(at, fmt::format("bad array size in format field \"{}\"", item));
                ff.count = cnt;
                t = t.substr(0, lb);
            }
            ff.type = std::string(t);
            f.fields.push_back(std::move(ff));
        }
        std::string fname(s.substr(0, colon));
        if (formats_.size() >= max_formats && formats_.find(fname) == formats_.end())
            corrupt_error(at, fmt::format("more than {} format definitions: not a log this decoder holds", max_formats));
        formats_[std::move(fname)] = std::move(f);
        return true;
    }

    void flatten(const std::string& type, const std::string& prefix, std::size_t& offset, std::vector<Flat>& out, int depth,
                 std::uint64_t at) {
        if (depth > max_nesting)
            throw core::DataError(where_at(in_, at), fmt::format("format \"{}\" nests deeper than {} levels (a cycle?)", type, max_nesting));
        auto it = formats_.find(type);
        if (it == formats_.end())
            throw core::DataError(where_at(in_, at), fmt::format("no format definition for type \"{}\"", type));
        for (const FormatField& f : it->second.fields) {
            Basic b = basic_of(f.type);
            for (std::size_t i = 0; i < f.count; ++i) {
                std::string name = prefix + f.name + (f.count > 1 ? fmt::format("[{}]", i) : std::string());
                if (b != Basic::none) {
                    out.push_back({std::move(name), b, offset});
                    offset += size_of(b);
                } else {
                    flatten(f.type, name + ".", offset, out, depth + 1, at);
                }
                if (out.size() > 1000000) throw core::DataError(where_at(in_, at), "format has more than 1000000 fields");
            }
        }
    }

    static Ref find(const std::vector<Flat>& flat, std::string_view name) {
        for (const Flat& f : flat)
            if (f.name == name) return Ref{f.type, f.offset};
        return {};
    }

    bool add_logged(const std::uint8_t* p, std::size_t n, std::uint64_t at) {
        if (n < 4) return corrupt(at, "add-logged message too short");
        int multi = p[0];
        std::uint16_t id = load<std::uint16_t>(p + 1);
        std::string name(reinterpret_cast<const char*>(p + 3), n - 3);
        std::vector<Flat> flat;
        std::size_t size = 0;
        flatten(name, "", size, flat, 0, at);
        // pyulog: padding fields at the end are not part of a sample (they may not be logged).
        std::size_t min_size = size;
        while (!flat.empty() && flat.back().name.rfind("_padding", 0) == 0) {
            min_size = flat.back().offset;
            flat.pop_back();
        }
        flat_fields_ += flat.size();
        if (subs_.size() >= max_subscriptions || flat_fields_ > max_flat_fields)
            corrupt_error(at, fmt::format("more than {} subscriptions or {} fields in all: not a log this decoder holds",
                                          max_subscriptions, max_flat_fields));
        auto sub = std::make_unique<Sub>();
        sub->min_size = min_size;
        sub->max_size = size;
        sub->timestamp = find(flat, "timestamp");
        st_.topics.push_back({name, multi, min_size, 0});
        sub->topic = st_.topics.size() - 1;
        classify(*sub, name, multi, flat);
        if (std::find(opt_.dump_topics.begin(), opt_.dump_topics.end(), name) != opt_.dump_topics.end()) {
            sub->dumped = true;
            sub->dump = dump_fields(flat);
            if (!sub->timestamp.present())
                sink_.warn(fmt::format("{} has no timestamp field: no ulog records", name));
        }
        index_[id] = static_cast<int>(subs_.size());
        subs_.push_back(std::move(sub));
        return true;
    }

    void classify(Sub& s, const std::string& name, int multi, const std::vector<Flat>& flat) {
        auto arr = [&](Ref* r, std::string_view base, int k) {
            for (int i = 0; i < k; ++i) r[i] = find(flat, fmt::format("{}[{}]", base, i));
        };
        auto all = [](const Ref* r, int k) { return std::all_of(r, r + k, [](const Ref& x) { return x.present(); }); };
        if (opt_.imu && name == "sensor_combined" && multi == 0) {
            arr(s.gyro, "gyro_rad", 3);
            if (!all(s.gyro, 3)) arr(s.gyro, "gyro_rad_s", 3);
            arr(s.accel, "accelerometer_m_s2", 3);
            s.gyro_dt = find(flat, "gyro_integral_dt");
            s.accel_dt = find(flat, "accelerometer_integral_dt");
            if (all(s.gyro, 3) && all(s.accel, 3) && s.timestamp.present()) s.role = Role::imu;
            else sink_.warn("sensor_combined has no gyro_rad/accelerometer_m_s2 fields: no imu records");
            return;
        }
        if (opt_.gps && (name == "vehicle_gps_position" || name == "sensor_gps") && multi == 0) {
            s.lat = find(flat, "lat");
            s.lon = find(flat, "lon");
            s.alt = find(flat, "alt");
            s.alt_ell = find(flat, "alt_ellipsoid");
            s.lat_deg = find(flat, "latitude_deg");
            s.lon_deg = find(flat, "longitude_deg");
            s.alt_msl_m = find(flat, "altitude_msl_m");
            s.alt_ell_m = find(flat, "altitude_ellipsoid_m");
            s.eph = find(flat, "eph");
            s.epv = find(flat, "epv");
            s.sacc = find(flat, "s_variance_m_s");
            s.hdop = find(flat, "hdop");
            s.vel[0] = find(flat, "vel_n_m_s");
            s.vel[1] = find(flat, "vel_e_m_s");
            s.vel[2] = find(flat, "vel_d_m_s");
            s.vel_valid = find(flat, "vel_ned_valid");
            s.fix = find(flat, "fix_type");
            s.sats = find(flat, "satellites_used");
            s.t_sample = find(flat, "timestamp_sample");
            bool int_layout = s.lat.present() && s.lon.present() && (s.alt.present() || s.alt_ell.present());
            bool dbl_layout = s.lat_deg.present() && s.lon_deg.present() && (s.alt_msl_m.present() || s.alt_ell_m.present());
            if ((int_layout || dbl_layout) && s.fix.present() && s.timestamp.present()) {
                s.role = Role::gps;
                s.gps_is_sensor_gps = name == "sensor_gps";
                if (!s.gps_is_sensor_gps) have_vehicle_gps_ = true;
            } else {
                sink_.warn(fmt::format("{} has no known position layout: no gps records", name));
            }
            return;
        }
        if (opt_.mag && (name == "vehicle_magnetometer" || name == "sensor_mag") && multi == 0) {
            s.from_sensor = name == "sensor_mag";
            if (s.from_sensor) {
                s.field[0] = find(flat, "x");
                s.field[1] = find(flat, "y");
                s.field[2] = find(flat, "z");
                s.temperature = find(flat, "temperature");
            } else {
                arr(s.field, "magnetometer_ga", 3);
                have_vehicle_mag_ = true;
            }
            s.t_sample = find(flat, "timestamp_sample");
            if (all(s.field, 3) && s.timestamp.present()) s.role = Role::mag;
            else sink_.warn(fmt::format("{} has no known field layout: no mag records", name));
            return;
        }
        if (opt_.baro && (name == "vehicle_air_data" || name == "sensor_baro") && multi == 0) {
            s.from_sensor = name == "sensor_baro";
            s.pressure = find(flat, s.from_sensor ? "pressure" : "baro_pressure_pa");
            s.temperature = find(flat, s.from_sensor ? "temperature" : "baro_temp_celcius");
            if (!s.from_sensor) {
                s.baro_alt = find(flat, "baro_alt_meter");
                have_vehicle_baro_ = true;
            }
            s.t_sample = find(flat, "timestamp_sample");
            if (s.pressure.present() && s.timestamp.present()) s.role = Role::baro;
            else sink_.warn(fmt::format("{} has no pressure field: no baro records", name));
            return;
        }
        if (opt_.nav_topics.empty() || multi != 0) return;
        std::string base = base_topic(name);
        s.truth = base != name;
        bool wanted = false;
        for (const std::string& t : opt_.nav_topics) {
            if (t == name) s.trigger = true;
            if (base_topic(t) != t) wanted |= s.truth;  // a truth nav needs the truth family
            else wanted |= !s.truth;
        }
        if (!wanted) return;
        if (base == "vehicle_attitude") {
            arr(s.q, "q", 4);
            if (all(s.q, 4)) s.role = Role::att;
        } else if (base == "vehicle_global_position") {
            s.glat = find(flat, "lat");
            s.glon = find(flat, "lon");
            s.galt = find(flat, "alt");
            s.galt_ell = find(flat, "alt_ellipsoid");
            s.gvel[0] = find(flat, "vel_n");
            s.gvel[1] = find(flat, "vel_e");
            s.gvel[2] = find(flat, "vel_d");
            s.eph = find(flat, "eph");
            s.epv = find(flat, "epv");
            s.t_sample = find(flat, "timestamp_sample");
            if (s.glat.present() && s.glon.present() && (s.galt.present() || s.galt_ell.present())) s.role = Role::pos;
            if (!s.galt_ell.present() && s.role == Role::pos && !opt_.geoid_undulation_m)
                sink_.warn(fmt::format("{} has no alt_ellipsoid: nav h_m is the altitude above mean sea level", name));
        } else if (base == "vehicle_local_position") {
            s.lvel[0] = find(flat, "vx");
            s.lvel[1] = find(flat, "vy");
            s.lvel[2] = find(flat, "vz");
            s.lpos[0] = find(flat, "x");
            s.lpos[1] = find(flat, "y");
            s.lpos[2] = find(flat, "z");
            s.lref[0] = find(flat, "ref_lat");
            s.lref[1] = find(flat, "ref_lon");
            s.lref[2] = find(flat, "ref_alt");
            if (all(s.lvel, 3)) s.role = Role::lpos;
        }
        if (s.trigger && s.role == Role::none) sink_.warn(fmt::format("{}: fields not recognised, no nav records", name));
        if (s.t_sample.type == Basic::none) s.t_sample = find(flat, "timestamp_sample");
    }

    bool data(const std::uint8_t* p, std::size_t n, std::uint64_t at) {
        in_data_ = true;
        if (n < 2) return corrupt(at, "data message too short");
        int idx = index_[load<std::uint16_t>(p)];
        if (idx < 0) return corrupt(at, fmt::format("data for message id {}, which has no subscription", load<std::uint16_t>(p)));
        Sub& s = *subs_[static_cast<std::size_t>(idx)];
        const std::uint8_t* d = p + 2;
        std::size_t len = n - 2;
        if (len < s.min_size || len > s.max_size)
            return corrupt(at, fmt::format("{} sample of {} bytes, format gives {}", st_.topics[s.topic].name, len, s.min_size));
        ++st_.topics[s.topic].samples;
        std::uint64_t ts = 0;
        if (s.timestamp.present()) {
            ts = s.timestamp.get_u64(d);
            if (ts > st_.last_us) st_.last_us = ts;
        }
        switch (s.role) {
            case Role::none: break;
            case Role::imu: imu(s, d, ts); break;
            case Role::gps: gps(s, d, ts); break;
            case Role::att: case Role::pos: case Role::lpos: nav(s, d, ts); break;
            case Role::mag: mag(s, d, ts); break;
            case Role::baro: baro(s, d, ts); break;
        }
        if (s.dumped) dump(s, d, ts);
        return true;
    }

    void dump(const Sub& s, const std::uint8_t* d, std::uint64_t ts) {
        if (!s.timestamp.present()) return;
        if (ts == 0) {
            ++st_.no_time;
            return;
        }
        const UlogTopic& topic = st_.topics[s.topic];
        rec::Other r;
        r.type = "ulog";
        r.fields.reserve(s.dump.size() + 3);
        const double t_s = us_to_s(ts);
        r.fields.emplace_back("t_s", fmt::format("{}", t_s));
        std::string name;
        append_json_string(name, topic.name);
        r.fields.emplace_back("topic", std::move(name));
        r.fields.emplace_back("multi_id", fmt::format("{}", topic.multi_id));
        for (const DumpField& f : s.dump) {
            std::string v;
            if (f.chars > 0) {
                std::string_view text(reinterpret_cast<const char*>(d + f.offset), f.chars);
                auto z = text.find('\0');
                if (z != std::string_view::npos) text = text.substr(0, z);
                append_json_string(v, text);
            } else {
                v = json_number(d + f.offset, f.type);
                if (v.empty()) continue;  // NaN or infinite: unknown, left out
            }
            r.fields.emplace_back(f.name, std::move(v));
        }
        ++st_.dumped;
        sink_.other(t_s, r);
    }

    /// The time of validity of a sample: `timestamp_sample` when it is plausible (set, and not
    /// after the publication `timestamp`; the v1.15 SITL log sets it to a UTC time), else `timestamp`.
    static std::uint64_t sample_time(const Sub& s, const std::uint8_t* d, std::uint64_t ts) {
        if (!s.t_sample.present()) return ts;
        const std::uint64_t t = s.t_sample.get_u64(d);
        return t > 0 && t <= ts ? t : ts;
    }

    static double us_to_s(std::uint64_t us) { return static_cast<double>(us) * 1e-6; }

    static double dt_s(const Ref& r, const std::uint8_t* d) {
        if (!r.present()) return 0.0;
        // Older logs: float seconds; newer (PX4 >= 1.10): uint32 microseconds.
        double v = r.get(d);
        return (r.type == Basic::f32 || r.type == Basic::f64) ? v : v * 1e-6;
    }

    void imu(Sub& s, const std::uint8_t* d, std::uint64_t ts) {
        if (ts == 0) {
            ++st_.no_time;
            return;
        }
        rec::Imu m;
        m.t_s = us_to_s(ts);
        double dt = dt_s(s.gyro_dt, d);
        if (!(dt > 0.0) && last_imu_us_ != 0 && ts > last_imu_us_) dt = us_to_s(ts - last_imu_us_);
        last_imu_us_ = ts;
        m.dt_s = dt;
        m.wx_radps = s.gyro[0].get(d);
        m.wy_radps = s.gyro[1].get(d);
        m.wz_radps = s.gyro[2].get(d);
        m.fx_mps2 = s.accel[0].get(d);
        m.fy_mps2 = s.accel[1].get(d);
        m.fz_mps2 = s.accel[2].get(d);
        if (!(dt > 0.0)) {
            ++st_.no_time;
            return;
        }
        if (!std::isfinite(m.dt_s) || !std::isfinite(m.wx_radps) || !std::isfinite(m.wy_radps) || !std::isfinite(m.wz_radps) ||
            !std::isfinite(m.fx_mps2) || !std::isfinite(m.fy_mps2) || !std::isfinite(m.fz_mps2)) {
            ++st_.not_finite;
            return;
        }
        ++st_.imu;
        sink_.imu(m);
    }

    static bool all_present(const Ref (&r)[3]) { return r[0].present() && r[1].present() && r[2].present(); }

    static std::optional<double> finite(double v) {
        if (std::isfinite(v)) return v;
        return std::nullopt;
    }

    void gps(Sub& s, const std::uint8_t* d, std::uint64_t ts) {
        // vehicle_gps_position is the blended/selected receiver; sensor_gps only when it is not logged.
        if (s.gps_is_sensor_gps && have_vehicle_gps_) return;
        const std::uint64_t t = sample_time(s, d, ts);
        if (t == 0) {
            ++st_.no_time;
            return;
        }
        int fix = s.fix.get_int(d, -1);
        if (fix < 2) {
            ++st_.gps_no_fix;
            return;
        }
        rec::Gps g;
        g.t_s = us_to_s(t);
        double msl = 0.0, ell = 0.0;
        bool have_msl = false, have_ell = false;
        if (s.lat_deg.present()) {
            g.lat_rad = core::deg2rad(s.lat_deg.get(d));
            g.lon_rad = core::deg2rad(s.lon_deg.get(d));
            if (s.alt_msl_m.present()) { msl = s.alt_msl_m.get(d); have_msl = true; }
            if (s.alt_ell_m.present()) { ell = s.alt_ell_m.get(d); have_ell = true; }
        } else {
            g.lat_rad = core::deg2rad(s.lat.get(d) * 1e-7);
            g.lon_rad = core::deg2rad(s.lon.get(d) * 1e-7);
            if (s.alt.present()) { msl = s.alt.get(d) * 1e-3; have_msl = true; }
            if (s.alt_ell.present()) { ell = s.alt_ell.get(d) * 1e-3; have_ell = true; }
        }
        // Some drivers leave alt_ellipsoid at 0: then the height is the altitude above MSL.
        if (have_ell && ell == 0.0 && have_msl && msl != 0.0) have_ell = false;
        if (have_ell) {
            g.h_m = ell;
        } else if (opt_.geoid_undulation_m) {
            // Ellipsoidal height = orthometric (MSL) height + geoid height: h = H + N.
            g.h_m = msl + *opt_.geoid_undulation_m;
        } else {
            g.h_m = msl;
            ++st_.gps_h_msl;
            if (!warned_msl_) {
                warned_msl_ = true;
                sink_.warn("GPS samples without an ellipsoidal height: gps h_m is the altitude above mean sea level "
                           "(give --geoid-undulation-m)");
            }
        }
        if (have_msl) g.alt_msl_m = finite(msl);
        if (!std::isfinite(g.lat_rad) || !std::isfinite(g.lon_rad) || !std::isfinite(g.h_m)) {
            ++st_.not_finite;
            return;
        }
        if (!s.vel_valid.present() || s.vel_valid.get(d) != 0.0) {
            if (s.vel[0].present()) g.vn_mps = finite(s.vel[0].get(d));
            if (s.vel[1].present()) g.ve_mps = finite(s.vel[1].get(d));
            if (s.vel[2].present()) g.vd_mps = finite(s.vel[2].get(d));
        }
        // EKF2 uses eph as the std of each horizontal axis, epv vertical, s_variance_m_s per axis.
        auto non_neg = [](const Ref& r, const std::uint8_t* p) -> std::optional<double> {
            if (!r.present()) return std::nullopt;
            double v = r.get(p);
            if (std::isfinite(v) && v >= 0.0) return v;
            return std::nullopt;
        };
        g.pos_n_std_m = g.pos_e_std_m = non_neg(s.eph, d);
        g.pos_d_std_m = non_neg(s.epv, d);
        g.vel_std_mps = non_neg(s.sacc, d);
        g.hdop = non_neg(s.hdop, d);
        static const char* const fixes[] = {"none", "none", "2d", "3d", "dgps", "rtk_float", "rtk_fixed"};
        if (fix <= 6) g.fix = fixes[fix];
        if (s.sats.present() && s.sats.get_int(d, -1) >= 0) g.sats = s.sats.get_int(d, -1);
        ++st_.gps;
        sink_.gps(g);
    }

    void mag(Sub& s, const std::uint8_t* d, std::uint64_t ts) {
        if (s.from_sensor && have_vehicle_mag_) return;
        const std::uint64_t t = sample_time(s, d, ts);
        if (t == 0) {
            ++st_.no_time;
            return;
        }
        rec::Mag m;
        m.t_s = us_to_s(t);
        m.mx_t = rec::gauss_to_t(s.field[0].get(d));
        m.my_t = rec::gauss_to_t(s.field[1].get(d));
        m.mz_t = rec::gauss_to_t(s.field[2].get(d));
        if (!std::isfinite(m.mx_t + m.my_t + m.mz_t)) {
            ++st_.not_finite;
            return;
        }
        if (s.temperature.present()) m.temp_degc = finite(s.temperature.get(d));
        if (s.from_sensor && !warned_sensor_mag_) {
            warned_sensor_mag_ = true;
            sink_.warn("no vehicle_magnetometer in the log: mag records are sensor_mag, without the calibration "
                       "offsets and the board rotation");
        }
        ++st_.mag;
        sink_.mag(m);
    }

    void baro(Sub& s, const std::uint8_t* d, std::uint64_t ts) {
        if (s.from_sensor && have_vehicle_baro_) return;
        const std::uint64_t t = sample_time(s, d, ts);
        if (t == 0) {
            ++st_.no_time;
            return;
        }
        rec::Baro b;
        b.t_s = us_to_s(t);
        b.pressure_pa = s.pressure.get(d);
        // sensor_baro gave millibar before PX4 1.13 and pascals since: no air pressure is both
        // below 2000 Pa and above 2000 hPa.
        constexpr double pa_per_mbar = 100.0;
        if (s.from_sensor && b.pressure_pa < 2000.0) b.pressure_pa *= pa_per_mbar;
        if (!(std::isfinite(b.pressure_pa) && b.pressure_pa > 0)) {
            ++st_.not_finite;
            return;
        }
        if (s.temperature.present()) b.temp_degc = finite(s.temperature.get(d));
        if (s.baro_alt.present()) {
            b.alt_m = finite(s.baro_alt.get(d));
            if (b.alt_m) b.alt_ref = "amsl";
        }
        ++st_.baro;
        sink_.baro(b);
    }

    void nav(Sub& s, const std::uint8_t* d, std::uint64_t ts) {
        NavState& n = s.truth ? truth_ : ref_;
        if (s.role == Role::att) {
            Eigen::Quaterniond q(s.q[0].get(d), s.q[1].get(d), s.q[2].get(d), s.q[3].get(d));
            if (std::isfinite(q.norm()) && q.norm() > 0.5) {
                math::Euler e = math::quat_to_euler(q);
                n.roll = e.roll_rad;
                n.pitch = e.pitch_rad;
                n.yaw = e.yaw_rad;
                n.have_att = true;
            }
        } else if (s.role == Role::pos) {
            double lat = s.glat.get(d), lon = s.glon.get(d);
            // An alt_ellipsoid left at 0 (SITL's ground truth) is no height: the MSL altitude then, as for gps.
            const bool ell = s.galt_ell.present() && !(s.galt_ell.get(d) == 0.0 && s.galt.present() && s.galt.get(d) != 0.0);
            double h = ell ? s.galt_ell.get(d) : s.galt.get(d) + opt_.geoid_undulation_m.value_or(0.0);
            if (std::isfinite(lat) && std::isfinite(lon) && std::isfinite(h)) {
                n.lat_rad = core::deg2rad(lat);
                n.lon_rad = core::deg2rad(lon);
                n.h_m = h;
                n.have_pos = n.pos_from_global = true;
            }
            if (s.eph.present()) n.eph = finite(s.eph.get(d));
            if (s.epv.present()) n.epv = finite(s.epv.get(d));
            if (s.gvel[0].present() && s.gvel[1].present() && s.gvel[2].present()) {
                double vn = s.gvel[0].get(d), ve = s.gvel[1].get(d), vd = s.gvel[2].get(d);
                if (std::isfinite(vn) && std::isfinite(ve) && std::isfinite(vd)) {
                    n.vn = vn; n.ve = ve; n.vd = vd;
                    n.have_vel = n.vel_from_global = true;
                }
            }
        } else if (s.role == Role::lpos && !n.pos_from_global && all_present(s.lpos) && all_present(s.lref)) {
            // No global position topic (yet): the local position from its reference, as
            // DataFlash's NKF1 from ORGN (Groves (2013) eq. 2.119); ref_alt is above MSL.
            const double lat0 = core::deg2rad(s.lref[0].get(d)), lon0 = core::deg2rad(s.lref[1].get(d));
            const double h0 = s.lref[2].get(d) + opt_.geoid_undulation_m.value_or(0.0);
            const double x = s.lpos[0].get(d), y = s.lpos[1].get(d), z = s.lpos[2].get(d);
            if (std::isfinite(lat0 + lon0 + h0 + x + y + z)) {
                n.lat_rad = lat0 + x / (geo::meridian_radius_m(lat0) + h0);
                n.lon_rad = lon0 + y / ((geo::transverse_radius_m(lat0) + h0) * std::cos(lat0));
                n.h_m = h0 - z;
                n.have_pos = true;
            }
        }
        if (s.role == Role::lpos && !n.vel_from_global) {
            double vn = s.lvel[0].get(d), ve = s.lvel[1].get(d), vd = s.lvel[2].get(d);
            if (std::isfinite(vn) && std::isfinite(ve) && std::isfinite(vd)) {
                n.vn = vn; n.ve = ve; n.vd = vd;
                n.have_vel = true;
            }
        }
        if (!s.trigger) return;
        const std::uint64_t t = sample_time(s, d, ts);
        if (t == 0) {
            ++st_.no_time;
            return;
        }
        if (!(n.have_att && n.have_pos && n.have_vel)) return;
        rec::Nav r;
        r.t_s = us_to_s(t);
        r.lat_rad = n.lat_rad;
        r.lon_rad = n.lon_rad;
        r.h_m = n.h_m;
        r.vn_mps = n.vn;
        r.ve_mps = n.ve;
        r.vd_mps = n.vd;
        r.roll_rad = n.roll;
        r.pitch_rad = n.pitch;
        r.yaw_rad = n.yaw;
        if (n.eph && *n.eph >= 0) r.pos_n_std_m = r.pos_e_std_m = n.eph;
        if (n.epv && *n.epv >= 0) r.pos_d_std_m = n.epv;
        r.source = s.truth ? "truth" : "reference";
        ++st_.nav;
        sink_.nav(r);
    }

    bool info(const std::uint8_t* p, std::size_t n, std::uint64_t at, bool multiple) {
        std::size_t o = multiple ? 1 : 0;
        if (n < o + 1) return corrupt(at, "info message too short");
        std::size_t klen = p[o];
        if (n < o + 1 + klen) return corrupt(at, "info key runs past the message");
        std::string_view tk(reinterpret_cast<const char*>(p + o + 1), klen);
        auto sp = tk.find(' ');
        if (sp == std::string_view::npos) return corrupt(at, fmt::format("info key \"{}\" has no type", tk));
        std::string key(tk.substr(sp + 1));
        const std::uint8_t* v = p + o + 1 + klen;
        std::size_t vn = n - o - 1 - klen;
        if (multiple) {
            auto it = multi_index_.find(key);
            if (it != multi_index_.end()) {
                if (p[0] == 0) ++st_.info_multiple[it->second].second;
                return true;
            }
            if (!keep_info(key.size(), at)) return true;
            multi_index_.emplace(key, st_.info_multiple.size());
            st_.info_multiple.emplace_back(key, 1);
            return true;
        }
        std::string value = fmt_info_value(tk.substr(0, sp), v, vn);
        auto it = info_index_.find(key);
        if (it != info_index_.end()) {
            std::string& old = st_.info[it->second].second;
            if (value.size() > old.size() && !keep_info(value.size() - old.size(), at, false)) return true;
            old = std::move(value);
            return true;
        }
        if (!keep_info(key.size() + value.size(), at)) return true;
        info_index_.emplace(key, st_.info.size());
        st_.info.emplace_back(std::move(key), std::move(value));
        return true;
    }

    /// Whether `bytes` more of info may be held (keys and values, 'I' and 'M'); else the message
    /// is counted as dropped, with one warning.
    bool keep_info(std::size_t bytes, std::uint64_t at, bool new_key = true) {
        if ((!new_key || info_index_.size() + multi_index_.size() < max_info_keys) && info_bytes_ + bytes <= max_info_bytes) {
            info_bytes_ += bytes;
            return true;
        }
        if (st_.info_dropped++ == 0)
            sink_.warn(fmt::format("{}: more than {} info keys or {} MiB of info: further info messages skipped (counted)",
                                   where_at(in_, at), max_info_keys, max_info_bytes >> 20));
        return false;
    }

    bool param(const std::uint8_t* p, std::size_t n, std::uint64_t at) {
        if (n < 1 || n < 1u + p[0]) return corrupt(at, "parameter message too short");
        std::string_view tk(reinterpret_cast<const char*>(p + 1), p[0]);
        auto sp = tk.find(' ');
        if (sp == std::string_view::npos) return corrupt(at, fmt::format("parameter key \"{}\" has no type", tk));
        Basic b = basic_of(tk.substr(0, sp));
        std::size_t vn = n - 1 - p[0];
        if (b == Basic::none || size_of(b) != vn) return corrupt(at, fmt::format("parameter \"{}\" has a bad value", tk));
        if (in_data_) {
            ++st_.params_changed;
            return true;
        }
        double v = value_at(p + 1 + p[0], b);
        std::string key(tk.substr(sp + 1));
        auto it = param_index_.find(key);
        if (it != param_index_.end()) {
            st_.params[it->second].second = v;
            return true;
        }
        if (st_.params.size() >= max_params) {
            if (st_.params_dropped++ == 0)
                sink_.warn(fmt::format("{}: more than {} parameters: further parameters skipped (counted)", where_at(in_, at),
                                       max_params));
            return true;
        }
        param_index_.emplace(key, st_.params.size());
        st_.params.emplace_back(std::move(key), v);
        return true;
    }

    bool logging(std::uint8_t type, const std::uint8_t* p, std::size_t n, std::uint64_t at) {
        std::size_t hdr = type == 'L' ? 9 : 11;
        if (n < hdr) return corrupt(at, "logging message too short");
        std::uint64_t t = load<std::uint64_t>(p + hdr - 8);
        std::string text(reinterpret_cast<const char*>(p + hdr), n - hdr);
        auto z = text.find('\0');
        if (z != std::string::npos) text.resize(z);
        ++st_.log_messages;
        sink_.log_text(us_to_s(t), level_name(p[0]), text);
        return true;
    }

    ByteReader& in_;
    Sink& sink_;
    const UlogOptions& opt_;
    UlogStats st_;
    std::map<std::string, Format, std::less<>> formats_;
    std::vector<std::unique_ptr<Sub>> subs_;
    std::vector<int> index_;
    std::vector<std::uint64_t> boundaries_;
    std::unordered_map<std::string, std::size_t> info_index_, multi_index_, param_index_;  // key -> index in st_
    std::size_t info_bytes_ = 0;   // info keys and values held [bytes]
    std::size_t flat_fields_ = 0;  // flattened fields of all subscriptions
    bool in_data_ = false;
    bool have_vehicle_gps_ = false;
    bool have_vehicle_mag_ = false, have_vehicle_baro_ = false, warned_sensor_mag_ = false;
    bool warned_msl_ = false;
    std::uint64_t last_imu_us_ = 0;
    NavState ref_, truth_;
};

}  // namespace

std::string UlogStats::info_value(const std::string& key) const {
    for (const auto& [k, v] : info)
        if (k == key) return v;
    return {};
}

const UlogTopic* UlogStats::topic(const std::string& name, int multi_id) const {
    for (const UlogTopic& t : topics)
        if (t.name == name && t.multi_id == multi_id) return &t;
    return nullptr;
}

bool ulog_nav_topic_known(const std::string& topic) {
    return topic == "vehicle_attitude" || topic == "vehicle_global_position" || topic == "vehicle_attitude_groundtruth" ||
           topic == "vehicle_global_position_groundtruth";
}

UlogStats decode_ulog(ByteReader& in, Sink& sink, const UlogOptions& options) {
    return Decoder(in, sink, options).run();
}

}  // namespace ohby::capture
