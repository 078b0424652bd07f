// mission-edit: one subcommand per call, on a mission stream (stdin -> stdout) or a file in place.
#include "ohby/app/mission_edit.hpp"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <memory>

#include <cstdlib>

#include <unistd.h>

#include <fmt/format.h>

#include "ohby/core/error.hpp"
#include "ohby/core/units.hpp"
#include "ohby/geo/longitude.hpp"
#include "ohby/geo/wgs84.hpp"
#include "ohby/io/records.hpp"
#include "ohby/io/stream.hpp"
#include "ohby/mission/formats.hpp"
#include "ohby/mission/mavlink.hpp"

namespace ohby::app {

using mission::deg_to_rad;
using mission::rad_to_deg;

namespace {

std::string read_fd(int fd, const std::string& name) {
    std::string s;
    char buf[1 << 16];
    for (;;) {
        const ssize_t n = ::read(fd, buf, sizeof buf);
        if (n < 0) {
            if (errno == EINTR) continue;
            throw core::IoError(name, fmt::format("read error: {}", std::strerror(errno)));
        }
        if (n == 0) return s;
        s.append(buf, static_cast<std::size_t>(n));
        check_mission_size(s.size(), name);
    }
}

std::string read_path(const std::string& path) {
    if (path == "-") return read_fd(0, "stdin");
    io::LineReader probe(path);  // throws core::NoInputError with the usual message
    std::string s;
    std::string_view line;
    while (probe.next(line)) {
        s.append(line);
        s.push_back('\n');
    }
    return s;
}

void write_path(const std::string& path, std::string_view bytes) {
    io::Output out(path);
    out.write(bytes);
    out.close();
}

const char* const tasks[] = {"none", "hover", "loiter", "search_building", "locate_window",
                             "search_area", "land", "takeoff", "rtl"};

void check_task(const std::string& t) {
    for (const char* k : tasks) {
        if (t == k) return;
    }
    throw core::UsageError(fmt::format("--task {}: unknown task (none, hover, loiter, search_building, "
                                       "locate_window, search_area, land, takeoff, rtl)", t));
}

void check_alt_ref(const std::string& r) {
    if (r != "home" && r != "amsl" && r != "ellipsoid") {
        throw core::UsageError(fmt::format("--alt-ref {}: expected home, amsl or ellipsoid", r));
    }
}

const rec::Waypoint& home_of(const mission::Document& d, const char* what) {
    if (d.waypoints.empty()) throw core::DataError("mission", fmt::format("{}: no way-point 0 (home) to measure from", what));
    return d.waypoints.front();
}

/// Position from typed coordinates or metres north/east of home ("interactive-equivalent").
std::optional<rec::LatLon> position(const mission::Document& d, std::optional<double> lat_deg, std::optional<double> lon_deg,
                                    const std::vector<double>& ne_m, const char* what) {
    if (lat_deg.has_value() != lon_deg.has_value()) throw core::UsageError(fmt::format("{}: give --lat-deg and --lon-deg together", what));
    if (lat_deg && !ne_m.empty()) throw core::UsageError(fmt::format("{}: give --lat-deg/--lon-deg or --ne-m, not both", what));
    if (lat_deg) {
        if (std::abs(*lat_deg) > 90) throw core::UsageError(fmt::format("--lat-deg {}: outside [-90, 90]", *lat_deg));
        return rec::LatLon{deg_to_rad(*lat_deg), geo::wrap_lon_rad(deg_to_rad(*lon_deg))};  // 180..360 as -180..0
    }
    if (ne_m.empty()) return std::nullopt;
    if (ne_m.size() != 2) throw core::UsageError(fmt::format("{}: --ne-m takes 2 values (north east), got {}", what, ne_m.size()));
    const rec::Waypoint& h = home_of(d, what);
    const geo::Llh p = geo::LocalNed({h.lat_rad, h.lon_rad, 0.0}).ned_to_llh({ne_m[0], ne_m[1], 0.0});
    return rec::LatLon{p.lat_rad, p.lon_rad};
}

mission::WaypointChange change_of(const mission::Document& d, const WaypointArgs& a, const char* what) {
    mission::WaypointChange c;
    if (auto p = position(d, a.lat_deg, a.lon_deg, a.ne_m, what)) {
        c.lat_rad = p->lat_rad;
        c.lon_rad = p->lon_rad;
    }
    c.alt_m = a.alt_m;
    if (a.alt_ref) check_alt_ref(*a.alt_ref);
    if (a.task) check_task(*a.task);
    c.alt_ref = a.alt_ref;
    c.task = a.task;
    c.hold_s = a.hold_s;
    c.loiter_turns = a.loiter_turns;
    c.radius_m = a.radius_m;
    c.speed_mps = a.speed_mps;
    c.object = a.object;
    c.standoff_m = a.standoff_m;
    c.capture_interval_s = a.capture_interval_s;
    if (c.object && !c.object->empty()) {
        bool found = false;
        for (const auto& o : d.obstacles) found = found || (o.id && *o.id == *c.object);
        if (!found) throw core::UsageError(fmt::format("{}: --object {}: no obstacle has this id", what, *c.object));
    }
    return c;
}

/// A search_building or locate_window way-point without an object names the nearest obstacle
/// now (when it has an id), so that a later object add does not change which building it means.
void name_object(const mission::Document& d, rec::Waypoint& w, core::Reporter& report) {
    const std::string t = w.task.value_or("none");
    if ((t != "search_building" && t != "locate_window") || w.object || d.obstacles.empty()) return;
    mission::Context c;
    c.home = &d.waypoints.front();
    c.obstacles = &d.obstacles;
    const auto& o = d.obstacles[mission::task_object(w, c)];
    if (!o.id) return;
    w.object = o.id;
    report.info(fmt::format("waypoint {}: {} of obstacle \"{}\" (the nearest)", w.seq, t, *o.id));
}

/// A new way-point: position and altitude required.
rec::Waypoint new_waypoint(const mission::Document& d, const WaypointArgs& a, const char* what) {
    const mission::WaypointChange c = change_of(d, a, what);
    if (!c.lat_rad) throw core::UsageError(fmt::format("{}: give the position (--lat-deg --lon-deg, or --ne-m N E)", what));
    if (!c.alt_m) throw core::UsageError(fmt::format("{}: give the altitude (--alt-m)", what));
    rec::Waypoint w;
    w.lat_rad = *c.lat_rad;
    w.lon_rad = *c.lon_rad;
    w.alt_m = *c.alt_m;
    w.alt_ref = c.alt_ref;
    if (c.task && *c.task != "none") w.task = c.task;
    w.hold_s = c.hold_s;
    w.loiter_turns = c.loiter_turns;
    w.radius_m = c.radius_m;
    w.speed_mps = c.speed_mps;
    w.object = c.object;
    w.standoff_m = c.standoff_m;
    w.capture_interval_s = c.capture_interval_s;
    return w;
}

std::vector<rec::LatLon> polygon_of(const mission::Document& d, const AreaArgs& a, const char* what) {
    if (!a.polygon_deg.empty() && !a.polygon_ne_m.empty()) {
        throw core::UsageError(fmt::format("{}: give --polygon-deg or --polygon-ne-m, not both", what));
    }
    std::vector<rec::LatLon> out;
    const bool ne = !a.polygon_ne_m.empty();
    std::unique_ptr<geo::LocalNed> f;
    if (ne) {
        const rec::Waypoint& h = home_of(d, what);
        f = std::make_unique<geo::LocalNed>(geo::Llh{h.lat_rad, h.lon_rad, 0.0});
    }
    for (const std::string& v : ne ? a.polygon_ne_m : a.polygon_deg) {
        const auto comma = v.find(',');
        double x = 0, y = 0;
        std::size_t used1 = 0, used2 = 0;
        bool ok = comma != std::string::npos;
        if (ok) {
            try {
                x = std::stod(v.substr(0, comma), &used1);
                y = std::stod(v.substr(comma + 1), &used2);
                ok = used1 == comma && used2 == v.size() - comma - 1 && std::isfinite(x) && std::isfinite(y);
            } catch (const std::exception&) {
                ok = false;
            }
        }
        if (!ok) {
            throw core::UsageError(fmt::format("{}: cannot read vertex \"{}\" as {}", what, v, ne ? "NORTH,EAST" : "LAT,LON"));
        }
        if (ne) {
            const geo::Llh p = f->ned_to_llh({x, y, 0.0});
            out.push_back({p.lat_rad, p.lon_rad});
        } else {
            if (std::abs(x) > 90) throw core::UsageError(fmt::format("{}: vertex \"{}\": latitude outside [-90, 90]", what, v));
            out.push_back({deg_to_rad(x), deg_to_rad(y)});
        }
    }
    if (!out.empty() && out.size() < 3) throw core::UsageError(fmt::format("{}: a polygon needs at least 3 vertices, got {}", what, out.size()));
    return out;
}

void check_extent(const AreaArgs& a, const char* what) {
    if (a.bottom_m && a.top_m && *a.top_m < *a.bottom_m) {
        throw core::UsageError(fmt::format("{}: --top-m {} below --bottom-m {}", what, *a.top_m, *a.bottom_m));
    }
}

template <class T>
void check_unique_id(const std::vector<T>& v, const std::string& id, const char* what) {
    for (const auto& x : v) {
        if (x.id && *x.id == id) throw core::UsageError(fmt::format("{} add: id \"{}\" already exists", what, id));
    }
}

rec::Obstacle obstacle_of(const mission::Document& d, const AreaArgs& a) {
    rec::Obstacle o;
    if (!a.id.empty()) {
        check_unique_id(d.obstacles, a.id, "object");
        o.id = a.id;
    }
    check_extent(a, "object add");
    o.bottom_m = a.bottom_m;
    o.top_m = a.top_m;
    o.polygon = polygon_of(d, a, "object add");
    const auto c = position(d, a.lat_deg, a.lon_deg, a.ne_m, "object add");
    if (!o.polygon.empty() == c.has_value()) {
        throw core::UsageError("object add: give a polygon (--polygon-deg/--polygon-ne-m) or a centre "
                               "(--lat-deg --lon-deg or --ne-m) with --radius-m");
    }
    if (c) {
        if (!a.radius_m || !(*a.radius_m > 0)) throw core::UsageError("object add: a point obstacle needs --radius-m > 0");
        o.lat_rad = c->lat_rad;
        o.lon_rad = c->lon_rad;
        o.radius_m = a.radius_m;
    } else if (a.radius_m) {
        throw core::UsageError("object add: --radius-m is for a point obstacle, not a polygon");
    }
    return o;
}

rec::Nofly nofly_of(const mission::Document& d, const AreaArgs& a) {
    rec::Nofly z;
    if (!a.id.empty()) {
        check_unique_id(d.noflies, a.id, "nofly");
        z.id = a.id;
    }
    check_extent(a, "nofly add");
    z.bottom_m = a.bottom_m;
    z.top_m = a.top_m;
    z.polygon = polygon_of(d, a, "nofly add");
    if (!a.box_deg.empty()) {
        if (!z.polygon.empty()) throw core::UsageError("nofly add: give a polygon or --box-deg, not both");
        if (a.box_deg.size() != 4) throw core::UsageError("nofly add: --box-deg takes LAT_MIN LON_MIN LAT_MAX LON_MAX");
        // LON_MIN is the west bound, LON_MAX the east one: LON_MIN > LON_MAX is a box across 180 deg.
        z.lat_min_rad = deg_to_rad(a.box_deg[0]);
        z.lon_min_rad = deg_to_rad(a.box_deg[1]);
        z.lat_max_rad = deg_to_rad(a.box_deg[2]);
        z.lon_max_rad = deg_to_rad(a.box_deg[3]);
        if (const std::string p = mission::box_problem(*mission::nofly_box(z)); !p.empty()) {
            throw core::UsageError("nofly add: --box-deg: " + p);
        }
    } else if (z.polygon.empty()) {
        throw core::UsageError("nofly add: give a polygon (--polygon-deg/--polygon-ne-m) or --box-deg");
    }
    if (a.threat) {
        if (*a.threat < 0) throw core::UsageError(fmt::format("nofly add: --threat {}: must not be negative", *a.threat));
        z.threat = a.threat;
        z.strict = false;
    }
    return z;
}

/// A rally point from rally add: position (typed or metres from home) and altitude required.
rec::Rally rally_of(const mission::Document& d, const MissionEditOptions& o) {
    const auto p = position(d, o.wp.lat_deg, o.wp.lon_deg, o.wp.ne_m, "rally add");
    if (!p) throw core::UsageError("rally add: give the position (--lat-deg --lon-deg, or --ne-m N E)");
    if (!o.wp.alt_m) throw core::UsageError("rally add: give the altitude (--alt-m)");
    if (o.wp.alt_ref) check_alt_ref(*o.wp.alt_ref);
    rec::Rally r;
    r.lat_rad = p->lat_rad;
    r.lon_rad = p->lon_rad;
    r.alt_m = *o.wp.alt_m;
    r.alt_ref = o.wp.alt_ref;
    if (o.rally_name && !o.rally_name->empty()) r.name = o.rally_name;
    return r;
}

/// A temporary file that is removed when it goes out of scope.
struct TempFile {
    std::string path;
    TempFile() {
        const char* dir = std::getenv("TMPDIR");
        path = std::string(dir && *dir ? dir : "/tmp") + "/mission-edit-XXXXXX.jsonl";
        const int fd = ::mkstemps(path.data(), 6);
        if (fd < 0) throw core::CantCreateError(path, fmt::format("cannot create a temporary file: {}", std::strerror(errno)));
        ::close(fd);
    }
    ~TempFile() { ::unlink(path.c_str()); }
    TempFile(const TempFile&) = delete;
    TempFile& operator=(const TempFile&) = delete;
};

/// `text` with every "PATH" or "PATH:LINE" of the temporary file `path` written as "solve": the
/// temporary file's lines are not the user's (inserted way-points are dropped and renumbered).
std::string solve_named(std::string text, const std::string& path) {
    for (std::size_t at = text.find(path); at != std::string::npos; at = text.find(path, at)) {
        std::size_t end = at + path.size();
        if (end < text.size() && text[end] == ':' && end + 1 < text.size() && std::isdigit(static_cast<unsigned char>(text[end + 1]))) {
            ++end;
            while (end < text.size() && std::isdigit(static_cast<unsigned char>(text[end]))) ++end;
        }
        text.replace(at, end - at, "solve");
        at += 5;
    }
    return text;
}

/// Forwards to `to`, naming the temporary input "solve" (solve_named).
class SolveReporter : public core::Reporter {
public:
    SolveReporter(core::Reporter& to, std::string path) : to_(to), path_(std::move(path)) {}
    void warn(const std::string& m) override { to_.warn(solve_named(m, path_)); }
    void info(const std::string& m) override { to_.info(solve_named(m, path_)); }
    void progress(double done, double total, std::string_view unit) override { to_.progress(done, total, unit); }

private:
    core::Reporter& to_;
    std::string path_;
};

/// Runs elos-plan's own code (app::elos_plan, same options and results) on the mission: every leg
/// is planned around the obstacles and strict no-fly zones and the turn way-points are inserted
/// (inserted: true). Way-points inserted by an earlier solve are removed first, so solving again
/// re-plans from the user's way-points. Returns elos_plan's status (1 when a leg failed).
int solve(mission::Document& d, const MissionEditOptions& opt, core::Reporter& report) {
    mission::Document in = d;
    in.waypoints.clear();
    for (const auto& w : d.waypoints) {
        if (!w.inserted.value_or(false)) in.waypoints.push_back(w);
    }
    mission::renumber(in);
    if (in.waypoints.size() < 2) throw core::DataError("mission", "solve: need at least 2 way-points");
    TempFile tin, tout;
    write_path(tin.path, mission_stream(in));
    ElosPlanOptions po = opt.plan;
    po.inputs = {tin.path};
    po.obstacles.clear();
    po.start.clear();
    po.target.clear();
    po.jobs = 1;
    cli::Common c;
    c.output = tout.path;
    SolveReporter named(report, tin.path);
    int status = 0;
    try {
        status = elos_plan(po, c, named);
    } catch (const core::Error& e) {
        // Same status (run.cpp maps it to the exit code), the temporary file's name replaced.
        throw core::Error(e.status(), solve_named(e.where(), tin.path), solve_named(e.message(), tin.path));
    }
    std::vector<std::string> extra;
    mission::Document out = parse_mission_stream(read_path(tout.path), "elos-plan output", &extra);
    std::size_t legs = 0, inserted = 0;
    for (const std::string& l : extra) {
        const rec::Record r = io::from_json(l, "elos-plan output");
        if (const auto* p = std::get_if<rec::Plan>(&r)) {
            ++legs;
            inserted += static_cast<std::size_t>(p->turns.value_or(0));
        }
    }
    report.info(fmt::format("solve: {} leg(s) planned with {}, {} turn way-point(s) inserted", legs, opt.plan.algo, inserted));
    d.waypoints = std::move(out.waypoints);
    return status;
}

std::string list_text(const mission::Document& d, const std::string& format) {
    if (format == "jsonl") {
        rec::Header h;
        h.schema = "ohby/waypoint/1";
        h.producer = fmt::format("mission-edit {}", OHBY_VERSION);
        std::string s = io::to_json(h) + "\n";
        for (const auto& w : d.waypoints) s += io::to_json(w) + "\n";
        for (const auto& r : d.rallies) s += io::to_json(r) + "\n";
        return s;
    }
    if (format == "csv") {
        std::string s = "id,lat_deg,lon_deg,alt_m,alt_ref,task\n";
        for (const auto& w : d.waypoints) {
            s += fmt::format("{},{},{},{},{},{}\n", w.seq, rad_to_deg(w.lat_rad), rad_to_deg(w.lon_rad), w.alt_m,
                             w.alt_ref.value_or("home"), w.task.value_or("none"));
        }
        return s;
    }
    if (format != "table") throw core::UsageError(fmt::format("--format {}: expected table, csv or jsonl", format));
    // Thesis Figure 12: ID, latitude, longitude, altitude, task; and what the altitude is above
    // (home, amsl, ellipsoid: an imported home is often amsl, its items above home).
    std::string s = fmt::format("{:>4}  {:>12}  {:>13}  {:>9}  {:<9}  {}\n", "ID", "Latitude", "Longitude", "Altitude", "Above",
                                "Task");
    for (const auto& w : d.waypoints) {
        // A raw item shows its MAVLink command; a search or locate task its building.
        std::string task = w.task.value_or("none");
        if (task == "mavlink" && w.command) task += fmt::format(" {}", *w.command);
        if (w.object) task += " " + *w.object;
        s += fmt::format("{:>4}  {:>12.7f}  {:>13.7f}  {:>9.2f}  {:<9}  {}\n", w.seq, rad_to_deg(w.lat_rad),
                         rad_to_deg(w.lon_rad), w.alt_m, w.alt_ref.value_or("home"), task);
    }
    if (!d.rallies.empty()) {
        s += fmt::format("\nRally points\n{:>4}  {:>12}  {:>13}  {:>9}  {:<9}  {}\n", "ID", "Latitude", "Longitude", "Altitude",
                         "Above", "Name");
        for (const auto& r : d.rallies) {
            std::string line = fmt::format("{:>4}  {:>12.7f}  {:>13.7f}  {:>9.2f}  {:<9}  {}", r.seq, rad_to_deg(r.lat_rad),
                                           rad_to_deg(r.lon_rad), r.alt_m, r.alt_ref.value_or("home"), r.name.value_or(""));
            line.erase(line.find_last_not_of(' ') + 1);
            s += line + "\n";
        }
    }
    return s;
}

}  // namespace

int mission_edit(const MissionEditOptions& opt, const cli::Common& common, core::Reporter& report) {
    (void)common;
    const std::string& cmd = opt.command;
    const bool creates = cmd == "new" || cmd == "import";
    const bool read_only = cmd == "list" || cmd == "validate" || cmd == "export";

    mission::Document d;
    std::vector<std::string> other;
    std::unique_ptr<MissionFile> file;
    if (!opt.in_place.empty()) {
        file = std::make_unique<MissionFile>(opt.in_place, !read_only && !opt.output_given, creates);
        if (cmd == "new" && file->exists()) {
            throw core::CantCreateError(opt.in_place, "already exists; new does not replace a mission (remove the file first)");
        }
        if (!creates) d = parse_mission_stream(file->contents(), opt.in_place, &other);
    } else if (!creates) {
        d = parse_mission_stream(read_fd(0, "stdin"), "stdin", &other);
    }

    if (!creates && !d.mission && d.waypoints.empty() && d.obstacles.empty() && d.noflies.empty() && d.rallies.empty()) {
        throw core::DataError(opt.in_place.empty() ? "stdin" : opt.in_place,
                              "no mission in the input (start one with new or import)");
    }
    int status = 0;
    std::string text;  // what read-only commands write
    if (cmd == "new") {
        if (!opt.wp.lat_deg || !opt.wp.lon_deg) throw core::UsageError("new: give the home position (--lat-deg --lon-deg)");
        if (!opt.wp.ne_m.empty()) throw core::UsageError("new: --ne-m needs a home to measure from; give --lat-deg --lon-deg");
        rec::Waypoint home = new_waypoint(d, [&] {
            WaypointArgs a = opt.wp;
            if (!a.alt_m) a.alt_m = 0.0;
            return a;
        }(), "new");
        if (opt.envelope_m.empty() || opt.envelope_m.size() > 2) throw core::UsageError("new: --envelope-m takes 1 or 2 values (north east)");
        const double n = opt.envelope_m[0], e = opt.envelope_m.size() == 2 ? opt.envelope_m[1] : n;
        d = mission::make_new(opt.name, home, n, e);
        d.mission->alt_min_m = opt.alt_min_m;
        d.mission->alt_max_m = opt.alt_max_m;
    } else if (cmd == "add") {
        mission::add(d, new_waypoint(d, opt.wp, "add"));
        name_object(d, d.waypoints.back(), report);
    } else if (cmd == "insert") {
        mission::insert(d, opt.at, new_waypoint(d, opt.wp, "insert"));
        name_object(d, d.waypoints[opt.at], report);
    } else if (cmd == "remove") {
        mission::remove(d, opt.index);
    } else if (cmd == "modify") {
        mission::modify(d, opt.index, change_of(d, opt.wp, "modify"));
        name_object(d, d.waypoints[opt.index], report);
    } else if (cmd == "move") {
        mission::move(d, opt.index, opt.to);
    } else if (cmd == "translate") {
        mission::translate(d, opt.north_m, opt.east_m);
    } else if (cmd == "object-add") {
        d.obstacles.push_back(obstacle_of(d, opt.area));
    } else if (cmd == "object-remove") {
        mission::remove_obstacle(d, opt.key);
    } else if (cmd == "nofly-add") {
        d.noflies.push_back(nofly_of(d, opt.area));
    } else if (cmd == "nofly-remove") {
        mission::remove_nofly(d, opt.key);
    } else if (cmd == "rally-add") {
        mission::add_rally(d, rally_of(d, opt));
    } else if (cmd == "rally-remove") {
        mission::remove_rally(d, opt.index);
    } else if (cmd == "search-area") {
        const auto poly = polygon_of(d, opt.area, "search-area");
        if (poly.empty()) throw core::UsageError("search-area: give the area (--polygon-deg or --polygon-ne-m)");
        if (!opt.wp.alt_m) throw core::UsageError("search-area: give the survey altitude (--alt-m)");
        auto wps = mission::lawnmower(poly, opt.spacing_m, deg_to_rad(opt.heading_deg), *opt.wp.alt_m);
        if (wps.empty()) throw core::UsageError("search-area: the area produced no tracks");
        std::size_t at = opt.at == 0 ? d.waypoints.size() : opt.at;
        if (d.waypoints.empty()) throw core::DataError("mission", "search-area: no way-point 0 (home)");
        for (auto& w : wps) {
            if (opt.wp.speed_mps) w.speed_mps = opt.wp.speed_mps;
            mission::insert(d, at++, w);
        }
        report.info(fmt::format("search-area: {} way-points", wps.size()));
    } else if (cmd == "solve") {
        status = solve(d, opt, report);
    } else if (cmd == "list") {
        text = list_text(d, opt.format.empty() ? "table" : opt.format);
    } else if (cmd == "validate") {
        mission::ValidateOptions vo;
        vo.alt_min_m = opt.alt_min_m;
        vo.alt_max_m = opt.alt_max_m;
        vo.speed_mps = opt.speed_mps;
        vo.endurance_s = opt.endurance_s;
        vo.clearance_m = opt.plan.clearance_m;
        const mission::Validation v = mission::validate(d, vo);
        for (const auto& f : v.findings) text += fmt::format("{}: {}\n", f.where, f.what);
        text += fmt::format("{} way-points, {:.1f} m, expected flight time {:.0f} s at {} m/s{}: {}\n", d.waypoints.size(),
                            v.distance_m, v.time_s, opt.speed_mps,
                            opt.endurance_s ? fmt::format(" (endurance {} s)", *opt.endurance_s) : std::string(),
                            v.findings.empty() ? "valid" : fmt::format("{} finding(s)", v.findings.size()));
        status = v.findings.empty() ? 0 : 1;
    } else if (cmd == "export") {
        const mission::Interchange f = !opt.format.empty() ? mission::parse_interchange(opt.format)
                                       : opt.output != "-" ? mission::interchange_for_path(opt.output)
                                                           : throw core::UsageError("export: give --format (thesis, plan, wpl, geojson) or -o FILE.ext");
        std::vector<std::string> warnings;
        text = mission::export_mission(d, f, &warnings);
        for (const auto& w : warnings) report.warn("export: " + w);
        if (!other.empty()) report.warn(fmt::format("export: {} record(s) that are not part of a mission not exported", other.size()));
    } else if (cmd == "import") {
        const std::string src = opt.file.empty() ? "-" : opt.file;
        const std::string in = read_path(src);
        const mission::Interchange f = !opt.format.empty() ? mission::parse_interchange(opt.format) : mission::detect_interchange(in);
        mission::ImportOptions io;
        io.name = opt.name == "mission" ? std::string() : opt.name;
        io.skip_unsupported = opt.skip_unsupported;
        mission::Imported im = mission::import_mission(in, f, src == "-" ? "stdin" : src, io);
        for (const auto& w : im.warnings) report.warn(w);
        d = std::move(im.doc);
        // Formats without an envelope get the default one, centred on home.
        if (d.mission && !d.mission->lat_min_rad && !d.waypoints.empty()) {
            const double n = opt.envelope_m.at(0), e = opt.envelope_m.size() == 2 ? opt.envelope_m[1] : n;
            mission::set_envelope(*d.mission, d.waypoints[0].lat_rad, d.waypoints[0].lon_rad, n, e);
        }
    } else {
        throw core::UsageError(fmt::format("unknown subcommand \"{}\"", cmd));
    }

    if (read_only) {
        write_path(opt.output, text);
        return status;
    }
    const std::string bytes = mission_stream(d, other);
    // -i FILE alone: the edit goes back to FILE; with -o it goes there and FILE stays as it was.
    if (file && !opt.output_given) file->replace(bytes);
    else write_path(opt.output, bytes);
    return status;
}

}  // namespace ohby::app
