// nav-sim: simulate a flight from a motion profile or a mission; write truth, IMU, GPS, mag and baro records.
#include "ohby/app/nav_sim.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <deque>
#include <memory>

#include <fmt/format.h>

#include "ohby/app/streams.hpp"
#include "ohby/core/error.hpp"
#include "ohby/core/units.hpp"
#include "ohby/mission/formats.hpp"
#include "ohby/mission/mavlink.hpp"
#include "ohby/sim/aiding.hpp"
#include "ohby/sim/random.hpp"
#include "ohby/sim/truth.hpp"

namespace ohby::app {

sim::Segment to_sim_segment(const rec::Segment& r, const std::string& where) {
    sim::Segment s;
    s.kind = r.kind;
    s.duration_s = r.duration_s;
    s.transition_s = r.transition_s;
    s.speed_mps = r.speed_mps;
    s.vd_mps = r.vd_mps;
    s.yaw_rate_radps = r.yaw_rate_radps;
    s.turn_rad = r.turn_rad;
    s.radius_m = r.radius_m;
    s.roll_rad = r.roll_rad;
    s.to_h_m = r.to_h_m;
    s.t_s = r.t_s;
    s.lat_rad = r.lat_rad;
    s.lon_rad = r.lon_rad;
    s.h_m = r.h_m;
    s.yaw_rad = r.yaw_rad;
    s.where = where;
    return s;
}

std::vector<double> parse_times(const std::string& text, const std::string& option, bool allow_three) {
    std::vector<double> v;
    std::size_t pos = 0;
    for (;;) {
        const std::size_t colon = text.find(':', pos);
        const std::string part = text.substr(pos, colon == std::string::npos ? std::string::npos : colon - pos);
        double x = 0.0;
        const auto r = std::from_chars(part.data(), part.data() + part.size(), x);
        if (part.empty() || r.ec != std::errc() || r.ptr != part.data() + part.size() || !std::isfinite(x)) {
            throw core::UsageError(fmt::format("{}: cannot read \"{}\" as a number in \"{}\"", option, part, text));
        }
        v.push_back(x);
        if (colon == std::string::npos) break;
        pos = colon + 1;
    }
    if (v.size() != 2 && !(allow_three && v.size() == 3)) {
        throw core::UsageError(fmt::format("{}: \"{}\" is not {}", option, text, allow_three ? "A:B or A:B:C" : "START:END"));
    }
    return v;
}

namespace {

/// The points of a task that mission::waypoint_items expands into a sequence (search_building,
/// locate_window) or keeps raw (mavlink): its NAV items, as uav-sim flies them (a way-point, a
/// hold, the orbit of NAV_LOITER_TURNS round its centre); the camera and other DO_* items do not
/// move the vehicle.
void expanded_points(const rec::Waypoint& w, const mission::Context& c, const sim::MissionPoint& base,
                     std::vector<sim::MissionPoint>& points, double home_h_m, const NavSimOptions& opt, core::Reporter& report) {
    // Round an orbit's corners (points at most 45 deg apart on a radius of standoff_m or more) a
    // fly-by turn must fit within the standoff: at most the speed whose turn radius is standoff_m
    // at the mission's bank (v^2 = r g tan(bank)) or turn rate (v = r w).
    const double standoff_m = w.standoff_m.value_or(mission::default_standoff_m);
    const double leg_mps = base.speed_mps > 0.0 ? base.speed_mps : opt.mission.speed_mps;
    const double orbit_mps = std::min(leg_mps, opt.mission.turn_rate_radps > 0.0
                                                   ? standoff_m * opt.mission.turn_rate_radps
                                                   : std::sqrt(standoff_m * core::g0_mps2 * std::tan(opt.mission.bank_rad)));
    bool orbiting = false;  // between IMAGE_START_CAPTURE (until stopped) and IMAGE_STOP_CAPTURE
    for (const mission::MavItem& it : mission::waypoint_items(w, c)) {
        if (it.command == mission::mav::image_start_capture && it.p[2] == 0) orbiting = true;
        if (it.command == mission::mav::image_stop_capture) orbiting = false;
        if (!mission::mav::nav_command(it.command)) {
            if (it.command == mission::mav::do_jump) report.warn(fmt::format("{}: DO_JUMP not followed by nav-sim", base.where));
            continue;
        }
        sim::MissionPoint p = base;
        p.hold_s = 0.0;
        if (orbiting && it.command == mission::mav::nav_waypoint) p.speed_mps = orbit_mps;
        if (w.task.value_or("") == "mavlink") {
            // A raw NAV item: to where it is placed (mission::waypoints_from_items), held for a
            // NAV_WAYPOINT's or NAV_LOITER_TIME's param1; a NAV_LOITER_TURNS circles as below.
            if (it.command == mission::mav::nav_waypoint || it.command == mission::mav::nav_loiter_time)
                p.hold_s = std::isnan(it.p[0]) ? 0.0 : std::max(0.0, it.p[0]);
        } else {
            p.llh.lat_rad = mission::deg_to_rad(it.lat_deg);
            p.llh.lon_rad = mission::deg_to_rad(it.lon_deg);
            p.llh.h_m = it.frame == mission::mav::frame_global ? it.alt_m + opt.geoid_height_m : home_h_m + it.alt_m;
            if (it.command == mission::mav::nav_loiter_time) p.hold_s = it.p[0];
        }
        if (it.command == mission::mav::nav_loiter_turns && !std::isnan(it.p[0]) && !std::isnan(it.p[2])) {
            p.loiter_turns = it.p[0];
            p.loiter_radius_m = std::abs(it.p[2]);
            p.counter_clockwise = it.p[2] < 0.0;  // ArduPilot and PX4: a negative radius turns anticlockwise
            p.orbit_only = true;
        }
        points.push_back(p);
    }
}

/// The profile or mission of the input, as a Motion.
sim::Motion read_motion(const NavSimOptions& opt, const cli::Common& common, core::Reporter& report) {
    Input in = open_input(common.input, common, report);
    std::vector<sim::Segment> segments;
    std::vector<rec::Waypoint> wps;
    std::vector<std::string> wheres;
    std::vector<rec::Obstacle> obstacles;
    std::string first_where;
    std::int64_t last_seq = -1;
    std::vector<std::pair<std::string, std::size_t>> unused;  ///< records of other types, by type
    rec::Record r;
    while (in.reader->next(r)) {
        const std::string where = in.reader->where();
        if (first_where.empty()) first_where = where;
        if (const auto* s = std::get_if<rec::Segment>(&r)) {
            if (!wps.empty()) throw core::DataError(where, "a segment record in a mission (waypoint records)");
            segments.push_back(to_sim_segment(*s, where));
        } else if (const auto* w = std::get_if<rec::Waypoint>(&r)) {
            if (!segments.empty()) throw core::DataError(where, "a waypoint record in a motion profile (segment records)");
            if (w->seq <= last_seq) {
                throw core::DataError(where, fmt::format("field \"seq\": {} does not follow {}", w->seq, last_seq));
            }
            last_seq = w->seq;
            wps.push_back(*w);
            wheres.push_back(where);
        } else if (const auto* o = std::get_if<rec::Obstacle>(&r)) {
            obstacles.push_back(*o);  // the buildings of search_building and locate_window
        } else if (!std::holds_alternative<rec::Mission>(r)) {
            // A mission file holds more than the route (no-fly zones, rally points, ...): what does
            // not move the vehicle is counted and named once.
            const std::string_view type = rec::type_name(r);
            auto it = std::find_if(unused.begin(), unused.end(), [&](const auto& u) { return u.first == type; });
            if (it == unused.end()) {
                unused.emplace_back(std::string(type), 1);
            } else {
                ++it->second;
            }
        }
    }
    if (!unused.empty()) {
        std::string list;
        for (const auto& [type, n] : unused) list += fmt::format("{}{} {}", list.empty() ? "" : ", ", n, type);
        report.warn(fmt::format("{}: not used for the motion: {} record(s) (only segment and waypoint records move "
                                "the vehicle; obstacles are the buildings of search tasks)",
                                in.lines->name() == "-" ? "stdin" : in.lines->name(), list));
    }
    std::vector<sim::MissionPoint> points;
    double home_h_m = opt.home_h_m;  ///< ellipsoidal height of home, for alt_ref home [m]
    mission::Context ctx;
    if (!wps.empty() && wps.front().seq == 0) ctx.home = &wps.front();
    ctx.obstacles = &obstacles;
    for (std::size_t i = 0; i < wps.size(); ++i) {
        const rec::Waypoint* w = &wps[i];
        const std::string& where = wheres[i];
        sim::MissionPoint p;
        p.llh = {w->lat_rad, w->lon_rad, w->alt_m};
        const std::string ref = w->alt_ref.value_or("home");
        if (ref == "home") p.llh.h_m = home_h_m + w->alt_m;
        if (ref == "amsl") p.llh.h_m = w->alt_m + opt.geoid_height_m;
        if (points.empty() && ref != "home") {
            // Home given in AMSL (as a .plan import gives it) or as an ellipsoidal height: the
            // items relative to home are above it (mission::home_alt_in_m), not --home-h-m.
            if (opt.home_h_given && std::abs(opt.home_h_m - p.llh.h_m) > 1.0) {
                report.warn(fmt::format("{}: --home-h-m {} not used: way-point 0 ({} m {}) puts home at h {} m", where,
                                        opt.home_h_m, w->alt_m, ref, p.llh.h_m));
            }
            home_h_m = p.llh.h_m;
        }
        const std::string task = w->task.value_or("none");
        p.hold_s = w->hold_s.value_or(0.0);
        p.speed_mps = w->speed_mps.value_or(0.0);
        p.where = where;
        if (task == "loiter") {
            // Circles about the way-point: loiter_turns of them, or for hold_s, else one
            // (an unlimited loiter cannot end a simulation).
            p.loiter_radius_m = w->radius_m.value_or(opt.loiter_radius_m);
            if (w->loiter_turns) {
                p.loiter_turns = *w->loiter_turns;
            } else if (p.hold_s > 0.0) {
                p.loiter_s = p.hold_s;
                p.hold_s = 0.0;
            } else {
                p.loiter_turns = 1.0;
                report.warn(fmt::format("{}: an unlimited loiter is flown as one turn", where));
            }
        } else if (task == "land") {
            p.land = true;  // NAV_LAND: there at the height it has, then straight down to alt_m
        } else if (task == "rtl") {
            // NAV_RETURN_TO_LAUNCH (which has no position of its own: docs/mission-edit.md):
            // home, at the height it has, then straight down to where it started.
            if (points.empty()) throw core::DataError(where, "task \"rtl\" on way-point 0: no home to return to");
            p.llh = points.front().llh;
            p.land = true;
        } else if (i > 0 && (task == "search_building" || task == "locate_window" || task == "mavlink")) {
            // The items of the one MAVLink mapping, as uav-sim flies them.
            try {
                expanded_points(*w, ctx, p, points, home_h_m, opt, report);
            } catch (const core::DataError& e) {
                throw core::DataError(where, e.what());
            }
            continue;
        } else if (task == "search_area") {
            report.warn(fmt::format("{}: task \"{}\" is flown as a stop and a hover of hold_s", where, task));
        }
        points.push_back(p);
    }
    if (!points.empty()) {
        if (opt.vehicle == "fixed-wing") {
            throw core::UsageError("--vehicle fixed-wing is for motion profiles: a mission stops and turns on the spot at "
                                   "its way-points, which a fixed wing cannot");
        }
        if (opt.vehicle == "ground") {
            throw core::UsageError("--vehicle ground is for motion profiles: a mission climbs at rest and turns on the "
                                   "spot at its way-points, which a wheeled vehicle cannot");
        }
        sim::MissionOptions mo = opt.mission;
        mo.transition_s = opt.transition_s;
        return sim::mission_motion(points, mo);
    }
    if (segments.empty()) {
        throw core::DataError(in.lines->name() == "-" ? "stdin" : in.lines->name(), "no segment or waypoint records");
    }
    sim::MotionOptions mo;
    mo.transition_s = opt.transition_s;
    mo.climb_rate_mps = opt.mission.climb_rate_mps;
    mo.attitude = opt.vehicle == "fixed-wing" ? sim::Attitude::fixed_wing
                  : opt.vehicle == "ground"   ? sim::Attitude::ground
                                              : sim::Attitude::multirotor;
    return sim::Motion::from_segments(segments, mo);
}

Eigen::Vector3d triple(const std::vector<double>& v, double si_per_unit) {
    return Eigen::Vector3d(v[0], v[1], v[2]) * si_per_unit;
}

/// The IMU errors: the grade's draw, then every option given.
sim::ImuErrors imu_errors(const NavSimOptions& o) {
    sim::Rng rng(sim::substream_seed(o.seed, 0));
    sim::ImuErrors e = sim::draw_imu_errors(sim::imu_grade(o.imu_grade), rng);
    if (!o.gyro_bias_dph.empty()) e.gyro.bias = triple(o.gyro_bias_dph, core::dph2radps(1.0));
    if (!o.accel_bias_mg.empty()) e.accel.bias = triple(o.accel_bias_mg, core::mg2mps2(1.0));
    if (!o.gyro_scale_ppm.empty()) e.gyro.scale = triple(o.gyro_scale_ppm, 1e-6);
    if (!o.accel_scale_ppm.empty()) e.accel.scale = triple(o.accel_scale_ppm, 1e-6);
    for (int i = 0; i < 6; ++i) {
        if (!o.gyro_misalign_mrad.empty()) e.gyro.misalign[i] = o.gyro_misalign_mrad[i] * 1e-3;
        if (!o.accel_misalign_mrad.empty()) e.accel.misalign[i] = o.accel_misalign_mrad[i] * 1e-3;
    }
    if (!std::isnan(o.gyro_arw_dpsh)) e.gyro.random_walk = core::dpsh2radpss(o.gyro_arw_dpsh);
    if (!std::isnan(o.gyro_bias_instability_dph)) e.gyro.bias_instability = core::dph2radps(o.gyro_bias_instability_dph);
    if (!std::isnan(o.gyro_corr_time_s)) e.gyro.corr_time_s = o.gyro_corr_time_s;
    if (!std::isnan(o.gyro_quant_rad)) e.gyro.quantum = o.gyro_quant_rad;
    if (!std::isnan(o.accel_vrw_mpsh)) e.accel.random_walk = core::mpssh2mpsss(o.accel_vrw_mpsh);
    if (!std::isnan(o.accel_bias_instability_mg)) e.accel.bias_instability = core::mg2mps2(o.accel_bias_instability_mg);
    if (!std::isnan(o.accel_corr_time_s)) e.accel.corr_time_s = o.accel_corr_time_s;
    if (!std::isnan(o.accel_quant_mps)) e.accel.quantum = o.accel_quant_mps;
    return e;
}

// Random substreams of the magnetometer and barometer (0-2 are the IMU draw, the IMU and the GPS).
constexpr std::uint64_t mag_draw_stream = 10, mag_stream = 11, baro_draw_stream = 12, baro_stream = 13;
constexpr double t_per_gauss = 1e-4;

/// The magnetometer model's parameters: the options, the hard iron drawn unless given.
sim::MagParams mag_params(const NavSimOptions& o) {
    sim::MagParams p;
    p.rate_hz = o.mag_rate_hz;
    p.noise_std_t = o.mag_noise_std_gauss * t_per_gauss;
    p.year = o.wmm_year;
    if (!(o.mag_hard_iron_std_gauss >= 0.0)) throw core::UsageError("--mag-hard-iron-std-gauss must not be negative");
    if (!o.mag_hard_iron_gauss.empty()) {
        p.hard_iron_b_t = triple(o.mag_hard_iron_gauss, t_per_gauss);
    } else {
        sim::Rng rng(sim::substream_seed(o.seed, mag_draw_stream));
        for (int i = 0; i < 3; ++i) p.hard_iron_b_t[i] = rng.normal(o.mag_hard_iron_std_gauss * t_per_gauss);
    }
    for (const std::string& s : o.mag_disturbed) {
        const auto v = parse_times(s, "--mag-disturbed");
        p.disturbed.push_back({v[0], v[1]});
    }
    p.disturbance_n_t = triple(o.mag_disturbance_gauss, t_per_gauss);
    return p;
}

/// The barometer model's parameters: the options, the offset drawn unless given.
sim::BaroParams baro_params(const NavSimOptions& o) {
    sim::BaroParams p;
    p.rate_hz = o.baro_rate_hz;
    p.noise_std_m = o.baro_noise_std_m;
    p.bias_instability_m = o.baro_bias_instability_m;
    p.corr_time_s = o.baro_corr_time_s;
    p.geoid_height_m = o.geoid_height_m;
    if (!(o.baro_offset_std_m >= 0.0)) throw core::UsageError("--baro-offset-std-m must not be negative");
    p.offset_m = std::isnan(o.baro_offset_m) ? sim::Rng(sim::substream_seed(o.seed, baro_draw_stream)).normal(o.baro_offset_std_m)
                                             : o.baro_offset_m;
    return p;
}

std::string json3(const Eigen::Vector3d& v, double unit_per_si) {
    return fmt::format("[{},{},{}]", v.x() * unit_per_si, v.y() * unit_per_si, v.z() * unit_per_si);
}

/// What the header tells a reader about the simulation (the drawn turn-on errors are the truth
/// an estimator's bias states can be compared with).
rec::RawFields header_meta(const NavSimOptions& o, const sim::ImuErrors& e, const sim::MagParams& mp,
                           const sim::BaroParams& bp) {
    const double dph = 1.0 / core::dph2radps(1.0), mg = 1.0 / core::mg2mps2(1.0);
    const sim::ImuMounting& mt = o.mounting;
    rec::RawFields m{
        {"seed", fmt::format("{}", o.seed)},
        {"imu_grade", fmt::format("\"{}\"", o.imu_grade)},
        {"imu_rate_hz", fmt::format("{}", o.imu_rate_hz)},
        {"gyro_bias_dph", json3(e.gyro.bias, dph)},
        {"accel_bias_mg", json3(e.accel.bias, mg)},
        {"gyro_scale_ppm", json3(e.gyro.scale, 1e6)},
        {"accel_scale_ppm", json3(e.accel.scale, 1e6)},
        {"lever_arm_m", json3(o.gps.lever_arm_b, 1.0)},
    };
    // Only when set (the headers of earlier simulations stay as they were).
    if (o.vehicle != "multirotor") m.emplace_back("vehicle", fmt::format("\"{}\"", o.vehicle));
    const Eigen::Vector3d rpy(mt.sensor_in_body.roll_rad, mt.sensor_in_body.pitch_rad, mt.sensor_in_body.yaw_rad);
    if (!rpy.isZero()) {
        const Eigen::Vector3d d = rpy * core::rad2deg(1.0);  // 12 digits: the degrees as given, not their round trip
        m.emplace_back("imu_mount_rpy_deg", fmt::format("[{:.12g},{:.12g},{:.12g}]", d.x(), d.y(), d.z()));
    }
    if (mt.vibration_radps > 0.0 || mt.vibration_mps2 > 0.0) {
        m.emplace_back("vibration_dps", fmt::format("{:.12g}", core::rad2deg(mt.vibration_radps)));
        m.emplace_back("vibration_mps2", fmt::format("{}", mt.vibration_mps2));
        m.emplace_back("vibration_hz", fmt::format("{}", mt.vibration_hz));
    }
    if (o.gps_no_vel) m.emplace_back("gps_velocity", "false");
    if (mp.rate_hz > 0.0) {
        m.emplace_back("mag_hard_iron_gauss", json3(mp.hard_iron_b_t, 1.0 / t_per_gauss));
        m.emplace_back("wmm_year", fmt::format("{}", mp.year));
    }
    if (bp.rate_hz > 0.0) m.emplace_back("baro_offset_m", fmt::format("{}", bp.offset_m));
    return m;
}

struct Sink {
    std::unique_ptr<io::Output> out;
    std::unique_ptr<io::RecordWriter> writer;
};

Sink open_file(const std::string& path, const cli::Common& common, std::string_view type, rec::RawFields meta) {
    Sink s;
    io::WriterOptions wo;
    wo.format = io::format_for_path(path, io::parse_format(common.out_format));
    s.out = std::make_unique<io::Output>(path);
    rec::Header h;
    h.schema = fmt::format("ohby/{}/1", type);
    h.producer = fmt::format("nav-sim {}", OHBY_VERSION);
    h.time = "sim";
    h.meta = std::move(meta);
    s.writer = std::make_unique<io::RecordWriter>(*s.out, std::move(h), wo);
    return s;
}

rec::Nav to_nav(const sim::TruthState& s) {
    rec::Nav n;
    n.t_s = s.t_s;
    n.lat_rad = s.llh.lat_rad;
    n.lon_rad = s.llh.lon_rad;
    n.h_m = s.llh.h_m;
    n.vn_mps = s.v_eb_n.x();
    n.ve_mps = s.v_eb_n.y();
    n.vd_mps = s.v_eb_n.z();
    n.roll_rad = s.euler.roll_rad;
    n.pitch_rad = s.euler.pitch_rad;
    n.yaw_rad = s.euler.yaw_rad;
    n.source = "truth";
    return n;
}

rec::Gps to_gps(const sim::GpsFix& f, bool velocity) {
    rec::Gps g;
    g.t_s = f.t_s;
    g.lat_rad = f.llh.lat_rad;
    g.lon_rad = f.llh.lon_rad;
    g.h_m = f.llh.h_m;
    if (velocity) {
        g.vn_mps = f.v_ea_n.x();
        g.ve_mps = f.v_ea_n.y();
        g.vd_mps = f.v_ea_n.z();
        g.vel_std_mps = f.vel_std_mps;
    }
    g.pos_n_std_m = f.pos_n_std_m;
    g.pos_e_std_m = f.pos_e_std_m;
    g.pos_d_std_m = f.pos_d_std_m;
    g.fix = f.fix;
    return g;
}

rec::Mag to_mag(double t_s, const Eigen::Vector3d& m_b) { return rec::Mag{t_s, m_b.x(), m_b.y(), m_b.z(), std::nullopt}; }

rec::Baro to_baro(const sim::BaroSample& b) {
    rec::Baro r;
    r.t_s = b.t_s;
    r.pressure_pa = b.pressure_pa;
    r.temp_degc = b.temp_degc;
    r.alt_m = b.alt_m;
    r.alt_ref = "amsl";
    return r;
}

rec::Imu to_imu(const sim::ImuIncrement& m) {
    return rec::Imu{m.t_s,          m.dt_s,         m.w_ib_b.x(), m.w_ib_b.y(),
                    m.w_ib_b.z(),   m.f_ib_b.x(),   m.f_ib_b.y(), m.f_ib_b.z()};
}

}  // namespace

int nav_sim(const NavSimOptions& opt, const cli::Common& common, core::Reporter& report) {
    if (!(opt.imu_rate_hz >= 100.0 && opt.imu_rate_hz <= 1000.0)) {
        throw core::UsageError(fmt::format("--imu-rate-hz {} is outside [100, 1000]", opt.imu_rate_hz));
    }
    if (!(opt.truth_rate_hz >= 0.0 && opt.truth_rate_hz <= opt.imu_rate_hz)) {
        throw core::UsageError(fmt::format("--truth-rate-hz {} is outside [0, --imu-rate-hz]", opt.truth_rate_hz));
    }
    if (!(opt.transition_s > 0.0)) throw core::UsageError(fmt::format("--transition-s {} is not positive", opt.transition_s));
    sim::GpsParams gp = opt.gps;
    for (const std::string& s : opt.gps_outages) {
        const auto v = parse_times(s, "--gps-outage");
        gp.outages.push_back({v[0], v[1]});
    }
    for (const std::string& s : opt.gps_degraded) {
        const auto v = parse_times(s, "--gps-degraded");
        gp.degraded.push_back({v[0], v[1]});
    }
    if (!opt.gps_outage_periodic.empty()) {
        const auto v = parse_times(opt.gps_outage_periodic, "--gps-outage-periodic", true);
        gp.outage_period_s = v[0];
        gp.outage_length_s = v[1];
        gp.outage_first_s = v.size() == 3 ? v[2] : v[0];
        if (!(v[0] > 0.0)) throw core::UsageError("--gps-outage-periodic: the period must be positive");
    }
    // Options first (usage errors before reading), then the input, then the outputs.
    sim::GpsModel gps(gp, sim::substream_seed(opt.seed, 2));
    const sim::ImuErrors errors = imu_errors(opt);
    sim::ImuErrorModel imu_model(errors, sim::substream_seed(opt.seed, 1));
    (void)sim::ImuMountModel(opt.mounting, 0);  // checks the mounting options before the input is read
    const sim::Motion motion = read_motion(opt, common, report);
    sim::ImuMounting mounting = opt.mounting;
    mounting.start_s = motion.t0_s();
    const sim::ImuMountModel mount(mounting, sim::substream_seed(opt.seed, 3));
    sim::TruthGenerator gen(motion, opt.imu_rate_hz);

    if (!(opt.mag_rate_hz >= 0.0 && opt.mag_rate_hz <= opt.imu_rate_hz) ||
        !(opt.baro_rate_hz >= 0.0 && opt.baro_rate_hz <= opt.imu_rate_hz))
        throw core::UsageError("--mag-rate-hz and --baro-rate-hz must lie in [0, --imu-rate-hz]");
    sim::MagModel mag(mag_params(opt), sim::substream_seed(opt.seed, mag_stream));
    sim::BaroModel baro(baro_params(opt), sim::substream_seed(opt.seed, baro_stream));
    const rec::RawFields meta = header_meta(opt, errors, mag.params(), baro.params());
    const bool want_truth = opt.truth_rate_hz > 0.0, want_gps = gp.rate_hz > 0.0;
    const bool want_mag = opt.mag_rate_hz > 0.0, want_baro = opt.baro_rate_hz > 0.0;
    const bool main_needed = opt.imu_path.empty() || (want_truth && opt.truth_path.empty()) ||
                             (want_gps && opt.gps_path.empty()) || (want_mag && opt.mag_path.empty()) ||
                             (want_baro && opt.baro_path.empty());
    Output main;
    if (main_needed) {
        main = open_output(common, "nav-sim", "stream");
        main.writer->header().time = "sim";
        main.writer->header().meta = meta;
    }
    Sink truth_file, imu_file, gps_file, mag_file, baro_file;
    if (!opt.mag_path.empty() && want_mag) mag_file = open_file(opt.mag_path, common, "mag", meta);
    if (!opt.baro_path.empty() && want_baro) baro_file = open_file(opt.baro_path, common, "baro", meta);
    io::RecordWriter* mag_w = mag_file.writer ? mag_file.writer.get() : main.writer.get();
    io::RecordWriter* baro_w = baro_file.writer ? baro_file.writer.get() : main.writer.get();
    if (!opt.truth_path.empty() && want_truth) truth_file = open_file(opt.truth_path, common, "nav", meta);
    if (!opt.imu_path.empty()) imu_file = open_file(opt.imu_path, common, "imu", meta);
    if (!opt.gps_path.empty() && want_gps) gps_file = open_file(opt.gps_path, common, "gps", meta);
    io::RecordWriter* truth_w = truth_file.writer ? truth_file.writer.get() : main.writer.get();
    io::RecordWriter* imu_w = imu_file.writer ? imu_file.writer.get() : main.writer.get();
    io::RecordWriter* gps_w = gps_file.writer ? gps_file.writer.get() : main.writer.get();

    const double t0 = motion.t0_s(), t_end = t0 + static_cast<double>(gen.intervals()) / opt.imu_rate_hz;
    std::uint64_t j_truth = 0, j_gps = 0;
    auto truth_time = [&](std::uint64_t j) { return t0 + static_cast<double>(j) / opt.truth_rate_hz; };
    std::uint64_t j_mag = 0, j_baro = 0;
    // Mag and baro samples at their own rates from the start: those before t_hi (or at it, when
    // `at_end` is the state there) from the truth at their time.
    auto take_aiding = [&](double t_hi, const sim::TruthState* at_end) {
        auto state = [&](double t) { return at_end && at_end->t_s == t ? *at_end : gen.state_at(t); };
        for (; want_mag; ++j_mag) {
            const double t = t0 + static_cast<double>(j_mag) / opt.mag_rate_hz;
            if (t > t_end || t > t_hi || (!at_end && t == t_hi)) break;
            mag_w->write(to_mag(t, mag.measure(state(t))));
        }
        for (; want_baro; ++j_baro) {
            const double t = t0 + static_cast<double>(j_baro) / opt.baro_rate_hz;
            if (t > t_end || t > t_hi || (!at_end && t == t_hi)) break;
            baro_w->write(to_baro(baro.measure(state(t))));
        }
    };
    std::deque<sim::GpsFix> pending;  // fixes waiting for their time stamp (latency); bounded by latency * rate
    auto take_gps = [&](double t_hi, const sim::TruthState* at_end) {
        // Fixes with time of validity up to t_hi (inclusive) become pending.
        while (want_gps && gps.fix_time_s(t0, j_gps) <= t_hi && gps.fix_time_s(t0, j_gps) <= t_end) {
            const double t = gps.fix_time_s(t0, j_gps++);
            if (gps.in_outage(t)) continue;
            pending.push_back(gps.measure(at_end && at_end->t_s == t ? *at_end : gen.state_at(t)));
        }
    };
    // Records at the start time: truth, then a fix.
    if (want_truth) truth_w->write(to_nav(gen.state())), ++j_truth;
    take_gps(t0, &gen.state());
    take_aiding(t0, &gen.state());
    sim::ImuIncrement inc;
    std::uint64_t k = 0;
    const std::uint64_t n = gen.intervals();
    while (!gen.done()) {
        const double t_prev = gen.state().t_s;
        gen.step(inc);
        const double t1 = inc.t_s;
        // Truth and fixes inside (t_prev, t1): before the IMU sample at t1; at t1: after it.
        while (want_truth && truth_time(j_truth) < t1) {
            const double t = truth_time(j_truth++);
            if (t > t_prev) truth_w->write(to_nav(gen.state_at(t)));
        }
        take_gps(t1, &gen.state());
        take_aiding(t1, nullptr);
        while (!pending.empty() && pending.front().t_s < t1) {
            gps_w->write(to_gps(pending.front(), !opt.gps_no_vel));
            pending.pop_front();
        }
        if (!mount.identity()) mount.apply(inc, inc);  // body -> sensor axes, vibration
        imu_model.apply(inc, inc);
        imu_w->write(to_imu(inc));
        if (want_truth && truth_time(j_truth) == t1) truth_w->write(to_nav(gen.state())), ++j_truth;
        take_aiding(t1, &gen.state());
        while (!pending.empty() && pending.front().t_s <= t1) {
            gps_w->write(to_gps(pending.front(), !opt.gps_no_vel));
            pending.pop_front();
        }
        if ((++k & 0x3FFF) == 0) report.progress(static_cast<double>(k), static_cast<double>(n), "IMU samples");
    }
    for (const sim::GpsFix& f : pending) gps_w->write(to_gps(f, !opt.gps_no_vel));  // stamped after the end by their latency
    for (Sink* s : {&truth_file, &imu_file, &gps_file, &mag_file, &baro_file}) {
        if (s->writer) {
            s->writer->finish();
            s->out->close();
        }
    }
    if (main.writer) {
        main.writer->finish();
        main.out->close();
    }
    report.info(fmt::format("{} IMU samples over {} s", n, t_end - t0));
    return 0;
}

}  // namespace ohby::app
