// elos-plan: missions in, missions with inserted turn way-points and plan records out; bench subcommand.
#include "ohby/app/elos_plan.hpp"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <exception>
#include <mutex>
#include <optional>
#include <thread>

#include <fmt/format.h>

#include "ohby/app/streams.hpp"
#include "ohby/core/error.hpp"
#include "ohby/core/units.hpp"
#include "ohby/geo/longitude.hpp"
#include "ohby/geo/wgs84.hpp"
#include "ohby/mission/mission.hpp"
#include "ohby/plan/bench.hpp"
#include "ohby/plan/clearance.hpp"
#include "ohby/plan/env.hpp"
#include "ohby/plan/geojson.hpp"
#include "ohby/plan/movingai.hpp"
#include "ohby/plan/path.hpp"
#include "ohby/plan/planner.hpp"
#include "ohby/plan/route.hpp"

namespace ohby::app {

namespace {

using plan::Shape;

/// A record as read, kept with its input line so that unchanged records pass through exactly.
struct Item {
    rec::Record r;
    std::string line;        ///< empty for a record made here
    io::Format format = io::Format::jsonl;
};

struct MissionIn {
    std::vector<Item> items;     ///< every record of the mission in input order
    std::vector<Shape> shapes;   ///< from obstacle and nofly records of the mission
    const std::vector<Shape>* shared = nullptr;  ///< records before the first mission of the input
    std::optional<rec::Mission> mission;
    std::string where;           ///< "file:line" of the mission record (or first way-point)
};

struct MissionOut {
    std::vector<Item> items;
    std::vector<std::string> warnings;
    std::size_t failed_legs = 0;
    std::exception_ptr error;
};

std::string quoted_id(const std::optional<std::string>& id) { return id ? fmt::format(" \"{}\"", *id) : std::string(); }

Shape shape_of(const rec::Obstacle& o, const std::string& where) {
    Shape s;
    s.where = where + ": obstacle" + quoted_id(o.id);
    if (!o.polygon.empty()) {
        if (o.polygon.size() < 3)
            throw core::DataError(s.where, fmt::format("polygon with {} vertices (need 3 or more)", o.polygon.size()));
        std::vector<plan::GeoPoint> ring;
        for (const auto& v : o.polygon) ring.push_back({v.lat_rad, v.lon_rad});
        s.polygons.push_back(std::move(ring));
    }
    if (o.lat_rad || o.lon_rad || o.radius_m) {
        if (!o.lat_rad || !o.lon_rad || !o.radius_m)
            throw core::DataError(s.where, "a point obstacle needs lat_deg, lon_deg and radius_m");
        s.centre = plan::GeoPoint{*o.lat_rad, *o.lon_rad};
        s.radius_m = *o.radius_m;
    }
    if (s.polygons.empty() && !s.centre) throw core::DataError(s.where, "neither polygon_deg nor lat_deg/lon_deg/radius_m");
    if (o.bottom_m) s.bottom_m = *o.bottom_m;
    if (o.top_m) s.top_m = *o.top_m;
    return s;
}

Shape shape_of(const rec::Nofly& z, const std::string& where) {
    Shape s;
    s.kind = Shape::Kind::nofly;
    s.where = where + ": nofly" + quoted_id(z.id);
    if (!z.polygon.empty()) {
        if (z.polygon.size() < 3)
            throw core::DataError(s.where, fmt::format("polygon with {} vertices (need 3 or more)", z.polygon.size()));
        std::vector<plan::GeoPoint> ring;
        for (const auto& v : z.polygon) ring.push_back({v.lat_rad, v.lon_rad});
        s.polygons.push_back(std::move(ring));
    } else if (const auto box = mission::nofly_box(z)) {
        // lon_min is the west bound: lon_min > lon_max is a box across 180 deg (geo/longitude.hpp).
        if (const std::string p = mission::box_problem(*box); !p.empty()) throw core::DataError(s.where, "box: " + p);
        std::vector<plan::GeoPoint> ring;
        for (const auto& v : mission::box_corners(*box)) ring.push_back({v.lat_rad, v.lon_rad});
        s.polygons.push_back(std::move(ring));
    } else {
        throw core::DataError(s.where, "neither polygon_deg nor a complete lat/lon min/max box");
    }
    if (z.bottom_m) s.bottom_m = *z.bottom_m;
    if (z.top_m) s.top_m = *z.top_m;
    s.strict = z.strict.value_or(true);
    if (!s.strict && !z.threat) throw core::DataError(s.where, "a zone with strict false needs a threat");
    s.threat = z.threat.value_or(0.0);
    if (!(s.threat >= 0.0)) throw core::DataError(s.where, fmt::format("threat {} is negative", s.threat));
    return s;
}

bool has_extension(const std::string& path, const char* ext) {
    const std::string e(ext);
    return path.size() >= e.size() && std::equal(e.rbegin(), e.rend(), path.rbegin(),
                                                 [](char a, char b) { return a == char(std::tolower(static_cast<unsigned char>(b))); });
}

std::vector<Shape> load_obstacle_file(const std::string& path, const cli::Common& common, core::Reporter& report) {
    if (has_extension(path, ".geojson")) return plan::load_geojson(path);
    cli::Common c;
    c.keep_going = common.keep_going;
    Input in = open_input(path, c, report);
    std::vector<Shape> shapes;
    std::size_t other = 0;
    rec::Record r;
    while (in.reader->next(r)) {
        if (auto* o = std::get_if<rec::Obstacle>(&r)) shapes.push_back(shape_of(*o, in.reader->where()));
        else if (auto* z = std::get_if<rec::Nofly>(&r)) shapes.push_back(shape_of(*z, in.reader->where()));
        else ++other;
    }
    if (other > 0) report.warn(fmt::format("{}: {} record(s) that are not obstacle or nofly ignored", path, other));
    return shapes;
}

class Planning {
public:
    Planning(const ElosPlanOptions& opt, const std::vector<Shape>& file_shapes)
        : opt_(opt), file_shapes_(file_shapes), algo_(plan::parse_algorithm(opt.algo)) {
    }

    /// Plans one mission with `planner` (one per thread).
    MissionOut run(MissionIn& m, plan::Planner& planner) const {
        MissionOut out;
        try {
            plan_mission(m, planner, out);
        } catch (...) {
            out.error = std::current_exception();
        }
        return out;
    }

    plan::Algorithm algorithm() const { return algo_; }

private:
    plan::EnvSpec spec_for(const MissionIn& m, const std::vector<const rec::Waypoint*>& wps) const {
        plan::EnvSpec s;
        if (!opt_.bounds_deg.empty()) {
            s.lat_min_rad = core::deg2rad(opt_.bounds_deg[0]);
            s.lon_min_rad = core::deg2rad(opt_.bounds_deg[1]);
            s.lat_max_rad = core::deg2rad(opt_.bounds_deg[2]);
            s.lon_max_rad = core::deg2rad(opt_.bounds_deg[3]);
        } else if (m.mission && m.mission->lat_min_rad && m.mission->lat_max_rad && m.mission->lon_min_rad &&
                   m.mission->lon_max_rad) {
            s.lat_min_rad = *m.mission->lat_min_rad;
            s.lat_max_rad = *m.mission->lat_max_rad;
            s.lon_min_rad = *m.mission->lon_min_rad;
            s.lon_max_rad = *m.mission->lon_max_rad;
        } else {
            // No envelope: the way-points' bounding box grown by margin_m (its longitudes through
            // geo::LonExtent, so way-points either side of 180 deg give a narrow box across it).
            double lat0 = 1e9, lat1 = -1e9;
            geo::LonExtent lons;
            for (const auto* w : wps) {
                lat0 = std::min(lat0, w->lat_rad);
                lat1 = std::max(lat1, w->lat_rad);
                lons.add(w->lon_rad);
            }
            const geo::LonInterval lon = lons.interval();
            const double lon0 = lon.west_rad(), lon1 = lon.east_rad();
            const double lat_c = 0.5 * (lat0 + lat1);
            const double dlat = opt_.margin_m / geo::meridian_radius_m(lat_c);
            const double dlon = opt_.margin_m / (geo::transverse_radius_m(lat_c) * std::max(std::cos(lat_c), 1e-6));
            s.lat_min_rad = std::max(lat0 - dlat, -0.5 * M_PI);
            s.lat_max_rad = std::min(lat1 + dlat, 0.5 * M_PI);
            s.lon_min_rad = lon0 - dlon;
            s.lon_max_rad = lon1 + dlon;
        }
        s.dims = opt_.dim;
        s.cell_m = opt_.cell_m;
        s.layer_m = opt_.layer_m;
        s.floor_m = opt_.floor_m;
        s.ceiling_m = opt_.ceiling_m;
        s.clearance_m = opt_.clearance_m;
        s.horizontal_margin_m = plan::clearance_margin_m;
        s.block_outside_envelope = true;
        s.max_cells = opt_.max_cells;
        if (m.mission) {
            // The limits in the mission's alt_ref, the grid's altitudes above home.
            const std::string what = m.where + ": mission";
            if (m.mission->alt_min_m) s.alt_min_m = mission::above_home_m(*m.mission->alt_min_m, m.mission->alt_ref, *wps[0], what);
            if (m.mission->alt_max_m) s.alt_max_m = mission::above_home_m(*m.mission->alt_max_m, m.mission->alt_ref, *wps[0], what);
        }
        // Home and landings may lie below alt_min: their columns are the way up and down.
        for (std::size_t k = 0; k < wps.size(); ++k) {
            if (k == 0 || wps[k]->task.value_or("") == "land") s.ground_columns.push_back({wps[k]->lat_rad, wps[k]->lon_rad});
        }
        return s;
    }

    void plan_mission(MissionIn& m, plan::Planner& planner, MissionOut& out) const {
        const std::string mname = m.mission ? fmt::format("mission \"{}\"", m.mission->name) : std::string("mission");
        std::vector<const rec::Waypoint*> wps;
        for (const Item& it : m.items)
            if (auto* w = std::get_if<rec::Waypoint>(&it.r)) wps.push_back(w);

        std::vector<Item> new_wps;
        std::vector<Item> plans;
        if (wps.size() >= 2) {
            std::vector<Shape> shapes = file_shapes_;
            if (m.shared) shapes.insert(shapes.end(), m.shared->begin(), m.shared->end());
            shapes.insert(shapes.end(), m.shapes.begin(), m.shapes.end());
            plan::EnvSpec spec;
            std::optional<plan::Environment> env;
            std::vector<double> rel_m;
            try {
                spec = spec_for(m, wps);
                // Altitudes above home (the layers', floor's and obstacles' reference): an amsl or
                // ellipsoid way-point through home's own altitude in that reference (mission::above_home_m).
                for (const auto* w : wps) {
                    rel_m.push_back(mission::above_home_m(w->alt_m, w->alt_ref, *wps[0],
                                                          fmt::format("{}: {}: waypoint {}", m.where, mname, w->seq)));
                }
                for (std::size_t k = 0; k < wps.size(); ++k) spec.keep_free.push_back({{wps[k]->lat_rad, wps[k]->lon_rad}, rel_m[k]});
                env.emplace(plan::build_environment(spec, shapes));
            } catch (const core::UsageError& e) {
                throw core::UsageError(m.where, mname + ": " + e.what());
            }
            const plan::GeoGrid& geo = env->geo;
            const plan::Grid& grid = env->grid;
            bool table_limit_said = false;
            std::int64_t seq = 0;
            auto push_wp = [&](rec::Waypoint w) {
                w.seq = seq++;
                new_wps.push_back(Item{std::move(w), {}, io::Format::jsonl});
            };
            // The segment tests in the tangent plane at home, as mission-edit validate's.
            const plan::Airspace air(geo::LocalNed({wps[0]->lat_rad, wps[0]->lon_rad, 0.0}), shapes, spec);
            plan::RouteOptions ropt;
            ropt.smooth = opt_.smooth;
            ropt.elos_weight = opt_.weight;
            ropt.alt_min_m = spec.alt_min_m;
            ropt.alt_max_m = spec.alt_max_m;
            if (m.mission) ropt.envelope = mission::envelope_box(*m.mission);
            push_wp(*wps[0]);
            for (std::size_t k = 0; k + 1 < wps.size(); ++k) {
                const rec::Waypoint& a = *wps[k];
                const rec::Waypoint& b = *wps[k + 1];
                const std::int64_t from_seq = seq - 1;
                const plan::RoutePoint ra{{a.lat_rad, a.lon_rad}, rel_m[k]}, rb{{b.lat_rad, b.lon_rad}, rel_m[k + 1]};
                const plan::Route route = plan::route_leg(planner, *env, air, ra, rb, ropt);
                // Over the jump tables' memory cap (3D JPS, Theta*) the planner is slower, never
                // worse: said once per mission rather than left silent (issue 21).
                if (!route.table_limit.empty() && !table_limit_said) {
                    out.warnings.push_back(
                        fmt::format("{}: {}: {} (slower planning, same paths)", m.where, mname, route.table_limit));
                    table_limit_said = true;
                }
                const plan::PlanResult& r = route.grid;
                std::string why = route.problem;
                if (route.problem_shape)
                    why += fmt::format(" of {}; a smaller --cell-m may help", shapes[*route.problem_shape].where);
                if (r.status == plan::PlanStatus::invalid_endpoint) {
                    const auto ca = geo.cell_of(ra.at, ra.alt_m);
                    why = !ca || !geo.cell_of(rb.at, rb.alt_m)
                              ? fmt::format("way-point {} is outside the grid", (!ca ? a : b).seq)
                              : fmt::format("way-point {} lies in a blocked cell{}", (grid.blocked(*ca) ? a : b).seq,
                                            opt_.dim == 2 ? ": in 2D an obstacle reaching into the band blocks its whole "
                                                            "column; try --dim 3"
                                                          : "");
                }
                rec::Plan p;
                p.algo = route.direct ? "direct" : plan::to_string(r.algorithm);
                p.status = plan::wire_status(r.status);
                p.expanded = std::int64_t(r.expanded);
                p.time_s = r.time_s;
                std::int64_t inserted = 0;
                if (route.ok()) {
                    // Written in the alt_ref of the way-point they lead to (home's altitude in it
                    // added back): the turns of the first leg are not in home's own AMSL, which a
                    // .plan import gives home while its items are relative to home.
                    const double b_ref_m = *mission::home_alt_in_m(b.alt_ref, *wps[0]);
                    for (const plan::RoutePoint& t : route.inserted) {
                        rec::Waypoint w;
                        w.lat_rad = t.at.lat_rad;
                        w.lon_rad = t.at.lon_rad;
                        w.alt_m = t.alt_m + b_ref_m;
                        w.alt_ref = b.alt_ref;
                        w.speed_mps = b.speed_mps;
                        w.inserted = true;
                        push_wp(std::move(w));
                        ++inserted;
                    }
                    p.length_m = route.length_m;
                    p.cost = route.cost;
                } else {
                    ++out.failed_legs;
                    out.warnings.push_back(fmt::format("{}: {}: leg from way-point {} to {}: {} {}{}", m.where, mname, a.seq,
                                                       b.seq, plan::to_string(r.algorithm), plan::wire_status(r.status),
                                                       why.empty() ? "" : " (" + why + ")"));
                }
                push_wp(b);
                p.from_seq = from_seq;
                p.to_seq = seq - 1;
                p.turns = inserted;
                plans.push_back(Item{std::move(p), {}, io::Format::jsonl});
            }
        } else if (wps.size() == 1) {
            rec::Waypoint w = *wps[0];
            w.seq = 0;
            new_wps.push_back(Item{std::move(w), {}, io::Format::jsonl});
        }

        // The mission's records in order; the way-points (with the inserted ones) and the plan
        // records at the place of the first way-point.
        bool placed = false;
        for (Item& it : m.items) {
            if (std::holds_alternative<rec::Waypoint>(it.r)) {
                if (placed) continue;
                placed = true;
                for (Item& w : new_wps) out.items.push_back(std::move(w));
                for (Item& p : plans) out.items.push_back(std::move(p));
                continue;
            }
            out.items.push_back(std::move(it));
        }
    }

    const ElosPlanOptions& opt_;
    const std::vector<Shape>& file_shapes_;
    plan::Algorithm algo_;
};

/// Reads every input into missions; shared obstacles of each input are kept in `shared`.
std::vector<MissionIn> read_missions(const std::vector<std::string>& paths, const cli::Common& common,
                                     core::Reporter& report, std::vector<std::unique_ptr<std::vector<Shape>>>& shared,
                                     std::vector<Item>& prologue, std::size_t& skipped, std::optional<std::string>& time) {
    std::vector<MissionIn> missions;
    for (const std::string& path : paths) {
        Input in = open_input(path, common, report);
        shared.push_back(std::make_unique<std::vector<Shape>>());
        std::vector<Shape>* shared_here = shared.back().get();
        MissionIn* cur = nullptr;
        rec::Record r;
        while (in.reader->next(r)) {
            if (!time && in.reader->has_header()) time = in.reader->header().time;
            const std::string where = in.reader->where();
            Item it{r, std::string(in.reader->line()), in.reader->format()};
            if (auto* m = std::get_if<rec::Mission>(&r)) {
                missions.emplace_back();
                cur = &missions.back();
                cur->mission = *m;
                cur->where = where;
                cur->shared = shared_here;
                cur->items.push_back(std::move(it));
                continue;
            }
            if (!cur && std::holds_alternative<rec::Waypoint>(r)) {
                // Way-points before any mission record: a mission without a mission record.
                missions.emplace_back();
                cur = &missions.back();
                cur->where = where;
                cur->shared = shared_here;
            }
            if (auto* o = std::get_if<rec::Obstacle>(&r)) (cur ? cur->shapes : *shared_here).push_back(shape_of(*o, where));
            else if (auto* z = std::get_if<rec::Nofly>(&r)) (cur ? cur->shapes : *shared_here).push_back(shape_of(*z, where));
            if (cur) cur->items.push_back(std::move(it));
            else prologue.push_back(std::move(it));
        }
        skipped += in.reader->skipped();
    }
    return missions;
}

MissionIn mission_from_options(const ElosPlanOptions& opt) {
    if (opt.start.size() < 2 || opt.start.size() > 3 || opt.target.size() < 2 || opt.target.size() > 3)
        throw core::UsageError("--start and --target take lat,lon[,alt]");
    MissionIn m;
    m.where = "options";
    rec::Mission mission;
    mission.name = "elos-plan";
    if (!opt.bounds_deg.empty()) {
        mission.lat_min_rad = core::deg2rad(opt.bounds_deg[0]);
        mission.lon_min_rad = core::deg2rad(opt.bounds_deg[1]);
        mission.lat_max_rad = core::deg2rad(opt.bounds_deg[2]);
        mission.lon_max_rad = core::deg2rad(opt.bounds_deg[3]);
    }
    m.mission = mission;
    m.items.push_back(Item{mission, {}, io::Format::jsonl});
    std::int64_t seq = 0;
    for (const auto* p : {&opt.start, &opt.target}) {
        const std::vector<double>& v = *p;
        const char* opt_name = p == &opt.start ? "--start" : "--target";
        if (!(v[0] >= -90.0 && v[0] <= 90.0)) throw core::UsageError(fmt::format("{}: latitude {} outside [-90, 90]", opt_name, v[0]));
        if (!(v[1] >= -360.0 && v[1] <= 360.0)) {  // as the readers' longitudes (geo/longitude.hpp)
            throw core::UsageError(fmt::format("{}: longitude {} outside [-360, 360]", opt_name, v[1]));
        }
        rec::Waypoint w;
        w.seq = seq++;
        w.lat_rad = core::deg2rad(v[0]);
        w.lon_rad = core::deg2rad(v[1]);
        // Default altitude: the start's for the target, the middle of floor..ceiling for the start.
        const double default_alt_m =
            p == &opt.target && opt.start.size() == 3 ? opt.start[2] : 0.5 * (opt.floor_m + opt.ceiling_m);
        w.alt_m = v.size() == 3 ? v[2] : default_alt_m;
        m.items.push_back(Item{w, {}, io::Format::jsonl});
    }
    return m;
}

void emit(io::RecordWriter& w, const Item& it) {
    if (it.line.empty()) w.write(it.r);
    else w.pass_line(it.line, it.format, it.r);
}

}  // namespace

int elos_plan(const ElosPlanOptions& opt, const cli::Common& common, core::Reporter& report) {
    if (!opt.bounds_deg.empty() && opt.bounds_deg.size() != 4)
        throw core::UsageError("--bounds takes LAT_MIN,LON_MIN,LAT_MAX,LON_MAX");
    if (opt.dim != 2 && opt.dim != 3) throw core::UsageError(fmt::format("--dim {} is not 2 or 3", opt.dim));
    if (opt.jobs < 1) throw core::UsageError(fmt::format("--jobs {} is not positive", opt.jobs));
    const plan::Algorithm algo = plan::parse_algorithm(opt.algo);
    if (io::format_for_path(common.output, io::parse_format(common.out_format)) == io::Format::csv)
        throw core::UsageError("the output holds several record types (mission, waypoint, plan, ...): "
                               "CSV cannot carry them, use JSONL");

    std::vector<Shape> file_shapes;
    for (const std::string& f : opt.obstacles) {
        std::vector<Shape> s = load_obstacle_file(f, common, report);
        file_shapes.insert(file_shapes.end(), s.begin(), s.end());
    }

    std::vector<std::unique_ptr<std::vector<Shape>>> shared;
    std::vector<Item> prologue;
    std::size_t skipped = 0;
    std::optional<std::string> time;
    std::vector<MissionIn> missions;
    if (!opt.start.empty() || !opt.target.empty()) {
        missions.push_back(mission_from_options(opt));
    } else {
        const std::vector<std::string> inputs = opt.inputs.empty() ? std::vector<std::string>{common.input} : opt.inputs;
        missions = read_missions(inputs, common, report, shared, prologue, skipped, time);
    }

    Output out = open_output(common, "elos-plan", "mission");
    out.writer->header().time = time;
    for (const Item& it : prologue) emit(*out.writer, it);

    const Planning planning(opt, file_shapes);
    const std::size_t n = missions.size();
    std::vector<MissionOut> results(n);
    std::vector<char> done(n, 0);
    std::mutex mu;
    std::condition_variable cv;
    std::atomic<std::size_t> next{0};
    std::atomic<bool> stop{false};
    auto worker = [&] {
        auto planner = plan::make_planner(algo);
        for (;;) {
            const std::size_t k = next++;
            if (k >= n || stop) return;
            MissionOut r = planning.run(missions[k], *planner);
            std::lock_guard<std::mutex> lock(mu);
            results[k] = std::move(r);
            done[k] = 1;
            cv.notify_all();
        }
    };
    std::vector<std::thread> threads;
    const int jobs = int(std::min<std::size_t>(std::size_t(opt.jobs), std::max<std::size_t>(n, 1)));
    if (jobs > 1)
        for (int j = 0; j < jobs; ++j) threads.emplace_back(worker);
    auto join = [&] {
        stop = true;
        for (auto& t : threads)
            if (t.joinable()) t.join();
    };

    std::size_t failed = 0;
    try {
        std::unique_ptr<plan::Planner> planner = jobs > 1 ? nullptr : plan::make_planner(algo);
        for (std::size_t k = 0; k < n; ++k) {
            MissionOut r;
            if (jobs > 1) {
                std::unique_lock<std::mutex> lock(mu);
                cv.wait(lock, [&] { return done[k] != 0; });
                r = std::move(results[k]);
            } else {
                r = planning.run(missions[k], *planner);
            }
            for (const std::string& w : r.warnings) report.warn(w);
            if (r.error) std::rethrow_exception(r.error);
            for (const Item& it : r.items) emit(*out.writer, it);
            failed += r.failed_legs;
            std::vector<Item>().swap(missions[k].items);  // free what was written
            report.progress(double(k + 1), double(n), "missions");
        }
    } catch (...) {
        join();
        throw;
    }
    join();
    out.writer->finish();
    out.out->close();
    if (skipped > 0) report.warn(fmt::format("{} record(s) skipped", skipped));
    if (failed > 0) report.warn(fmt::format("{} leg(s) not planned", failed));
    return failed > 0 || skipped > 0 ? 1 : 0;
}

}  // namespace ohby::app
