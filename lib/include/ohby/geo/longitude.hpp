// Longitude arithmetic across the antimeridian (+-180 deg): wrapping, differences, unwrapping near a
// reference, longitude intervals and lat/lon boxes that may cross it.
//
// The convention for every box in ohby (mission envelope, no-fly box, planning bounds, plot extent):
// a longitude interval runs EAST from its west bound (lon_min) to its east bound (lon_max). Records
// write both bounds in [-180, 180] deg, so a box crosses the antimeridian exactly when
// lon_min > lon_max (RFC 7946 section 5.2 has the same rule for GeoJSON bounding boxes). Readers also
// take a bound outside [-180, 180] (west 179.99, east 180.01 is the same box as west 179.99,
// east -179.99), so files written either way read the same. A box with lon_max - lon_min = 360 deg
// is the whole parallel; lon_min == lon_max is a box of zero width. (Mission envelopes and no-fly
// boxes must span more than 0 and at most 180 deg: mission::box_problem.)
//
// Geometry near the mission is done in a local tangent plane (LocalNed goes through ECEF, where
// longitude has no seam); these functions are for the few places that compare or subtract
// longitudes themselves.
#pragma once

namespace ohby::geo {

/// Longitude wrapped into (-pi, pi] (as math::wrap_pi). [rad]
double wrap_lon_rad(double lon_rad);

/// Eastward difference to - from the short way round, in (-pi, pi]: 179.995 -> -179.995 deg is
/// +0.01 deg. [rad]
double lon_diff_rad(double to_rad, double from_rad);

/// The longitude lon + 2 pi k that lies within pi of `ref_rad`; `lon_rad` itself, unchanged to
/// the bit, when it already does. [rad]
double unwrap_lon_rad(double lon_rad, double ref_rad);

/// An interval of longitude, from a west bound eastward (see the file comment).
class LonInterval {
public:
    /// The point interval at longitude 0.
    LonInterval() = default;
    /// From the west bound east to the east bound: east - west when that lies in [0, 2 pi], else
    /// the east bound taken 2 pi k further so that it does (west > east crosses the antimeridian). [rad]
    static LonInterval from_bounds(double west_rad, double east_rad);

    double west_rad() const { return west_; }                ///< west bound as given [rad]
    double east_rad() const { return east_; }                ///< east bound, west <= east <= west + 2 pi [rad]
    /// West bound in (-pi, pi]: the given one, to the bit, when it lies there. [rad]
    double west_wrapped_rad() const;
    /// East bound in (-pi, pi]: the given one, to the bit, when it lies there (so a box read and
    /// written again keeps its bounds exactly). [rad]
    double east_wrapped_rad() const;
    double width_rad() const { return east_ - west_; }       ///< [0, 2 pi] [rad]
    double centre_rad() const;                               ///< middle, in (-pi, pi] [rad]
    /// Whether `lon_rad` (any turn) lies in the closed interval. For an interval within [-pi, pi]
    /// and a longitude in [-pi, pi] this is west <= lon <= east, compared without arithmetic.
    bool contains(double lon_rad) const;
    /// `lon_rad` + 2 pi k in [west, west + 2 pi): the longitude on the interval's own turn, so
    /// that west <= unwrap(lon) <= east exactly when contains(lon). [rad]
    double unwrap(double lon_rad) const;

private:
    double west_ = 0.0, east_ = 0.0;  ///< east_ unwrapped to [west_, west_ + 2 pi]
    double east_given_ = 0.0;         ///< east bound as given
};

/// The smallest longitude interval holding a set of longitudes spanning less than 180 deg (as
/// track-plot frames its data): the extents of the longitudes read in [-180, 180) and in [0, 360)
/// are gathered, and the narrower one is taken, so data from 179.9 E to 179.9 W spans 0.2 deg,
/// not 359.8 deg. Order-independent. For data spanning 180 deg or more it is one of the two.
class LonExtent {
public:
    void add(double lon_rad);                  ///< one longitude [rad]
    void add(const LonInterval& i);            ///< both bounds of an interval
    bool empty() const { return !(hi_ >= lo_); }
    /// The narrower extent (width 0 at longitude 0 when empty).
    LonInterval interval() const;

private:
    double lo_ = 1e300, hi_ = -1e300, lo2_ = 1e300, hi2_ = -1e300;
    double hi2_lon_ = 0.0;  ///< the longitude (in (-pi, pi]) that gave hi2_
};

/// A latitude/longitude box: latitudes from south to north, longitudes a LonInterval.
struct LatLonBox {
    double lat_min_rad = 0.0;  ///< south bound [rad]
    double lat_max_rad = 0.0;  ///< north bound [rad]
    LonInterval lon;           ///< west bound eastward to the east bound [rad]
    /// Closed containment (latitudes compared directly, longitudes by LonInterval::contains).
    bool contains(double lat_rad, double lon_rad) const {
        return lat_rad >= lat_min_rad && lat_rad <= lat_max_rad && lon.contains(lon_rad);
    }
};

}  // namespace ohby::geo
