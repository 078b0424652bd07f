// Strict number grammar, exact long-double scaling and shortest round-trip formatting.
#include <catch2/catch.hpp>

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>

#include "ohby/rec/fields.hpp"
#include "ohby/rec/number.hpp"

using namespace ohby::rec;

TEST_CASE("the JSON number grammar is enforced", "[number]") {
    for (const char* good : {"0", "-0", "1", "-1.5", "0.25", "1e5", "1E-5", "2.5e+10", "123456789012345678901"}) {
        INFO(good);
        CHECK(is_json_number(good));
    }
    for (const char* bad : {"", "-", "+1", "01", "1.", ".5", "1e", "1e+", "0x10", "nan", "inf", "-inf", "1,5",
                            " 1", "1 ", "--1", "1.2.3", "Infinity"}) {
        INFO(bad);
        CHECK_FALSE(is_json_number(bad));
        double d;
        CHECK(parse_double(bad, d) == NumberError::syntax);
    }
}

TEST_CASE("doubles parse strictly and overflow is an error", "[number]") {
    double d = 0;
    CHECK(parse_double("1e400", d) == NumberError::range);
    CHECK(parse_double("-1e400", d) == NumberError::range);
    REQUIRE(parse_double("1e-400", d) == NumberError::none);  // underflows to zero: representable
    CHECK(d == 0.0);
    REQUIRE(parse_double("0.1", d) == NumberError::none);
    CHECK(d == 0.1);
    std::int64_t i = 0;
    CHECK(parse_int("12", i) == NumberError::none);
    CHECK(i == 12);
    CHECK(parse_int("1.0", i) == NumberError::syntax);
    CHECK(parse_int("1e3", i) == NumberError::syntax);
    CHECK(parse_int("99999999999999999999", i) == NumberError::range);
}

TEST_CASE("shortest round trip of unscaled doubles", "[number]") {
    std::mt19937_64 rng(42);
    std::uniform_int_distribution<std::uint64_t> bits;
    for (int k = 0; k < 100000; ++k) {
        std::uint64_t b = bits(rng);
        double v;
        std::memcpy(&v, &b, sizeof v);
        if (!std::isfinite(v)) continue;
        std::string s;
        append_double(s, v);
        double back = 0;
        REQUIRE(parse_double(s, back) == NumberError::none);
        REQUIRE(std::memcmp(&back, &v, sizeof v) == 0);
    }
}

TEST_CASE("scaled values survive SI -> wire -> SI bit for bit", "[number]") {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> lat(-M_PI / 2, M_PI / 2);
    std::uniform_real_distribution<double> expo(-12, 3);
    for (long double k : {scale::deg, scale::dph, scale::ppm}) {
        for (int n = 0; n < 200000; ++n) {
            double si = n % 2 ? lat(rng) : std::pow(10.0, expo(rng)) * (n % 4 == 0 ? -1 : 1);
            std::string s;
            append_scaled(s, si, k);
            double back = 0, wire = 0;
            REQUIRE(parse_scaled(s, k, back, wire) == NumberError::none);
            INFO(s);
            REQUIRE(back == si);
        }
    }
}

TEST_CASE("scaled values survive wire -> SI -> wire as text", "[number]") {
    // Decimals as writers produce them come back unchanged, except where a shorter decimal
    // denotes the very same SI double, or an equally short one does (then the writer's canonical
    // decimal for that double is written: the value is kept, and writing it again is stable).
    int shorter = 0;
    std::mt19937_64 rng(11);
    std::uniform_int_distribution<long long> mant(-999999999999999LL, 999999999999999LL);
    std::uniform_int_distribution<int> digits(0, 14);
    for (int n = 0; n < 200000; ++n) {
        long long m = mant(rng);
        int d = digits(rng);
        double wire = static_cast<double>(m) / std::pow(10.0, d) / 1e3;  // within +-1e12
        std::string text;
        append_double(text, wire);  // a shortest decimal, as a writer would produce
        double si = 0, w = 0;
        REQUIRE(parse_scaled(text, scale::deg, si, w) == NumberError::none);
        std::string again;
        append_scaled(again, si, scale::deg);
        INFO(text << " -> " << again);
        if (again != text) {
            ++shorter;
            double si2 = 0;
            REQUIRE(parse_scaled(again, scale::deg, si2, w) == NumberError::none);
            REQUIRE(si2 == si);
            std::string third;  // canonical: writing the value again gives the same text
            append_scaled(third, si2, scale::deg);
            REQUIRE(third == again);
        }
    }
    // Full-precision (17-digit) decimals come back as the canonical decimal of the same SI value
    // (15 to 19 digits); measured: most of them differ in text.
    CHECK(shorter < 200000);
}

TEST_CASE("decimals of up to 15 significant digits survive wire -> SI -> wire unchanged", "[number]") {
    std::mt19937_64 rng(5);
    std::uniform_int_distribution<long long> mant(-999999999999999LL, 999999999999999LL);
    std::uniform_int_distribution<int> places(0, 14);
    for (long double k : {scale::deg, scale::dph, scale::ppm}) {
        for (int n = 0; n < 200000; ++n) {
            // e.g. latitudes as receivers print them: -37.912345678
            std::string text = std::to_string(mant(rng));
            int p = places(rng);
            bool neg = text[0] == '-';
            std::string digits = neg ? text.substr(1) : text;
            while (static_cast<int>(digits.size()) <= p) digits = "0" + digits;
            if (p > 0) digits.insert(digits.size() - static_cast<std::size_t>(p), ".");
            while (p > 0 && digits.back() == '0') digits.pop_back();
            if (digits.back() == '.') digits.pop_back();
            text = (neg && digits != "0" ? "-" : "") + digits;
            double si = 0, w = 0;
            REQUIRE(parse_scaled(text, k, si, w) == NumberError::none);
            std::string again;
            append_scaled(again, si, k);
            INFO(text << " -> " << again);
            REQUIRE(again == text);
        }
    }
}

TEST_CASE("the fast long double parse agrees with strtold", "[number]") {
    std::mt19937_64 rng(3);
    std::uniform_int_distribution<long long> mant(0, 999999999999999999LL);
    std::uniform_int_distribution<int> e(-60, 60);
    for (int n = 0; n < 100000; ++n) {
        std::string s = std::to_string(mant(rng)) + "e" + std::to_string(e(rng));
        if (n % 3 == 0) s = "-" + s;
        double si = 0, wire = 0;
        REQUIRE(parse_scaled(s, scale::deg, si, wire) == NumberError::none);
        long double ref = std::strtold(s.c_str(), nullptr);
        REQUIRE(si == static_cast<double>(ref * scale::deg));
    }
}

TEST_CASE("random SI values of 40 decades read back exactly through every scale", "[number]") {
    // Exercises both exact conversions (wire exponents within +-27) and the two-step one of
    // decimal_si (28 to 54), whose ambiguous cases fall back to strtold. Measured on 3 M such
    // values: 10 to 17 significant digits suffice, so the 18- and 19-digit tries never run.
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (long double k : {scale::deg, scale::dph, scale::ppm}) {
        for (int n = 0; n < 300000; ++n) {
            const double si = u(rng) * std::pow(10.0, static_cast<int>(rng() % 40) - 30);
            std::string text;
            append_scaled(text, si, k);
            double back = 0, w = 0;
            REQUIRE(parse_scaled(text, k, back, w) == NumberError::none);
            INFO(text);
            REQUIRE(back == si);
            std::string again;  // canonical
            append_scaled(again, back, k);
            REQUIRE(again == text);
        }
    }
}
