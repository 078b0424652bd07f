// The mission model (thesis 5.1, Tables 2-4, Appendix C): envelope, way-points, obstacles,
// no-fly zones, and the edits of mission-edit. Pure data and geometry: never prints.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "ohby/geo/longitude.hpp"
#include "ohby/plan/clearance.hpp"
#include "ohby/rec/records.hpp"

namespace ohby::mission {

/// A mission as a whole: the mission record (name, envelope, altitude limits), way-points in
/// order (index == seq after every edit; way-point 0 is home), obstacles, no-fly zones, and rally
/// points in order (index == seq after every edit).
struct Document {
    std::optional<rec::Mission> mission;
    std::vector<rec::Waypoint> waypoints;
    std::vector<rec::Obstacle> obstacles;
    std::vector<rec::Nofly> noflies;
    std::vector<rec::Rally> rallies;
};

/// Default envelope size, centred on way-point 0 (thesis Figure 9: 2 km x 2 km) [m].
constexpr double default_envelope_m = 2000.0;

/// An envelope of `north_m` x `east_m` centred on (lat, lon) [rad, m], as mission bounds.
void set_envelope(rec::Mission& m, double lat_rad, double lon_rad, double north_m, double east_m);

/// The flight envelope of `m` as a box, nullopt when a bound is missing. lon_min is the west bound
/// and the box runs east to lon_max, across 180 deg when lon_min > lon_max (geo/longitude.hpp;
/// docs/mission-edit.md, LIMITATIONS). The same convention holds for a no-fly box.
std::optional<geo::LatLonBox> envelope_box(const rec::Mission& m);
/// Sets the envelope bounds of `m` to `b`, longitudes written in (-180, 180] deg.
void set_envelope_box(rec::Mission& m, const geo::LatLonBox& b);
/// The box of a no-fly zone given as one, nullopt when a bound is missing.
std::optional<geo::LatLonBox> nofly_box(const rec::Nofly& z);
/// What makes `b` unusable as an envelope or no-fly box, empty when nothing: the south bound not
/// below the north one, no width in longitude, or more than 180 deg of it (a box that wide is most
/// likely one with its corners swapped; an envelope or zone that wide is not supported).
std::string box_problem(const geo::LatLonBox& b);
/// The corners of a box in order SW, SE, NE, NW, longitudes in (-180, 180].
std::vector<rec::LatLon> box_corners(const geo::LatLonBox& b);
/// The outline of a no-fly zone: its polygon, else its box's corners; empty when it has neither.
std::vector<rec::LatLon> nofly_outline(const rec::Nofly& z);
/// True when the point (alt_m above home) is inside the zone: its outline (nofly_outline) from
/// its bottom_m to its top_m, by validate's test (plan::too_close without clearance) in the
/// tangent plane at the point. A zone without an outline contains nothing.
bool inside_nofly(const rec::Nofly& z, double lat_rad, double lon_rad, double alt_m);

/// A new mission named `name` with home `home` (seq 0) and an envelope centred on it.
Document make_new(const std::string& name, rec::Waypoint home, double north_m = default_envelope_m,
                  double east_m = default_envelope_m);

/// Sets every way-point's and every rally point's seq to its index.
void renumber(Document& d);

/// Appends a way-point (its seq becomes the next number).
void add(Document& d, rec::Waypoint w);
/// Inserts before way-point `at` (1 <= at <= count: way-point 0 stays home). Throws core::UsageError.
void insert(Document& d, std::size_t at, rec::Waypoint w);
/// Removes way-point n (n >= 1). Throws core::UsageError.
void remove(Document& d, std::size_t n);
/// Moves way-point `from` to position `to` (both >= 1). Throws core::UsageError.
void move(Document& d, std::size_t from, std::size_t to);

/// Changes to one way-point: only the members set are applied.
struct WaypointChange {
    std::optional<double> lat_rad, lon_rad, alt_m;  ///< [rad, rad, m]
    std::optional<std::string> alt_ref, task;
    std::optional<double> hold_s, loiter_turns, radius_m, speed_mps;
    std::optional<std::string> object;
    std::optional<double> standoff_m, capture_interval_s;
};
/// Applies `c` to way-point n (0 allowed: moves home). Throws core::UsageError.
void modify(Document& d, std::size_t n, const WaypointChange& c);

/// Translates the flight envelope by metres north and east (thesis Figure 9), measured at the
/// envelope centre; way-points, rally points and objects stay. Throws core::DataError without an envelope.
void translate(Document& d, double north_m, double east_m);

/// Appends a rally point (its seq becomes the next number).
void add_rally(Document& d, rec::Rally r);
/// Removes rally point n (0-based); the rest are renumbered. Throws core::UsageError.
void remove_rally(Document& d, std::size_t n);

/// Removes the obstacle (or no-fly zone) with id `key`, or at 0-based index `key` when it is a
/// number and no id matches. Throws core::UsageError when none matches.
void remove_obstacle(Document& d, const std::string& key);
void remove_nofly(Document& d, const std::string& key);

/// One validation finding, naming the record ("waypoint 3", "obstacle \"shed\"", "leg 2-3").
struct Finding {
    std::string where;
    std::string what;
};

struct ValidateOptions {
    std::optional<double> alt_min_m, alt_max_m;  ///< override the mission's limits [m]
    double speed_mps = 5.0;                      ///< cruise speed for the flight time [m/s]
    std::optional<double> endurance_s;           ///< flight time available [s]
    /// Distance every way-point, rally point and leg keeps from obstacles and strict zones,
    /// horizontally and vertically (plan/clearance.hpp, the planner's test) [m].
    double clearance_m = plan::default_clearance_m;
};

struct Validation {
    std::vector<Finding> findings;
    double distance_m = 0.0;  ///< horizontal+vertical length of the way-point route [m]
    double time_s = 0.0;      ///< distance over speed plus hold times [s]
};

/// What the exports (.plan, WPL, the thesis file) and an upload (mission-upload) could not
/// carry, one finding per way-point or rally point ("waypoint 6: object \"lab\": no obstacle has
/// this id"): every way-point's task through the one MAVLink mapping (mavlink.hpp), every item
/// carried by MISSION_ITEM_INT, home and the rally points in a MAVLink frame, raw (task mavlink)
/// items ohby cannot follow (navigation commands other than the table's, terrain frames), and
/// last, as a net, each export itself. validate includes these.
std::vector<Finding> carriage_findings(const Document& d);

/// Checks every rule of mission-edit validate (docs/mission-edit.md): envelope containment of
/// every way-point, rally point, obstacle and no-fly zone; no way-point or rally point inside an
/// obstacle or a strict no-fly zone or within clearance_m of one; altitude limits; no duplicate
/// consecutive way-points; legs (straight 3D segments) crossing an obstacle or a strict no-fly
/// zone or passing within clearance_m of one (plan::too_close, the planner's own test); seq
/// order; flight time against the endurance; the orbits of search_building, by the same test,
/// clear of every obstacle and strict zone and inside the envelope; way-points inside the
/// mission's fence polygon; and carriage_findings.
Validation validate(const Document& d, const ValidateOptions& o = {});

/// Lawnmower survey of the polygon `area` (>= 3 vertices): ceil(width / spacing) parallel tracks
/// `spacing_m` apart at `heading_rad` (clockwise from north), centred across the area (the outer
/// ones half a spacing inside it), each from its first to its last crossing of the polygon
/// boundary (a concave area is flown across its gaps), flown alternately; two way-points per
/// track at `alt_m`. Returned without seq (the caller adds them). Throws core::UsageError.
std::vector<rec::Waypoint> lawnmower(const std::vector<rec::LatLon>& area, double spacing_m, double heading_rad,
                                     double alt_m);

/// The altitude of home in the altitude reference `ref` ("home", "amsl" or "ellipsoid"; unset is
/// "home") [m]: 0 in "home"; home's own alt_m when home (way-point 0) is given in `ref`; nullopt
/// when home is given in another reference, since AMSL and ellipsoidal heights differ by the geoid
/// height, which ohby does not model (docs/mission-edit.md, ALTITUDES).
std::optional<double> home_alt_in_m(const std::optional<std::string>& ref, const rec::Waypoint& home);

/// An altitude `alt_m` in reference `ref` as the height above home that the planner's layers, the
/// altitude limits and obstacle extents use: alt_m - home_alt_in_m(ref, home) [m]. Home itself,
/// given in AMSL, is at 0. Throws core::DataError(what, ...) when home gives no altitude in `ref`.
double above_home_m(double alt_m, const std::optional<std::string>& ref, const rec::Waypoint& home,
                    const std::string& what);

/// Great-circle-free local distance between two way-points: horizontal in the NED tangent plane
/// at `a` plus the altitude difference (both altitudes taken as given: one reference), as a 3D
/// length [m].
double leg_length_m(const rec::Waypoint& a, const rec::Waypoint& b);

}  // namespace ohby::mission
