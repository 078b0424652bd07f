// Longitude wrapping, differences, intervals and boxes across the antimeridian.
#include "ohby/geo/longitude.hpp"

#include <algorithm>
#include <cmath>

#include "ohby/core/units.hpp"
#include "ohby/math/rotation.hpp"

namespace ohby::geo {

namespace {

constexpr double two_pi = 2.0 * core::pi;

/// x + 2 pi k in [base, base + 2 pi); x itself when it already lies there.
double turn_from(double x, double base) {
    if (x >= base && x < base + two_pi) return x;
    const double k = std::floor((x - base) / two_pi);
    double r = x - k * two_pi;
    if (r < base) r += two_pi;
    // Just west of base, x + 2 pi rounds up to base + 2 pi: it is the far east end of the turn.
    if (r >= base + two_pi) r = std::nextafter(base + two_pi, -HUGE_VAL);
    return r;
}

}  // namespace

double wrap_lon_rad(double lon_rad) { return math::wrap_pi(lon_rad); }

double lon_diff_rad(double to_rad, double from_rad) { return math::wrap_pi(to_rad - from_rad); }

double unwrap_lon_rad(double lon_rad, double ref_rad) {
    if (std::abs(lon_rad - ref_rad) <= core::pi) return lon_rad;
    return ref_rad + math::wrap_pi(lon_rad - ref_rad);
}

LonInterval LonInterval::from_bounds(double west_rad, double east_rad) {
    LonInterval i;
    i.west_ = west_rad;
    i.east_given_ = east_rad;
    const double d = east_rad - west_rad;
    i.east_ = d >= 0.0 && d <= two_pi ? east_rad : turn_from(east_rad, west_rad);
    return i;
}

double LonInterval::west_wrapped_rad() const { return wrap_lon_rad(west_); }
double LonInterval::east_wrapped_rad() const { return wrap_lon_rad(east_given_); }
double LonInterval::centre_rad() const { return wrap_lon_rad(0.5 * (west_ + east_)); }
double LonInterval::unwrap(double lon_rad) const { return turn_from(lon_rad, west_); }
bool LonInterval::contains(double lon_rad) const { return std::isfinite(lon_rad) && unwrap(lon_rad) <= east_; }

void LonExtent::add(double lon_rad) {
    // track-plot's framing (lib/src/plot/render.cpp): both readings of the same longitudes.
    const double lon = wrap_lon_rad(lon_rad);
    const double lon2 = lon < 0.0 ? lon + two_pi : lon;
    lo_ = std::min(lo_, lon);
    hi_ = std::max(hi_, lon);
    lo2_ = std::min(lo2_, lon2);
    if (lon2 > hi2_) {
        hi2_ = lon2;
        hi2_lon_ = lon;
    }
}

void LonExtent::add(const LonInterval& i) {
    add(i.west_rad());
    add(i.east_wrapped_rad());
}

LonInterval LonExtent::interval() const {
    if (empty()) return {};
    // Only longitudes of both signs can be narrower in the second reading (a one-signed set is the
    // same set shifted; comparing its rounded widths would pick either). In the second reading
    // the west bound is a longitude >= 0 as given, and the east bound is given as read.
    const bool both_signs = lo_ < 0.0 && hi_ >= 0.0;
    return both_signs && hi2_ - lo2_ < hi_ - lo_ ? LonInterval::from_bounds(lo2_, hi2_lon_)
                                                 : LonInterval::from_bounds(lo_, hi_);
}

}  // namespace ohby::geo
