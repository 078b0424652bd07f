// Mission model edits, validation and the lawnmower survey, in a local tangent plane.
#include "ohby/mission/mission.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/Core>
#include <fmt/format.h>

#include "ohby/core/error.hpp"
#include "ohby/core/units.hpp"
#include "ohby/geo/wgs84.hpp"
#include "ohby/mission/mavlink.hpp"
#include "ohby/plan/clearance.hpp"

namespace ohby::mission {

namespace {

using Vec2 = Eigen::Vector2d;

std::string num(double v) {
    std::ostringstream s;
    s.precision(10);
    s << v;
    return s.str();
}

/// North/east of (lat, lon) in the tangent plane `f` (height 0) [m].
Vec2 ne(const geo::LocalNed& f, double lat_rad, double lon_rad) {
    const Eigen::Vector3d p = f.llh_to_ned({lat_rad, lon_rad, 0.0});
    return {p.x(), p.y()};
}

std::string obstacle_name(const rec::Obstacle& o, std::size_t i) {
    return o.id ? "obstacle \"" + *o.id + "\"" : "obstacle " + std::to_string(i);
}
std::string nofly_name(const rec::Nofly& z, std::size_t i) {
    return z.id ? "nofly \"" + *z.id + "\"" : "nofly " + std::to_string(i);
}

void check_index(const Document& d, std::size_t n, const char* what) {
    if (n >= d.waypoints.size()) {
        throw core::UsageError(std::string(what) + ": no way-point " + std::to_string(n) + " (the mission has " +
                               std::to_string(d.waypoints.size()) + ")");
    }
}

}  // namespace

void set_envelope(rec::Mission& m, double lat_rad, double lon_rad, double north_m, double east_m) {
    if (!(north_m > 0) || !(east_m > 0)) {
        throw core::UsageError("envelope size must be positive, got " + num(north_m) + " x " + num(east_m) + " m");
    }
    const geo::LocalNed f({lat_rad, lon_rad, 0.0});
    const double lat_max = f.ned_to_llh({north_m / 2, 0, 0}).lat_rad;
    const double lat_min = f.ned_to_llh({-north_m / 2, 0, 0}).lat_rad;
    const double lon_max = f.ned_to_llh({0, east_m / 2, 0}).lon_rad;
    const double lon_min = f.ned_to_llh({0, -east_m / 2, 0}).lon_rad;
    // A box in latitude and longitude holds its centre only while it stays off the poles and
    // spans less than half the Earth's longitudes (docs/mission-edit.md, LIMITATIONS).
    const double half_lon = std::remainder(lon_max - lon_rad, 2 * core::pi);
    if (!(lat_min < lat_rad && lat_rad < lat_max) || !(half_lon > 0 && half_lon < core::pi / 2)) {
        throw core::UsageError(fmt::format(
            "an envelope of {} x {} m centred on {:.7f}, {:.7f} reaches past a pole or round half the Earth: "
            "give a smaller one (--envelope-m)",
            num(north_m), num(east_m), core::rad2deg(lat_rad), core::rad2deg(lon_rad)));
    }
    m.lat_max_rad = lat_max;
    m.lat_min_rad = lat_min;
    m.lon_max_rad = lon_max;
    m.lon_min_rad = lon_min;
}

std::optional<geo::LatLonBox> envelope_box(const rec::Mission& m) {
    if (!m.lat_min_rad || !m.lat_max_rad || !m.lon_min_rad || !m.lon_max_rad) return std::nullopt;
    return geo::LatLonBox{*m.lat_min_rad, *m.lat_max_rad, geo::LonInterval::from_bounds(*m.lon_min_rad, *m.lon_max_rad)};
}

void set_envelope_box(rec::Mission& m, const geo::LatLonBox& b) {
    m.lat_min_rad = b.lat_min_rad;
    m.lat_max_rad = b.lat_max_rad;
    m.lon_min_rad = b.lon.west_wrapped_rad();
    m.lon_max_rad = b.lon.east_wrapped_rad();
}

std::optional<geo::LatLonBox> nofly_box(const rec::Nofly& z) {
    if (!z.lat_min_rad || !z.lat_max_rad || !z.lon_min_rad || !z.lon_max_rad) return std::nullopt;
    return geo::LatLonBox{*z.lat_min_rad, *z.lat_max_rad, geo::LonInterval::from_bounds(*z.lon_min_rad, *z.lon_max_rad)};
}

std::string box_problem(const geo::LatLonBox& b) {
    if (!(b.lat_min_rad < b.lat_max_rad)) {
        return "its south bound " + num(core::rad2deg(b.lat_min_rad)) + " deg is not below its north bound " +
               num(core::rad2deg(b.lat_max_rad)) + " deg";
    }
    const double w = b.lon.width_rad();
    const std::string from = "from " + num(core::rad2deg(b.lon.west_wrapped_rad())) + " deg east to " +
                             num(core::rad2deg(b.lon.east_wrapped_rad())) + " deg";
    if (!(w > 0.0)) return "it has no width in longitude (" + from + ")";
    if (w > core::pi) return from + " it spans " + num(core::rad2deg(w)) + " deg of longitude, more than 180 (corners swapped?)";
    return {};
}

std::vector<rec::LatLon> box_corners(const geo::LatLonBox& b) {
    const double w = b.lon.west_wrapped_rad(), e = b.lon.east_wrapped_rad();
    return {{b.lat_min_rad, w}, {b.lat_min_rad, e}, {b.lat_max_rad, e}, {b.lat_max_rad, w}};
}

std::vector<rec::LatLon> nofly_outline(const rec::Nofly& z) {
    if (!z.polygon.empty()) return z.polygon;
    if (const auto b = nofly_box(z)) return box_corners(*b);
    return {};
}

bool inside_nofly(const rec::Nofly& z, double lat_rad, double lon_rad, double alt_m) {
    const std::vector<rec::LatLon> outline = nofly_outline(z);
    if (outline.size() < 3) return false;
    const geo::LocalNed f({lat_rad, lon_rad, 0.0});
    plan::Prism prism;
    std::vector<Vec2> ring;
    for (const auto& p : outline) ring.push_back(ne(f, p.lat_rad, p.lon_rad));
    prism.polygons.push_back(std::move(ring));
    prism.bottom_m = z.bottom_m.value_or(-std::numeric_limits<double>::infinity());
    prism.top_m = z.top_m.value_or(std::numeric_limits<double>::infinity());
    return plan::too_close(prism, plan::PathPoint{Vec2::Zero(), alt_m}, 0.0);
}

Document make_new(const std::string& name, rec::Waypoint home, double north_m, double east_m) {
    Document d;
    rec::Mission m;
    m.name = name;
    set_envelope(m, home.lat_rad, home.lon_rad, north_m, east_m);
    d.mission = m;
    home.seq = 0;
    d.waypoints.push_back(home);
    return d;
}

void renumber(Document& d) {
    for (std::size_t i = 0; i < d.waypoints.size(); ++i) d.waypoints[i].seq = static_cast<std::int64_t>(i);
    for (std::size_t i = 0; i < d.rallies.size(); ++i) d.rallies[i].seq = static_cast<std::int64_t>(i);
}

void add_rally(Document& d, rec::Rally r) {
    d.rallies.push_back(std::move(r));
    renumber(d);
}

void remove_rally(Document& d, std::size_t n) {
    if (n >= d.rallies.size()) {
        throw core::UsageError("rally remove: no rally point " + std::to_string(n) + " (the mission has " +
                               std::to_string(d.rallies.size()) + ")");
    }
    d.rallies.erase(d.rallies.begin() + static_cast<std::ptrdiff_t>(n));
    renumber(d);
}

void add(Document& d, rec::Waypoint w) {
    d.waypoints.push_back(std::move(w));
    renumber(d);
}

void insert(Document& d, std::size_t at, rec::Waypoint w) {
    if (at == 0) throw core::UsageError("insert --at 0: way-point 0 is home; use modify 0 to move it");
    if (at > d.waypoints.size()) {
        throw core::UsageError("insert --at " + std::to_string(at) + ": beyond the end (the mission has " +
                               std::to_string(d.waypoints.size()) + " way-points)");
    }
    d.waypoints.insert(d.waypoints.begin() + static_cast<std::ptrdiff_t>(at), std::move(w));
    renumber(d);
}

void remove(Document& d, std::size_t n) {
    if (n == 0) throw core::UsageError("remove 0: way-point 0 is home and cannot be removed");
    check_index(d, n, "remove");
    d.waypoints.erase(d.waypoints.begin() + static_cast<std::ptrdiff_t>(n));
    renumber(d);
}

void move(Document& d, std::size_t from, std::size_t to) {
    if (from == 0 || to == 0) throw core::UsageError("move: way-point 0 is home and stays first");
    check_index(d, from, "move");
    check_index(d, to, "move --to");
    rec::Waypoint w = d.waypoints[from];
    d.waypoints.erase(d.waypoints.begin() + static_cast<std::ptrdiff_t>(from));
    d.waypoints.insert(d.waypoints.begin() + static_cast<std::ptrdiff_t>(to), std::move(w));
    renumber(d);
}

void modify(Document& d, std::size_t n, const WaypointChange& c) {
    check_index(d, n, "modify");
    rec::Waypoint& w = d.waypoints[n];
    if (c.lat_rad) w.lat_rad = *c.lat_rad;
    if (c.lon_rad) w.lon_rad = *c.lon_rad;
    if (c.alt_m) w.alt_m = *c.alt_m;
    if (c.alt_ref) w.alt_ref = *c.alt_ref;
    if (c.task) w.task = *c.task;
    if (c.hold_s) w.hold_s = *c.hold_s;
    if (c.loiter_turns) w.loiter_turns = *c.loiter_turns;
    if (c.radius_m) w.radius_m = *c.radius_m;
    if (c.speed_mps) w.speed_mps = *c.speed_mps;
    if (c.object) w.object = *c.object;
    if (c.standoff_m) w.standoff_m = *c.standoff_m;
    if (c.capture_interval_s) w.capture_interval_s = *c.capture_interval_s;
}

void translate(Document& d, double north_m, double east_m) {
    if (!d.mission || !d.mission->lat_min_rad || !d.mission->lat_max_rad || !d.mission->lon_min_rad ||
        !d.mission->lon_max_rad) {
        throw core::DataError("mission", "no flight envelope to translate (give one with new or import)");
    }
    rec::Mission& m = *d.mission;
    // Along the meridian and the parallel through the envelope centre, with the radii of
    // curvature at the middle of the move (Groves (2013) eqs. 2.105, 2.106, 2.111), so that
    // north-only moves keep longitude, east-only moves keep latitude, and a move back undoes it.
    const double lat_c = (*m.lat_min_rad + *m.lat_max_rad) / 2;
    double dlat = north_m / geo::meridian_radius_m(lat_c);
    dlat = north_m / geo::meridian_radius_m(lat_c + dlat / 2);
    const double lat_e = lat_c + dlat;
    const double dlon = east_m / (geo::transverse_radius_m(lat_e) * std::cos(lat_e));
    *m.lat_min_rad += dlat;
    *m.lat_max_rad += dlat;
    // Longitudes stay in (-180, 180]: an envelope moved across 180 deg gets lon_min > lon_max.
    *m.lon_min_rad = geo::wrap_lon_rad(*m.lon_min_rad + dlon);
    *m.lon_max_rad = geo::wrap_lon_rad(*m.lon_max_rad + dlon);
    for (auto& p : m.fence) {  // a fence polygon within the envelope moves with it
        p.lat_rad += dlat;
        p.lon_rad = geo::wrap_lon_rad(p.lon_rad + dlon);
    }
}

template <class T>
static void remove_by_key(std::vector<T>& v, const std::string& key, const char* what) {
    for (std::size_t i = 0; i < v.size(); ++i) {
        if (v[i].id && *v[i].id == key) {
            v.erase(v.begin() + static_cast<std::ptrdiff_t>(i));
            return;
        }
    }
    char* end = nullptr;
    const unsigned long long n = std::strtoull(key.c_str(), &end, 10);
    if (!key.empty() && *end == '\0' && key[0] != '-' && n < v.size()) {
        v.erase(v.begin() + static_cast<std::ptrdiff_t>(n));
        return;
    }
    throw core::UsageError(std::string(what) + " remove: no " + what + " with id or index \"" + key + "\"");
}

void remove_obstacle(Document& d, const std::string& key) { remove_by_key(d.obstacles, key, "obstacle"); }
void remove_nofly(Document& d, const std::string& key) { remove_by_key(d.noflies, key, "nofly"); }

std::optional<double> home_alt_in_m(const std::optional<std::string>& ref, const rec::Waypoint& home) {
    const std::string r = ref.value_or("home");
    if (r == "home") return 0.0;
    if (home.alt_ref.value_or("home") == r) return home.alt_m;
    return std::nullopt;
}

namespace {
/// Why an altitude in `ref` cannot be related to `home` (home_alt_in_m gave none), and the fix.
std::string unrelated_ref(const std::optional<std::string>& ref, const rec::Waypoint& home) {
    const std::string r = ref.value_or("home"), hr = home.alt_ref.value_or("home");
    return "alt_ref " + r + " cannot be related to home: home (waypoint 0) has alt_ref " + hr +
           (hr == "home" ? ", so no " + r + " altitude of its own"
                         : " (" + hr + " and " + r + " heights differ by the geoid, which ohby does not model)") +
           "; give home in " + r + " (mission-edit modify 0 --alt-m ALT --alt-ref " + r + ")";
}

/// " (520 m amsl)": an altitude as given, for messages that state it above home; empty in home.
std::string as_given(double alt_m, const std::optional<std::string>& ref) {
    return ref.value_or("home") == "home" ? "" : " (" + num(alt_m) + " m " + *ref + ")";
}
}  // namespace

double above_home_m(double alt_m, const std::optional<std::string>& ref, const rec::Waypoint& home,
                    const std::string& what) {
    if (const auto h = home_alt_in_m(ref, home)) return alt_m - *h;
    throw core::DataError(what, unrelated_ref(ref, home));
}

double leg_length_m(const rec::Waypoint& a, const rec::Waypoint& b) {
    const geo::LocalNed f({a.lat_rad, a.lon_rad, 0.0});
    const Vec2 h = ne(f, b.lat_rad, b.lon_rad);
    return std::hypot(h.norm(), b.alt_m - a.alt_m);
}

namespace {

/// The task checks of validate: each search_building orbit (task_path: from the way-point round
/// its building and back, at the way-point's altitude) clear of every obstacle and strict zone
/// (`crosses` names the first one a segment crosses at an altitude), and every way-point inside
/// the mission's fence polygon when it has one.
template <class Crosses>
void task_findings(const Document& d, const geo::LocalNed& f, const std::vector<double>& alt, Crosses crosses,
                   std::vector<Finding>& out) {
    Context c;
    c.home = &d.waypoints.front();
    c.obstacles = &d.obstacles;
    for (std::size_t i = 1; i < d.waypoints.size(); ++i) {
        const rec::Waypoint& w = d.waypoints[i];
        std::vector<rec::LatLon> path;
        try {
            path = task_path(w, c);
        } catch (const core::Error&) {
            continue;  // carriage_findings names it
        }
        std::string hit;
        const auto box = d.mission ? envelope_box(*d.mission) : std::nullopt;
        for (const auto& p : path) {
            if (box && !box->contains(p.lat_rad, p.lon_rad)) {
                out.push_back({waypoint_name(w), "orbit leaves the flight envelope"});
                break;
            }
        }
        for (std::size_t k = 1; k < path.size(); ++k) {
            if (crosses(ne(f, path[k - 1].lat_rad, path[k - 1].lon_rad), ne(f, path[k].lat_rad, path[k].lon_rad), alt[i], hit)) {
                out.push_back({waypoint_name(w), "orbit of obstacle \"" + d.obstacles[task_object(w, c)].id.value_or("?") +
                                                     "\" crosses " + hit + " (move the way-point, or change standoff_m)"});
                break;
            }
        }
    }
    if (d.mission && d.mission->fence.size() >= 3) {
        plan::Prism fence;  // the fence as a footprint: a point on or inside it is "too close" at 0 m
        fence.polygons.emplace_back();
        for (const auto& p : d.mission->fence) fence.polygons.back().push_back(ne(f, p.lat_rad, p.lon_rad));
        for (const auto& w : d.waypoints) {
            if (is_place(w) && !plan::too_close(fence, plan::PathPoint{ne(f, w.lat_rad, w.lon_rad), 0.0}, 0.0)) {
                out.push_back({waypoint_name(w), "outside the mission's fence polygon"});
            }
        }
    }
}

}  // namespace

Validation validate(const Document& d, const ValidateOptions& o) {
    Validation v;
    auto find = [&](std::string where, std::string what) { v.findings.push_back({std::move(where), std::move(what)}); };
    if (!d.mission) find("mission", "no mission record");
    if (d.waypoints.empty()) {
        find("mission", "no way-points (way-point 0, home, is required)");
        return v;
    }
    for (std::size_t i = 0; i < d.waypoints.size(); ++i) {
        if (d.waypoints[i].seq != static_cast<std::int64_t>(i)) {
            find("waypoint " + std::to_string(d.waypoints[i].seq),
                 "out of sequence: at position " + std::to_string(i));
        }
    }
    const rec::Waypoint& home = d.waypoints.front();
    const geo::LocalNed f({home.lat_rad, home.lon_rad, 0.0});
    auto wname = [&](std::size_t i) { return "waypoint " + std::to_string(i); };
    auto rname = [&](std::size_t i) { return rally_name(d.rallies[i]); };
    for (std::size_t i = 0; i < d.rallies.size(); ++i) {
        if (d.rallies[i].seq != static_cast<std::int64_t>(i)) find(rname(i), "out of sequence: at position " + std::to_string(i));
    }

    // Envelope containment (thesis 5.1: every object lies in the flight envelope).
    // The envelope may cross 180 deg (lon_min > lon_max): containment through geo::LonInterval.
    std::optional<rec::Mission> m = d.mission;
    const std::optional<geo::LatLonBox> box = m ? envelope_box(*m) : std::nullopt;
    const bool env = box.has_value();
    if (m && !env) find("mission", "no flight envelope (lat_min_deg, lat_max_deg, lon_min_deg, lon_max_deg)");
    if (env) {
        if (const std::string p = box_problem(*box); !p.empty()) find("mission", "flight envelope: " + p);
    }
    std::vector<bool> bad_box(d.noflies.size(), false);  // left out of the geometry below
    for (std::size_t i = 0; i < d.noflies.size(); ++i) {
        if (!d.noflies[i].polygon.empty()) continue;
        if (const auto b = nofly_box(d.noflies[i])) {
            if (const std::string p = box_problem(*b); !p.empty()) {
                find(nofly_name(d.noflies[i], i), "box: " + p);
                bad_box[i] = true;
            }
        }
    }
    auto in_env = [&](double lat, double lon) { return box->contains(lat, lon); };
    auto ll = [](double lat, double lon) { return num(core::rad2deg(lat)) + ", " + num(core::rad2deg(lon)); };
    if (env) {
        for (std::size_t i = 0; i < d.waypoints.size(); ++i) {
            const auto& w = d.waypoints[i];
            if (!in_env(w.lat_rad, w.lon_rad)) find(wname(i), "outside the flight envelope at " + ll(w.lat_rad, w.lon_rad));
        }
        for (std::size_t i = 0; i < d.rallies.size(); ++i) {
            const auto& r = d.rallies[i];
            if (!in_env(r.lat_rad, r.lon_rad)) find(rname(i), "outside the flight envelope at " + ll(r.lat_rad, r.lon_rad));
        }
        for (std::size_t i = 0; i < d.obstacles.size(); ++i) {
            const auto& ob = d.obstacles[i];
            bool out = ob.lat_rad && ob.lon_rad && !in_env(*ob.lat_rad, *ob.lon_rad);
            for (const auto& p : ob.polygon) out = out || !in_env(p.lat_rad, p.lon_rad);
            if (out) find(obstacle_name(ob, i), "outside the flight envelope");
        }
        for (std::size_t i = 0; i < d.noflies.size(); ++i) {
            bool out = false;
            for (const auto& p : nofly_outline(d.noflies[i])) out = out || !in_env(p.lat_rad, p.lon_rad);
            if (out) find(nofly_name(d.noflies[i], i), "outside the flight envelope");
        }
    }

    // Regions that block: obstacles, and strict no-fly zones (strict unless said otherwise), as
    // the prisms of the planner's clearance test (plan/clearance.hpp), in the plane at home.
    struct Block {
        std::string name;
        plan::Prism prism;
    };
    constexpr double inf = std::numeric_limits<double>::infinity();
    std::vector<Block> blocks;
    for (std::size_t i = 0; i < d.obstacles.size(); ++i) {
        const auto& ob = d.obstacles[i];
        Block b{obstacle_name(ob, i), {}};
        if (!ob.polygon.empty()) {
            std::vector<Vec2> ring;
            for (const auto& p : ob.polygon) ring.push_back(ne(f, p.lat_rad, p.lon_rad));
            b.prism.polygons.push_back(std::move(ring));
            if (ob.polygon.size() < 3) find(b.name, "polygon with fewer than 3 vertices");
        } else if (ob.lat_rad && ob.lon_rad && ob.radius_m) {
            b.prism.centre = ne(f, *ob.lat_rad, *ob.lon_rad);
            b.prism.radius_m = *ob.radius_m;
        } else {
            find(b.name, "neither a polygon nor a centre with a radius");
            continue;
        }
        b.prism.bottom_m = ob.bottom_m.value_or(-inf);
        b.prism.top_m = ob.top_m.value_or(inf);
        blocks.push_back(std::move(b));
    }
    for (std::size_t i = 0; i < d.noflies.size(); ++i) {
        const auto& z = d.noflies[i];
        if (z.strict && !*z.strict) continue;
        if (bad_box[i]) continue;  // reported above
        Block b{nofly_name(z, i), {}};
        std::vector<Vec2> ring;
        for (const auto& p : nofly_outline(z)) ring.push_back(ne(f, p.lat_rad, p.lon_rad));
        if (ring.size() < 3) {
            find(b.name, "neither a polygon of 3 or more vertices nor a box");
            continue;
        }
        b.prism.polygons.push_back(std::move(ring));
        b.prism.bottom_m = z.bottom_m.value_or(-inf);
        b.prism.top_m = z.top_m.value_or(inf);
        blocks.push_back(std::move(b));
    }
    const double clear_m = o.clearance_m;
    if (!(clear_m >= 0) || !std::isfinite(clear_m)) throw core::UsageError("--clearance-m must be >= 0, got " + num(clear_m));
    // "inside X" for a point in the prism itself, "within the C m clearance of X" for one in the
    // clearance around it; empty when neither.
    auto point_finding = [&](const Block& b, const plan::PathPoint& p) -> std::string {
        if (plan::too_close(b.prism, p, 0.0)) return "inside " + b.name;
        if (clear_m > 0 && plan::too_close(b.prism, p, clear_m)) return "within the " + num(clear_m) + " m clearance of " + b.name;
        return {};
    };
    // Altitudes above home (alt_ref amsl or ellipsoid through home's own altitude): the limits,
    // obstacle extents and leg lengths below compare those. One that cannot be related to home is
    // one finding; it is then taken as given for the geometry, and left out of the limit checks.
    // home's altitude in `ref`, or a finding for `what` and none.
    auto home_in = [&](const std::optional<std::string>& ref, const std::string& what) {
        const std::optional<double> h = home_alt_in_m(ref, home);
        if (!h) find(what, unrelated_ref(ref, home));
        return h;
    };
    std::vector<bool> related;  // per way-point
    std::vector<double> alt;    // per way-point, above home (as given when not related) [m]
    for (std::size_t i = 0; i < d.waypoints.size(); ++i) {
        const auto h = home_in(d.waypoints[i].alt_ref, wname(i));
        related.push_back(h.has_value());
        alt.push_back(d.waypoints[i].alt_m - h.value_or(0.0));
    }
    std::vector<Vec2> pts;
    std::vector<plan::PathPoint> pp;  // per way-point: north, east at home [m], altitude above home [m]
    for (std::size_t i = 0; i < d.waypoints.size(); ++i) {
        pts.push_back(ne(f, d.waypoints[i].lat_rad, d.waypoints[i].lon_rad));
        pp.push_back({pts.back(), alt[i]});
    }
    // near[i][k]: way-point i is inside or within the clearance of block k (its legs to and from
    // it are then not reported for that block as well).
    std::vector<std::vector<bool>> near(d.waypoints.size(), std::vector<bool>(blocks.size(), false));
    for (std::size_t i = 0; i < d.waypoints.size(); ++i) {
        for (std::size_t k = 0; k < blocks.size(); ++k) {
            const std::string what = point_finding(blocks[k], pp[i]);
            near[i][k] = !what.empty();
            if (near[i][k]) find(wname(i), what);
        }
    }
    // A rally point is where the vehicle goes down or holds: inside a blocked region at its
    // altitude, or within its clearance, it is unreachable (bottom/top, like the altitudes,
    // relative to home).
    for (std::size_t i = 0; i < d.rallies.size(); ++i) {
        const auto& r = d.rallies[i];
        const plan::PathPoint p{ne(f, r.lat_rad, r.lon_rad), r.alt_m - home_in(r.alt_ref, rname(i)).value_or(0.0)};
        for (const auto& b : blocks) {
            if (const std::string what = point_finding(b, p); !what.empty()) find(rname(i), what);
        }
    }

    // Altitude limits (options override the mission's); home is exempt, and land from the floor.
    // The mission's limits are in its own alt_ref (one it cannot relate to home is a finding and
    // no limit); the options' and the messages' above home, with the given value in brackets.
    struct Limit {
        double above_home_m;
        std::string given;
    };
    const bool mission_limits = m && ((m->alt_min_m && !o.alt_min_m) || (m->alt_max_m && !o.alt_max_m));
    // Home's altitude in the mission's alt_ref, related once; NaN when not (or not needed).
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double mission_home_m = mission_limits ? home_in(m->alt_ref, "mission").value_or(nan) : nan;
    auto limit = [&](const std::optional<double>& opt, const std::optional<double>& mission_m) -> std::optional<Limit> {
        if (opt) return Limit{*opt, ""};
        if (!mission_m || std::isnan(mission_home_m)) return std::nullopt;
        return Limit{*mission_m - mission_home_m, as_given(*mission_m, m->alt_ref)};
    };
    const std::optional<Limit> lo = limit(o.alt_min_m, m ? m->alt_min_m : std::nullopt);
    const std::optional<Limit> hi = limit(o.alt_max_m, m ? m->alt_max_m : std::nullopt);
    auto given = [&](std::size_t i) { return as_given(d.waypoints[i].alt_m, d.waypoints[i].alt_ref); };
    for (std::size_t i = 1; i < d.waypoints.size(); ++i) {
        const auto& w = d.waypoints[i];
        if (!related[i]) continue;  // reported above
        const bool landing = w.task && *w.task == "land";  // a landing ends on the ground
        if (lo && alt[i] < lo->above_home_m && !landing) {
            find(wname(i), "altitude " + num(alt[i]) + " m" + given(i) + " below the lowest allowed " + num(lo->above_home_m) + " m" + lo->given);
        }
        if (hi && alt[i] > hi->above_home_m) {
            find(wname(i), "altitude " + num(alt[i]) + " m" + given(i) + " above the highest allowed " + num(hi->above_home_m) + " m" + hi->given);
        }
    }

    // Consecutive duplicates, legs through blocked regions, distance and time.
    for (std::size_t i = 1; i < d.waypoints.size(); ++i) {
        const auto& a = d.waypoints[i - 1];
        const auto& b = d.waypoints[i];
        const std::string leg = "leg " + std::to_string(i - 1) + "-" + std::to_string(i);
        if (a.lat_rad == b.lat_rad && a.lon_rad == b.lon_rad && alt[i - 1] == alt[i] && is_place(b)) {
            find(wname(i), "same position as waypoint " + std::to_string(i - 1));
        }
        // The straight 3D segment, its altitude linear along it (plan::too_close).
        for (std::size_t k = 0; k < blocks.size(); ++k) {
            if (near[i - 1][k] || near[i][k]) continue;  // reported for the way-point
            const plan::Prism& pr = blocks[k].prism;
            if (plan::too_close(pr, pp[i - 1], pp[i], 0.0)) {
                find(leg, "crosses " + blocks[k].name + " (run solve to insert turn way-points)");
            } else if (clear_m > 0 && plan::too_close(pr, pp[i - 1], pp[i], clear_m)) {
                find(leg, "passes within the " + num(clear_m) + " m clearance of " + blocks[k].name +
                              " (run solve to insert turn way-points)");
            }
        }
        v.distance_m += std::hypot((pts[i] - pts[i - 1]).norm(), alt[i] - alt[i - 1]);
    }
    // The orbits as any leg: too close to a block at the orbit's altitude, with the clearance.
    task_findings(d, f, alt, [&](const Vec2& p, const Vec2& q, double a_m, std::string& hit) {
        for (const auto& blk : blocks) {
            if (plan::too_close(blk.prism, plan::PathPoint{p, a_m}, plan::PathPoint{q, a_m}, clear_m)) {
                hit = blk.name + (clear_m > 0 ? " or its " + num(clear_m) + " m clearance" : std::string());
                return true;
            }
        }
        return false;
    }, v.findings);
    for (const auto& cf : carriage_findings(d)) {
        bool said = false;  // the same problem found above (an altitude the writers cannot relate either)
        for (const auto& x : v.findings) said = said || (x.where == cf.where && cf.what.rfind(x.what, 0) == 0);
        if (!said) v.findings.push_back(cf);
    }
    // The orbits of search_building fly further than the legs (mission::task_length_m); their
    // hold_s is the orbit's time, flown as that length, not a hover.
    Context tc;
    tc.home = &home;
    tc.obstacles = &d.obstacles;
    for (const auto& w : d.waypoints) {
        try {
            v.distance_m += task_length_m(w, tc);
        } catch (const core::Error&) {
            // no orbit to fly: carriage_findings names it
        }
    }
    if (!(o.speed_mps > 0)) throw core::UsageError("--speed-mps must be positive, got " + num(o.speed_mps));
    v.time_s = v.distance_m / o.speed_mps;
    for (const auto& w : d.waypoints) {
        if (w.hold_s && w.task.value_or("none") != "search_building") v.time_s += *w.hold_s;
    }
    if (o.endurance_s && v.time_s > *o.endurance_s) {
        find("mission", "expected flight time " + num(std::round(v.time_s)) + " s at " + num(o.speed_mps) +
                            " m/s exceeds the endurance of " + num(*o.endurance_s) + " s");
    }
    return v;
}

std::vector<rec::Waypoint> lawnmower(const std::vector<rec::LatLon>& area, double spacing_m, double heading_rad,
                                     double alt_m) {
    if (area.size() < 3) throw core::UsageError("search area: need at least 3 vertices, got " + std::to_string(area.size()));
    if (!(spacing_m > 0)) throw core::UsageError("search area: spacing must be positive, got " + num(spacing_m));
    // Centre of the vertices, their longitudes unwrapped near the first (an area across 180 deg).
    geo::Llh c{0, 0, 0};
    for (const auto& p : area) {
        c.lat_rad += p.lat_rad / static_cast<double>(area.size());
        c.lon_rad += geo::unwrap_lon_rad(p.lon_rad, area.front().lon_rad) / static_cast<double>(area.size());
    }
    const geo::LocalNed f(c);
    // Track frame: u along the heading, v across it (to the right).
    const Vec2 u(std::cos(heading_rad), std::sin(heading_rad)), vv(-std::sin(heading_rad), std::cos(heading_rad));
    std::vector<Vec2> poly;
    double vmin = std::numeric_limits<double>::infinity(), vmax = -vmin;
    for (const auto& p : area) {
        poly.push_back(ne(f, p.lat_rad, p.lon_rad));
        vmin = std::min(vmin, poly.back().dot(vv));
        vmax = std::max(vmax, poly.back().dot(vv));
    }
    // Tracks `spacing_m` apart, the outer ones half a spacing inside the area (a sensor swath of
    // one spacing then covers it edge to edge), centred across the area.
    const std::size_t tracks = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil((vmax - vmin) / spacing_m - 1e-3)));
    if (tracks > 10000) throw core::UsageError("search area: " + std::to_string(tracks) + " tracks; give a larger spacing");
    const double v0 = (vmin + vmax) / 2 - static_cast<double>(tracks - 1) * spacing_m / 2;
    std::vector<rec::Waypoint> out;
    bool forward = true;
    for (std::size_t k = 0; k < tracks; ++k) {
        const double vk = v0 + static_cast<double>(k) * spacing_m;
        // Crossings of the line v = vk with the polygon edges, along u.
        std::vector<double> us;
        for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
            const double va = poly[j].dot(vv), vb = poly[i].dot(vv);
            if ((va <= vk) != (vb <= vk)) {
                const double t = (vk - va) / (vb - va);
                us.push_back(poly[j].dot(u) + t * (poly[i].dot(u) - poly[j].dot(u)));
            }
        }
        if (us.size() < 2) continue;
        std::sort(us.begin(), us.end());
        const double ua = forward ? us.front() : us.back(), ub = forward ? us.back() : us.front();
        for (double uk : {ua, ub}) {
            const Vec2 p = uk * u + vk * vv;
            const geo::Llh l = f.ned_to_llh({p.x(), p.y(), 0.0});
            rec::Waypoint w;
            w.lat_rad = l.lat_rad;
            w.lon_rad = l.lon_rad;
            w.alt_m = alt_m;
            out.push_back(w);
        }
        forward = !forward;
    }
    return out;
}

}  // namespace ohby::mission
