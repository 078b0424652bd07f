// RTKLIB .pos solution decoder (RTKLIB 2.4.3 manual, appendix B.4 "solution file format").
#include "ohby/capture/rtklib.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "ohby/capture/text.hpp"
#include "ohby/core/error.hpp"
#include "ohby/core/units.hpp"

namespace ohby::capture {

namespace {

std::vector<std::string_view> tokens(std::string_view s) {
    std::vector<std::string_view> t;
    std::size_t i = 0;
    while (i < s.size()) {
        while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i;
        std::size_t b = i;
        while (i < s.size() && s[i] != ' ' && s[i] != '\t') ++i;
        if (i > b) t.push_back(s.substr(b, i - b));
    }
    return t;
}

struct Columns {
    int lat = -1, lon = -1, h = -1, q = -1, ns = -1, sdn = -1, sde = -1, sdu = -1, vn = -1, ve = -1, vu = -1, sdvn = -1,
        sdve = -1, sdvu = -1;
    bool known = false;
};

}  // namespace

RtklibStats decode_rtklib(ByteReader& in, Sink& sink, bool keep_going) {
    RtklibStats st;
    Columns c;
    std::string_view line;
    while (in.next_line(line)) {
        std::string where = fmt::format("{}:{}", in.name(), in.line_no());
        if (line.empty()) continue;
        if (line[0] == '%') {
            auto t = tokens(line.substr(1));
            if (t.size() >= 3 && (t[0] == "GPST" || t[0] == "UTC")) {
                st.utc = t[0] == "UTC";
                if (t[1].rfind("x-ecef", 0) == 0)
                    throw core::DataError(where, "RTKLIB solution in ECEF coordinates: only latitude(deg) files are read");
                if (t[1] != "latitude(deg)")
                    throw core::DataError(where, fmt::format("RTKLIB column \"{}\": only latitude(deg) files are read", t[1]));
                for (std::size_t i = 1; i < t.size(); ++i) {
                    int k = static_cast<int>(i) + 1;  // data column index: the time takes two tokens
                    std::string_view n = t[i];
                    if (n == "latitude(deg)") c.lat = k;
                    else if (n == "longitude(deg)") c.lon = k;
                    else if (n == "height(m)") c.h = k;
                    else if (n == "Q") c.q = k;
                    else if (n == "ns") c.ns = k;
                    else if (n == "sdn(m)") c.sdn = k;
                    else if (n == "sde(m)") c.sde = k;
                    else if (n == "sdu(m)") c.sdu = k;
                    else if (n == "vn(m/s)") c.vn = k;
                    else if (n == "ve(m/s)") c.ve = k;
                    else if (n == "vu(m/s)") c.vu = k;
                    else if (n == "sdvn") c.sdvn = k;
                    else if (n == "sdve") c.sdve = k;
                    else if (n == "sdvu") c.sdvu = k;
                }
                if (c.lat < 0 || c.lon < 0 || c.h < 0) throw core::DataError(where, "RTKLIB header without latitude, longitude and height");
                c.known = true;
                sink.time_base(st.utc ? "unix" : "gps_sow");
            }
            continue;
        }
        if (!c.known) throw core::DataError(where, "not an RTKLIB solution file (no \"%  GPST latitude(deg) ...\" header line)");
        ++st.epochs;
        auto t = tokens(line);
        auto fail = [&](const std::string& what) {
            if (!keep_going) throw core::DataError(where, what);
            ++st.skipped;
            sink.warn(fmt::format("{}: {} (skipped)", where, what));
        };
        int need = std::max({c.lat, c.lon, c.h, c.q, c.ns, c.sdn, c.sde, c.sdu, c.vn, c.ve, c.vu, c.sdvn, c.sdve, c.sdvu});
        if (static_cast<int>(t.size()) < need + 1) {
            fail(fmt::format("{} columns, the header names {}", t.size(), need + 1));
            continue;
        }
        auto num = [&](int k) -> std::optional<double> { return k < 0 ? std::nullopt : parse_double(t[static_cast<std::size_t>(k)]); };
        // Time: "yyyy/mm/dd hh:mm:ss.sss" or "week seconds".
        std::optional<double> t1970, t_tod;
        if (t[0].find('/') != std::string_view::npos) {
            auto d = t[0];
            auto tm = t[1];
            if (d.size() == 10 && tm.size() >= 8 && tm[2] == ':' && tm[5] == ':') {
                auto y = parse_uint(d.substr(0, 4)), mo = parse_uint(d.substr(5, 2)), dd = parse_uint(d.substr(8, 2));
                auto hh = parse_uint(tm.substr(0, 2)), mi = parse_uint(tm.substr(3, 2));
                auto ss = parse_double(tm.substr(6));
                if (y && mo && dd && hh && mi && ss && *mo >= 1 && *mo <= 12 && *dd >= 1 && *dd <= 31) {
                    t_tod = static_cast<double>(*hh * 3600 + *mi * 60) + *ss;
                    t1970 = static_cast<double>(days_from_civil(static_cast<long>(*y), static_cast<unsigned>(*mo), static_cast<unsigned>(*dd))) * 86400.0 +
                            static_cast<double>(*hh * 3600 + *mi * 60) + *ss;
                }
            }
        } else {
            auto w = parse_uint(t[0]);
            auto sow = parse_double(t[1]);
            if (w && sow) {
                t1970 = gps_epoch_1970_s + static_cast<double>(*w) * s_per_week + *sow;
                t_tod = std::fmod(*sow, 86400.0);
            }
        }
        auto lat = num(c.lat), lon = num(c.lon), h = num(c.h);
        if (!t1970) {
            fail(fmt::format("cannot read the time \"{} {}\"", t[0], t[1]));
            continue;
        }
        if (!lat || !lon || !h || std::abs(*lat) > 90 || std::abs(*lon) > 360) {
            fail("cannot read latitude, longitude and height");
            continue;
        }
        // Q (1 fix ... 6 single) and ns are small integers; anything else is a damaged line, not a
        // value to cast (a float beyond int's range is undefined behaviour; found by fuzz_rtklib).
        const auto q = num(c.q), ns = num(c.ns);
        if (q && !(*q >= 0 && *q <= 6 && *q == std::floor(*q))) {
            fail(fmt::format("quality flag Q \"{}\" is not 0 ... 6", t[static_cast<std::size_t>(c.q)]));
            continue;
        }
        if (ns && !(*ns >= 0 && *ns <= 1000 && *ns == std::floor(*ns))) {
            fail(fmt::format("satellite count ns \"{}\" is not a count", t[static_cast<std::size_t>(c.ns)]));
            continue;
        }
        rec::Gps g;
        // Seconds of week from whole days and the time of day, so no precision is lost to 1970.
        double day_s = std::fmod(*t1970, 86400.0);
        double days = std::floor(*t1970 / 86400.0) - gps_epoch_1970_s / 86400.0;
        g.t_s = st.utc ? *t1970 : std::fmod(days, 7.0) * 86400.0 + (t_tod ? *t_tod : day_s);
        g.lat_rad = core::deg2rad(*lat);
        g.lon_rad = core::deg2rad(*lon);
        g.h_m = *h;
        if (q) {
            const int qi = static_cast<int>(*q);
            static const char* const kinds[] = {"none", "rtk_fixed", "rtk_float", "dgps", "dgps", "3d", "3d"};
            if (qi >= 1 && qi <= 6) g.fix = kinds[qi];
            if (qi == 1) ++st.fixed;
            if (qi == 2) ++st.float_;
        }
        if (ns) g.sats = static_cast<std::int64_t>(*ns);
        auto nonneg = [](std::optional<double> v) { return v && *v >= 0 ? v : std::nullopt; };
        g.pos_n_std_m = nonneg(num(c.sdn));
        g.pos_e_std_m = nonneg(num(c.sde));
        g.pos_d_std_m = nonneg(num(c.sdu));
        auto vn = num(c.vn), ve = num(c.ve), vu = num(c.vu);
        if (vn && ve && vu) {
            g.vn_mps = vn;
            g.ve_mps = ve;
            g.vd_mps = -*vu;
            // One std per axis: the largest of the three (conservative).
            auto a = nonneg(num(c.sdvn)), b = nonneg(num(c.sdve)), u = nonneg(num(c.sdvu));
            if (a && b && u) g.vel_std_mps = std::max({*a, *b, *u});
        }
        ++st.gps;
        sink.gps(g);
    }
    return st;
}

}  // namespace ohby::capture
