// Strict JSON-grammar number parsing and shortest round-trip formatting with exact scaling.
#include "ohby/rec/number.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <iterator>

#include <fmt/compile.h>
#include <fmt/format.h>

namespace ohby::rec {

namespace {
inline bool digit(char c) { return c >= '0' && c <= '9'; }

const long double pow10_ld[28] = {1e0L,  1e1L,  1e2L,  1e3L,  1e4L,  1e5L,  1e6L,  1e7L,  1e8L,  1e9L,
                                  1e10L, 1e11L, 1e12L, 1e13L, 1e14L, 1e15L, 1e16L, 1e17L, 1e18L, 1e19L,
                                  1e20L, 1e21L, 1e22L, 1e23L, 1e24L, 1e25L, 1e26L, 1e27L};

/// SI and wire doubles of the decimal (-1)^neg * m * 10^-shift, exactly as strtold's correctly
/// rounded long double w of its text gives them: si = double(w * k), wire = double(w). Returns
/// false when that cannot be decided cheaply; the caller then reads the text with strtold.
///  - |shift| <= 27: m and 10^|shift| are exact in long double (64-bit mantissa, 5^27 < 2^63),
///    so one division or multiplication rounds once and gives w itself.
///  - 27 < |shift| <= 54: two such steps, a = RN(RN(m / 10^27) / 10^(shift-27)), are within 3
///    ulps of w (each step adds at most half an ulp relative, plus w's own rounding). Rounding is
///    monotonic, so when values 8 or more ulps either side of a give the same doubles, so does w.
///    This avoids strtold for the tiny angles and rates of static IMU streams (1e-21 deg).
bool decimal_si(std::uint64_t m, int shift, bool neg, long double k, double& si, double& wire) {
    if (m == 0) {
        si = neg ? -0.0 : 0.0;
        wire = si;
        return true;
    }
    const long double mm = static_cast<long double>(m);
    long double a;
    if (shift >= -27 && shift <= 27) {
        a = shift >= 0 ? mm / pow10_ld[shift] : mm * pow10_ld[-shift];
        if (neg) a = -a;
        si = static_cast<double>(a * k);
        wire = static_cast<double>(a);
        return true;
    }
    if (shift > 54 || shift < -54) return false;
    a = shift > 0 ? (mm / pow10_ld[27]) / pow10_ld[shift - 27]
                  : (mm * pow10_ld[27]) * pow10_ld[-shift - 27];
    // 2^-60 relative is at least 8 ulps (an ulp is 2^-64 to 2^-63 of the value); the products
    // round by half an ulp, so [lo, hi] holds w with room to spare. (1 -+ 2^-60 are exact.)
    const long double lo = a * (1.0L - 0x1p-60L), hi = a * (1.0L + 0x1p-60L);
    if (static_cast<double>(lo * k) != static_cast<double>(hi * k)) return false;
    if (static_cast<double>(lo) != static_cast<double>(hi)) return false;
    si = static_cast<double>(neg ? -(a * k) : a * k);
    wire = static_cast<double>(neg ? -a : a);
    return std::isfinite(si) && std::isfinite(wire);
}

/// The decimal digits of a JSON number already checked by is_json_number, as
/// (-1)^neg * m * 10^-shift; false when it has more than 19 significant digits or an absurd
/// exponent (then strtold decides).
bool scan_decimal(std::string_view s, std::uint64_t& m, int& shift, bool& neg) noexcept {
    std::size_t i = 0, n = s.size();
    neg = false;
    if (i < n && s[i] == '-') {
        neg = true;
        ++i;
    }
    m = 0;
    int digits = 0, exp10 = 0;
    bool lead = true;
    for (; i < n && digit(s[i]); ++i) {
        if (lead && s[i] == '0') continue;
        lead = false;
        if (++digits > 19) return false;
        m = m * 10 + static_cast<std::uint64_t>(s[i] - '0');
    }
    if (i < n && s[i] == '.') {
        for (++i; i < n && digit(s[i]); ++i) {
            if (lead && s[i] == '0') {
                --exp10;
                continue;
            }
            lead = false;
            if (++digits > 19) return false;
            m = m * 10 + static_cast<std::uint64_t>(s[i] - '0');
            --exp10;
        }
    }
    if (i < n && (s[i] == 'e' || s[i] == 'E')) {
        ++i;
        bool eneg = false;
        if (i < n && (s[i] == '+' || s[i] == '-')) eneg = s[i++] == '-';
        int e = 0;
        for (; i < n && digit(s[i]); ++i) {
            if (e > 100000) return false;
            e = e * 10 + (s[i] - '0');
        }
        exp10 += eneg ? -e : e;
    }
    shift = -exp10;
    return true;
}

/// Reads the text with strtold (through from_chars): si = double(w * k), wire = double(w).
bool slow_si(const char* text, std::size_t len, long double k, double& si, double& wire) {
    long double w = 0;
    auto r = std::from_chars(text, text + len, w);
    if (r.ec != std::errc{} || r.ptr != text + len) return false;
    si = static_cast<double>(w * k);
    wire = static_cast<double>(w);
    return true;
}

/// 10^e as long double: exact for 0..27, the correctly rounded 1/10^-e for -27..-1, powl beyond.
/// Tabulated once for |e| <= 400 (every exponent a double divided by a wire scale needs, with
/// 19 digits of shift to spare): powl took 40% of a nav encoder's time on static-IMU streams,
/// whose tiny velocities and angles have exponents past 27.
long double pow10_of(int e) {
    constexpr int kMax = 400;
    struct Table {
        long double v[2 * kMax + 1];
        Table() {
            for (int i = -kMax; i <= kMax; ++i) {
                if (i >= 0 && i <= 27) {
                    v[i + kMax] = pow10_ld[i];
                } else if (i < 0 && i >= -27) {
                    v[i + kMax] = 1.0L / pow10_ld[-i];
                } else {
                    v[i + kMax] = std::pow(10.0L, static_cast<long double>(i));
                }
            }
        }
    };
    static const Table table;
    if (e >= -kMax && e <= kMax) return table.v[e + kMax];
    return std::pow(10.0L, static_cast<long double>(e));
}

/// A decimal m * 10^-shift, with sign.
struct Decimal {
    std::uint64_t m = 0;
    int shift = 0;
    bool neg = false;
};

/// llround of a non-negative long double below 2^64, by lrint in the default round-to-nearest
/// mode (no change of the x87 control word, unlike a truncating cast) with ties moved away from
/// zero; x - rint(x) is exact.
inline std::uint64_t round_half_away(long double x) {
    // From 2^63 on (19-digit mantissas from 9.22e18) a long double is an integer, and llround,
    // which returns a signed value, would overflow.
    if (x >= 0x1p63L) return static_cast<std::uint64_t>(x);
    long long r = std::llrint(x);
    if (x - static_cast<long double>(r) == 0.5L) ++r;
    return static_cast<std::uint64_t>(r);
}

/// Rounds w to `prec` (1..19) significant digits.
Decimal nearest_decimal(long double w, int prec) {
    prec = std::clamp(prec, 1, 19);
    Decimal d;
    if (w == 0) return d;
    if (w < 0) {
        d.neg = true;
        w = -w;
    }
    // Decimal exponent estimated from the binary one (log10(2) = 0.30103); the loop corrects it.
    int e2 = 0;
    std::frexp(static_cast<double>(w), &e2);
    int e = static_cast<int>(std::floor((e2 - 1) * 0.30102999566398120));
    // Integer bounds, not casts of the long double table: each x87 truncation reloads the FPU
    // control word, which cost a quarter of a nav record's encoding.
    static constexpr std::uint64_t p10[20] = {1ULL,
                                              10ULL,
                                              100ULL,
                                              1000ULL,
                                              10000ULL,
                                              100000ULL,
                                              1000000ULL,
                                              10000000ULL,
                                              100000000ULL,
                                              1000000000ULL,
                                              10000000000ULL,
                                              100000000000ULL,
                                              1000000000000ULL,
                                              10000000000000ULL,
                                              100000000000000ULL,
                                              1000000000000000ULL,
                                              10000000000000000ULL,
                                              100000000000000000ULL,
                                              1000000000000000000ULL,
                                              10000000000000000000ULL};
    const std::uint64_t lo = p10[prec - 1];
    const std::uint64_t hi = p10[prec];
    for (int pass = 0; pass < 4; ++pass) {
        d.shift = prec - 1 - e;
        const long double scaled = d.shift >= 0 ? w * pow10_of(d.shift) : w / pow10_of(-d.shift);
        d.m = round_half_away(scaled);
        if (d.m >= hi) {
            ++e;
        } else if (d.m < lo) {
            --e;
        } else {
            break;
        }
    }
    return d;
}

/// Lays out the significant digits d[0..n) (no trailing zeros, d[0] != '0') of a number whose
/// leading digit has decimal exponent e: plain notation for exponents -5..16, else d.ddde+-xx
/// (a sign and at least two exponent digits, as fmt writes exponents). Returns the end.
char* layout(char* p, bool neg, const char* digits, int n, int e) {
    if (neg) *p++ = '-';
    if (e >= -5 && e < 17) {
        if (e >= 0) {
            for (int i = 0; i <= e; ++i) *p++ = i < n ? digits[i] : '0';
            if (n > e + 1) {
                *p++ = '.';
                for (int i = e + 1; i < n; ++i) *p++ = digits[i];
            }
        } else {
            *p++ = '0';
            *p++ = '.';
            for (int i = 0; i < -e - 1; ++i) *p++ = '0';
            for (int i = 0; i < n; ++i) *p++ = digits[i];
        }
        return p;
    }
    *p++ = digits[0];
    if (n > 1) {
        *p++ = '.';
        for (int i = 1; i < n; ++i) *p++ = digits[i];
    }
    *p++ = 'e';
    *p++ = e < 0 ? '-' : '+';
    int x = e < 0 ? -e : e;
    if (x >= 100) {
        *p++ = static_cast<char>('0' + x / 100);
        x %= 100;
    }
    *p++ = static_cast<char>('0' + x / 10);
    *p++ = static_cast<char>('0' + x % 10);
    return p;
}

/// Writes a decimal as a JSON number into buf (>= 48 bytes), trailing zeros dropped; plain
/// notation for exponents -5..16, else d.ddde+-x. Returns the length.
std::size_t write_decimal(const Decimal& d, char* buf) {
    if (d.m == 0) {
        buf[0] = '0';
        return 1;
    }
    char digits[24];
    const int n0 = static_cast<int>(fmt::format_to(digits, FMT_COMPILE("{}"), d.m) - digits);
    int n = n0;
    while (n > 1 && digits[n - 1] == '0') --n;
    return static_cast<std::size_t>(layout(buf, d.neg, digits, n, n0 - 1 - d.shift) - buf);
}

}  // namespace

bool is_json_number(std::string_view s) noexcept {
    std::size_t i = 0, n = s.size();
    if (i < n && s[i] == '-') ++i;
    if (i >= n) return false;
    if (s[i] == '0') {
        ++i;
    } else if (digit(s[i])) {
        while (i < n && digit(s[i])) ++i;
    } else {
        return false;
    }
    if (i < n && s[i] == '.') {
        ++i;
        if (i >= n || !digit(s[i])) return false;
        while (i < n && digit(s[i])) ++i;
    }
    if (i < n && (s[i] == 'e' || s[i] == 'E')) {
        ++i;
        if (i < n && (s[i] == '+' || s[i] == '-')) ++i;
        if (i >= n || !digit(s[i])) return false;
        while (i < n && digit(s[i])) ++i;
    }
    return i == n;
}

NumberError parse_double(std::string_view s, double& out, bool checked) noexcept {
    if (!checked && !is_json_number(s)) return NumberError::syntax;
    auto r = std::from_chars(s.data(), s.data() + s.size(), out);
    if (r.ec == std::errc::result_out_of_range) {
        // Underflow to a subnormal or zero is a representable reading; overflow is not.
        long double v = 0;
        auto r2 = std::from_chars(s.data(), s.data() + s.size(), v);
        if (r2.ec == std::errc{} && std::fabs(v) < 1.0L) {
            out = static_cast<double>(v);
            return NumberError::none;
        }
        return NumberError::range;
    }
    if (r.ec != std::errc{} || r.ptr != s.data() + s.size()) return NumberError::syntax;
    return std::isfinite(out) ? NumberError::none : NumberError::range;
}

NumberError parse_int(std::string_view s, std::int64_t& out) noexcept {
    if (!is_json_number(s)) return NumberError::syntax;
    for (char c : s) {
        if (c == '.' || c == 'e' || c == 'E') return NumberError::syntax;
    }
    auto r = std::from_chars(s.data(), s.data() + s.size(), out);
    if (r.ec == std::errc::result_out_of_range) return NumberError::range;
    if (r.ec != std::errc{} || r.ptr != s.data() + s.size()) return NumberError::syntax;
    return NumberError::none;
}

NumberError parse_scaled(std::string_view s, long double si_per_wire, double& si,
                         double& wire, bool checked) noexcept {
    if (si_per_wire == 1.0L) {
        NumberError e = parse_double(s, si, checked);
        wire = si;
        return e;
    }
    if (!checked && !is_json_number(s)) return NumberError::syntax;
    std::uint64_t m = 0;
    int shift = 0;
    bool neg = false;
    if (!scan_decimal(s, m, shift, neg) || !decimal_si(m, shift, neg, si_per_wire, si, wire)) {
        if (!slow_si(s.data(), s.size(), si_per_wire, si, wire)) return NumberError::range;
    }
    return std::isfinite(si) && std::isfinite(wire) ? NumberError::none : NumberError::range;
}

void append_double(std::string& out, double v) {
    // fmt's shortest round-trip writer (dragonbox). Measured here on 2 M values: std::to_chars
    // (Ryu) plus a hand layout was 0.66-0.91x its speed; dragonbox digits plus the hand layout
    // below, 0.99-1.04x. Neither is worth leaving fmt's public API for.
    char buf[32];
    char* end = fmt::format_to(buf, FMT_COMPILE("{}"), v);
    out.append(buf, static_cast<std::size_t>(end - buf));
}

void append_int(std::string& out, std::int64_t v) {
    char buf[24];
    char* end = fmt::format_to(buf, FMT_COMPILE("{}"), v);
    out.append(buf, static_cast<std::size_t>(end - buf));
}

void append_scaled(std::string& out, double si, long double si_per_wire) {
    if (si_per_wire == 1.0L) {
        append_double(out, si);
        return;
    }
    const long double w = static_cast<long double>(si) / si_per_wire;
    // The fewest significant digits (from 15 on) of w that read back to si. A decimal D of up to
    // 15 digits that si was read from is within 2.2e-16 (relative) of w, less than half a unit
    // of its 15th digit, so 15 digits give D back: such texts pass through unchanged. Values
    // computed in SI need 16 to 19 digits: the preimage of si is 0.5 to 2 wire ulps wide.
    char buf[64];
    Decimal d;
    for (int prec = 15; prec <= 19; ++prec) {
        d = nearest_decimal(w, prec);
        // What a reader computes from this decimal: decimal_si, or strtold of its text when that
        // cannot decide (parse_scaled does the same).
        double back = 0, wire = 0;
        if (!decimal_si(d.m, d.shift, d.neg, si_per_wire, back, wire) &&
            !slow_si(buf, write_decimal(d, buf), si_per_wire, back, wire)) {
            continue;
        }
        if (back == si) break;
    }
    // (19 digits always resolve si; were it not so, the nearest 19-digit value is written.)
    out.append(buf, write_decimal(d, buf));
}

}  // namespace ohby::rec
