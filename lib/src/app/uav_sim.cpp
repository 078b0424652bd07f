// uav-sim: a kinematic rotary-wing vehicle behind a MAVLink endpoint. It speaks the vehicle side
// of the mission protocol (link::MissionServer), sends a 1 Hz heartbeat, MISSION_CURRENT,
// MISSION_ITEM_REACHED and GLOBAL_POSITION_INT, and flies the mission in straight 3D legs at a
// constant speed, in simulated time (wall clock times --time-scale).
#include "ohby/app/uav_sim.hpp"

#include <chrono>
#include <deque>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <tuple>

#include <fmt/format.h>

#include "ohby/app/mission_upload.hpp"
#include "ohby/app/nav_sim.hpp"
#include "ohby/app/streams.hpp"
#include "ohby/io/records.hpp"
#include "ohby/core/error.hpp"
#include "ohby/core/units.hpp"
#include "ohby/geo/longitude.hpp"
#include "ohby/geo/wgs84.hpp"
#include "ohby/link/connection.hpp"
#include "ohby/link/signing.hpp"
#include "ohby/link/vehicle.hpp"
#include "ohby/mission/mavlink.hpp"
#include "ohby/plan/env.hpp"
#include "ohby/plan/geojson.hpp"
#include "ohby/plan/path.hpp"
#include "ohby/plan/planner.hpp"

namespace ohby::app {

using core::deg2rad;
using core::rad2deg;
using link::MavCmd;
using link::MavResult;
using link::MissionItemInt;
using link::MissionResult;
using link::MissionState;
using link::MissionType;
using Clock = std::chrono::steady_clock;

namespace {

constexpr double pi = 3.14159265358979323846;

enum class Mode { idle, active, paused, rtl, complete, landed };

std::string_view mode_name(Mode m) {
    switch (m) {
        case Mode::idle: return "idle";
        case Mode::active: return "active";
        case Mode::paused: return "paused";
        case Mode::rtl: return "rtl";
        case Mode::complete: return "complete";
        case Mode::landed: return "landed";
    }
    return "?";
}

/// DO_CHANGE_SPEED (178): param2 the new speed [m/s], or mission::mav::speed_unchanged /
/// speed_default (the mission library's speed_mps items).
constexpr auto do_change_speed = static_cast<MavCmd>(mission::mav::do_change_speed);

bool positional(MavCmd c) {
    switch (c) {
        case MavCmd::nav_waypoint:
        case MavCmd::nav_loiter_unlim:
        case MavCmd::nav_loiter_turns:
        case MavCmd::nav_loiter_time:
        case MavCmd::nav_land:
        case MavCmd::nav_takeoff:
        case MavCmd::nav_loiter_to_alt:
        case MavCmd::nav_spline_waypoint: return true;
        default: return false;
    }
}

/// The camera and flow items of the search and locate tasks (mission::waypoint_items), and
/// CONDITION_DELAY.
constexpr auto do_set_roi_location = static_cast<MavCmd>(mission::mav::do_set_roi_location);
constexpr auto do_set_roi_none = static_cast<MavCmd>(mission::mav::do_set_roi_none);
constexpr auto image_start_capture = static_cast<MavCmd>(mission::mav::image_start_capture);
constexpr auto image_stop_capture = static_cast<MavCmd>(mission::mav::image_stop_capture);
constexpr auto condition_delay = static_cast<MavCmd>(112);

/// DO_* (176..252), CONDITION_* (112..159) and camera/video (2000..2599) commands this vehicle
/// accepts and steps over without acting on them (an item_skipped event): they do not move it.
bool skipped_command(MavCmd c) {
    const auto n = static_cast<unsigned>(c);
    return (n >= 112 && n <= 159) || (n >= 176 && n <= 252) || (n >= 2000 && n <= 2599);
}

class Vehicle {
public:
    Vehicle(const UavSimOptions& o, const cli::Common& common, core::Reporter& report)
        : opt_(o), report_(report) {
        if (!(o.speed_mps > 0)) throw core::UsageError(fmt::format("--speed-mps must be positive: {}", o.speed_mps));
        if (!(o.time_scale > 0)) throw core::UsageError(fmt::format("--time-scale must be positive: {}", o.time_scale));
        if (!(o.sensor_range_m > 0))
            throw core::UsageError(fmt::format("--sensor-range-m must be positive: {}", o.sensor_range_m));
        if (!(o.fixed_step_s >= 0))
            throw core::UsageError(fmt::format("--fixed-step-s must not be negative: {}", o.fixed_step_s));
        const auto [home_lat, home_lon] = home_of(o);
        link::ConnectionOptions co;
        co.sysid = static_cast<std::uint8_t>(o.sysid);
        co.compid = static_cast<std::uint8_t>(o.compid);
        if (!o.signing_key.empty()) co.signing_key = link::read_signing_key_file(o.signing_key);
        co.require_signing = o.require_signing;
        if (o.require_signing && !co.signing_key) throw core::UsageError("--require-signing needs --signing-key");
        conn_ = std::make_unique<link::Connection>(open_transport(), co);
        link::VehicleProtocolOptions po;
        po.legacy_requests = o.ardupilot;
        po.nack_out_of_sequence = o.ardupilot;
        po.max_items = o.max_items;
        server_ = std::make_unique<link::MissionServer>(*conn_, po);
        server_->validate_item = [this](const MissionItemInt& it) { return validate(it); };
        server_->on_mission_changed = [this](MissionType t) { mission_changed(t); };
        server_->on_command = [this](const link::CommandLong& c) { return command(c); };
        server_->on_set_current = [this](std::uint16_t seq) { return set_current(seq); };
        server_->send_current = [this] { send_current(); };
        out_ = open_output(common, "uav-sim", "vehicle_event", true);
        speed_mps_ = o.speed_mps;
        lat_ = home_lat_ = home_lat;
        lon_ = home_lon_ = home_lon;
        pos_period_ = default_period(link::GlobalPositionInt::id);
        cur_period_ = default_period(link::MissionCurrent::id);
        alt_ = 0.0;
        flown_.push_back({0.0, lat_, lon_, alt_});
        if (!o.world.empty()) {
            world_ = plan::load_geojson(o.world);
            seen_.assign(world_.size(), false);
            algorithm_ = plan::parse_algorithm(o.planner);
        }
    }

    int run() {
        const auto t0 = Clock::now();
        const auto end = t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(opt_.max_run_s));
        auto last = t0;
        auto next_hb = t0, next_pos = t0, next_cur = t0, next_home = t0;
        event("boot");
        while (Clock::now() < end) {
            if (auto f = conn_->receive(std::chrono::milliseconds(5))) server_->handle(*f);
            const auto now = Clock::now();
            server_->tick(now);
            const double dt = opt_.fixed_step_s > 0 ? opt_.fixed_step_s
                                                    : std::chrono::duration<double>(now - last).count() * opt_.time_scale;
            last = now;
            // Sub-steps of at most half the camera range of flight, so that a long wall-clock step
            // (a loaded machine, a stopped process) cannot carry the vehicle past an obstacle
            // unseen; they add up to dt exactly (the last one is what is left). One, as before, when
            // dt is short (or zero).
            double left = dt;
            do {
                const double h = std::min(left, 0.5 * opt_.sensor_range_m / speed_mps_);
                step(h);
                left = h < left ? left - h : 0.0;
            } while (left > 0);
            if (!conn_->transport().has_peer()) continue;
            if (now >= next_hb) {
                heartbeat();
                next_hb = now + std::chrono::seconds(1);
            }
            if ((cur_period_.count() > 0 && now >= next_cur) || current_dirty_) {
                send_current();
                next_cur = now + cur_period_;
            }
            if (pos_period_.count() > 0 && now >= next_pos) {
                position();
                next_pos = now + pos_period_;
            }
            // Requested messages go out after the COMMAND_ACK (MAV_CMD_REQUEST_MESSAGE).
            if (send_home_ || (home_period_.count() > 0 && now >= next_home)) {
                home_position();
                send_home_ = false;
                if (home_period_.count() > 0) next_home = now + home_period_;
            }
            if (send_version_) {
                autopilot_version();
                send_version_ = false;
            }
            if (opt_.exit_on_landed && mode_ == Mode::landed && flew_) break;
        }
        event("exit");
        out_.writer->finish();
        write_flown();
        return 0;
    }

private:
    std::unique_ptr<link::Transport> open_transport() {
        const auto url = link::parse_link_url(opt_.link);
        std::unique_ptr<link::Transport> t;
        std::uint16_t port = 0;
        if (url.kind == link::LinkUrl::Kind::udpin) {
            auto u = link::UdpTransport::listen(url.host, url.port, url.text);
            port = u->local_port();
            t = std::move(u);
        } else if (url.kind == link::LinkUrl::Kind::tcpin) {
            auto u = link::TcpTransport::listen(url.host, url.port, url.text);
            port = u->local_port();
            t = std::move(u);
        } else {
            t = link::open_link(url);
        }
        if (!opt_.port_file.empty()) {
            const std::string tmp = opt_.port_file + ".tmp";
            {
                std::ofstream f(tmp);
                if (!f) throw core::CantCreateError(opt_.port_file, "cannot create the port file");
                f << port << "\n";
            }
            if (std::rename(tmp.c_str(), opt_.port_file.c_str()) != 0)
                throw core::CantCreateError(opt_.port_file, "cannot create the port file");
        }
        return t;
    }

    const std::vector<MissionItemInt>& items() const { return server_->items(MissionType::mission); }
    std::uint16_t first_item() const { return opt_.ardupilot && items().size() > 1 ? 1 : 0; }

    MissionResult validate(const MissionItemInt& it) const {
        using link::MavFrame;
        const bool global = it.frame == MavFrame::global || it.frame == MavFrame::global_int ||
                            it.frame == MavFrame::global_relative_alt || it.frame == MavFrame::global_relative_alt_int;
        if (it.command == do_change_speed) {  // a speed, "unchanged" or "back to the default"
            return it.param2 > 0 || it.param2 == float(mission::mav::speed_unchanged) ||
                           it.param2 == float(mission::mav::speed_default)
                       ? MissionResult::accepted
                       : MissionResult::invalid_param2;
        }
        if (it.command == do_set_roi_location) return global ? MissionResult::accepted : MissionResult::unsupported_frame;
        if (it.command == MavCmd::do_jump) return it.param1 >= 0 ? MissionResult::accepted : MissionResult::invalid_param1;
        switch (it.command) {
            case MavCmd::nav_return_to_launch: return MissionResult::accepted;
            case MavCmd::nav_loiter_to_alt:
            case MavCmd::nav_spline_waypoint:
            case MavCmd::nav_waypoint:
            case MavCmd::nav_loiter_unlim:
            case MavCmd::nav_loiter_turns:
            case MavCmd::nav_loiter_time:
            case MavCmd::nav_land:
            case MavCmd::nav_takeoff:
            case MavCmd::nav_rally_point:
                if (!global) return MissionResult::unsupported_frame;
                break;
            case MavCmd::nav_fence_polygon_vertex_inclusion:
            case MavCmd::nav_fence_polygon_vertex_exclusion:
                if (!global) return MissionResult::unsupported_frame;
                if (it.param1 < 3) return MissionResult::invalid_param1;
                break;
            case MavCmd::nav_fence_circle_inclusion:
            case MavCmd::nav_fence_circle_exclusion:
                if (!global) return MissionResult::unsupported_frame;
                if (!(it.param1 > 0)) return MissionResult::invalid_param1;
                break;
            default: return skipped_command(it.command) ? MissionResult::accepted : MissionResult::unsupported;
        }
        if (it.x < -900000000 || it.x > 900000000) return MissionResult::invalid_param5_x;
        if (it.y < -1800000000 || it.y > 1800000000) return MissionResult::invalid_param6_y;
        if ((it.command == MavCmd::nav_loiter_time || it.command == MavCmd::nav_waypoint) && it.param1 < 0)
            return MissionResult::invalid_param1;
        return MissionResult::accepted;
    }

    void mission_changed(MissionType t) {
        if (t != MissionType::mission && t != MissionType::all) {
            event("plan_received", EventInfo{{}, static_cast<std::int64_t>(server_->items(t).size()), {},
                                             std::string(t == MissionType::fence ? "fence" : "rally"), {}});
            return;
        }
        current_ = first_item();
        speed_mps_ = opt_.speed_mps;
        jumps_.clear();
        begin_leg();
        if (items().empty() && (mode_ == Mode::active)) set_mode(Mode::paused);
        if (mode_ == Mode::complete) set_mode(alt_ > 0 ? Mode::idle : Mode::landed);
        event("mission_received", EventInfo{{}, static_cast<std::int64_t>(items().size()), {}, {}, {}});
        current_dirty_ = true;
    }

    MavResult command(const link::CommandLong& c) {
        switch (c.command) {
            case MavCmd::mission_start: {
                if (items().empty()) return MavResult::denied;
                const auto first = static_cast<std::size_t>(c.param1);
                current_ = first < items().size() && (first > 0 || !opt_.ardupilot) ? static_cast<std::uint16_t>(first)
                                                                                    : first_item();
                last_item_ = c.param2 >= c.param1 && static_cast<std::size_t>(c.param2) < items().size()
                                 ? static_cast<std::uint16_t>(c.param2)
                                 : static_cast<std::uint16_t>(items().size() - 1);
                jumps_.clear();
                begin_leg();
                set_mode(Mode::active);
                flew_ = true;
                event("started", EventInfo{static_cast<std::int64_t>(current_), {}, {}, {}, {}});
                return MavResult::accepted;
            }
            case MavCmd::do_pause_continue:
                if (c.param1 == 0) {
                    if (mode_ == Mode::active || mode_ == Mode::rtl) {
                        resume_mode_ = mode_;
                        set_mode(Mode::paused);
                        event("paused", EventInfo{static_cast<std::int64_t>(current_), {}, {}, {}, {}});
                    }
                    return MavResult::accepted;
                }
                if (mode_ == Mode::paused) {
                    if (resume_mode_ == Mode::active && items().empty()) return MavResult::denied;
                    set_mode(resume_mode_);
                    event("continued", EventInfo{static_cast<std::int64_t>(current_), {}, {}, {}, {}});
                    return MavResult::accepted;
                }
                if (mode_ == Mode::idle || mode_ == Mode::landed || mode_ == Mode::complete) {
                    if (items().empty() || current_ >= items().size()) return MavResult::denied;
                    begin_leg();  // from where it is now (home, after an RTL), not where the leg was left
                    set_mode(Mode::active);
                    flew_ = true;
                    event("continued", EventInfo{static_cast<std::int64_t>(current_), {}, {}, {}, {}});
                    return MavResult::accepted;
                }
                return MavResult::accepted;
            case MavCmd::request_message: {
                const auto id = static_cast<std::uint32_t>(c.param1);
                if (id == link::AutopilotVersion::id) send_version_ = true;
                else if (id == link::HomePosition::id) send_home_ = true;
                else return MavResult::unsupported;
                return MavResult::accepted;
            }
            case MavCmd::request_autopilot_capabilities:
                if (c.param1 != 1) return MavResult::denied;
                send_version_ = true;
                return MavResult::accepted;
            case MavCmd::get_home_position:
                send_home_ = true;
                return MavResult::accepted;
            case MavCmd::set_message_interval: {
                const auto id = static_cast<std::uint32_t>(c.param1);
                Clock::duration* period = id == link::GlobalPositionInt::id ? &pos_period_
                                        : id == link::MissionCurrent::id    ? &cur_period_
                                        : id == link::HomePosition::id      ? &home_period_
                                                                            : nullptr;
                if (!period) return MavResult::unsupported;
                if (c.param2 == -1) *period = Clock::duration::zero();  // off
                else if (c.param2 == 0) *period = default_period(id);
                else if (c.param2 > 0)
                    *period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double, std::micro>(c.param2));
                else return MavResult::denied;
                return MavResult::accepted;
            }
            case MavCmd::nav_return_to_launch:
                set_mode(Mode::rtl);
                rtl_landing_ = false;
                begin_leg();  // the mission leg's detour, hold and landing phase are dropped
                flew_ = true;
                event("rtl");
                return MavResult::accepted;
            default: return MavResult::unsupported;
        }
    }

    bool set_current(std::uint16_t seq) {
        if (seq >= items().size()) return false;
        current_ = seq;
        begin_leg();
        event("current", EventInfo{static_cast<std::int64_t>(seq), {}, {}, {}, {}});
        return true;
    }

    void set_mode(Mode m) {
        if (m != mode_) current_dirty_ = true;
        mode_ = m;
        if (moving_ && m != Mode::active && m != Mode::rtl) stop_at(sim_t_);  // paused mid-leg
    }

    /// The flown path: the positions where the vehicle stopped or turned, with the time it
    /// arrived and the time it left (relative altitude above home).
    /// An orbit (NAV_LOITER_TURNS with a radius) is one point at its centre carrying its turns,
    /// radius and direction, written as that raw item (points round the circle, one per loop
    /// step, made nav-sim stop at each: a truth thousands of seconds long that never came home).
    struct FlownPoint {
        double t_s = 0.0, lat_rad = 0.0, lon_rad = 0.0, alt_m = 0.0;
        double depart_s = std::numeric_limits<double>::quiet_NaN();
        double orbit_turns = 0.0;     ///< > 0: an orbit of this many turns about (lat, lon) [1]
        double orbit_radius_m = 0.0;  ///< its radius [m]
        bool orbit_ccw = false;       ///< anticlockwise (the item's param3 < 0)
    };

    void stop_at(double t_s) {
        flown_.push_back({t_s, lat_, lon_, alt_});
        moving_ = false;
    }

    /// --flown, --truth, --sensors: the flown path as a mission stream (way-points where it
    /// stopped or turned, with the time it stayed as hold_s), and nav-sim's truth and sensors of
    /// that mission (sim::mission_motion: the rotary-wing motion model of nav-sim, with smooth
    /// accelerations and turns, so its timing differs from this kinematic model's by the
    /// transitions).
    void write_flown() {
        if (opt_.flown_path.empty() && opt_.truth_path.empty() && opt_.sensors_path.empty()) return;
        std::string text = io::to_json(rec::Header{"ohby/mission/1", "uav-sim " OHBY_VERSION, "sim", {}}) + "\n";
        rec::Mission m;
        m.name = "flown";
        text += io::to_json(m) + "\n";
        std::int64_t seq = 0;
        for (std::size_t i = 0; i < flown_.size(); ++i) {
            const FlownPoint& p = flown_[i];
            const double left = std::isnan(p.depart_s) ? (i + 1 == flown_.size() ? sim_t_ : p.t_s) : p.depart_s;
            rec::Waypoint w;
            w.seq = seq++;
            w.lat_rad = p.lat_rad;
            w.lon_rad = p.lon_rad;
            w.alt_m = p.alt_m;
            if (p.orbit_turns > 0) {
                // The orbit as the raw NAV_LOITER_TURNS it was: nav-sim flies it as uav-sim did,
                // from the circle's point nearest the vehicle, its turns and its way round (a loiter
                // task would fly to the centre first, and clockwise only).
                w.task = "mavlink";
                w.command = mission::mav::nav_loiter_turns;
                w.frame = mission::mav::frame_global_relative_alt;
                w.param1 = p.orbit_turns;
                w.param2 = 0.0;
                w.param3 = p.orbit_ccw ? -p.orbit_radius_m : p.orbit_radius_m;
                w.param4 = 0.0;
                w.param5 = rad2deg(p.lat_rad);
                w.param6 = rad2deg(p.lon_rad);
                w.param7 = p.alt_m;
            } else if (left - p.t_s > 1e-3) {
                w.hold_s = left - p.t_s;
            }
            text += io::to_json(w) + "\n";
        }
        // Without --flown, a temporary beside the first output asked for (removed below).
        const std::string path = !opt_.flown_path.empty() ? opt_.flown_path
                                 : (!opt_.sensors_path.empty() ? opt_.sensors_path : opt_.truth_path) + ".flown.jsonl";
        {
            std::ofstream f(path);
            if (!f) throw core::CantCreateError(path, "cannot create");
            f << text;
            if (!f.flush()) throw core::IoError(path, "write error");
        }
        if (opt_.truth_path.empty() && opt_.sensors_path.empty()) return;
        if (flown_.size() < 2) {
            report_.warn("the vehicle did not move: no truth or sensor records written");
            return;
        }
        NavSimOptions so;
        so.imu_grade = opt_.imu_grade;
        so.seed = opt_.sim_seed;
        so.truth_rate_hz = opt_.truth_path.empty() ? 0.0 : opt_.truth_rate_hz;
        so.truth_path = opt_.truth_path;
        so.mission.speed_mps = opt_.speed_mps;
        so.home_h_m = opt_.home_alt_m;
        cli::Common c;
        c.input = path;
        c.output = opt_.sensors_path.empty() ? "/dev/null" : opt_.sensors_path;
        c.quiet = true;
        const int status = nav_sim(so, c, report_);
        if (opt_.flown_path.empty()) std::remove(path.c_str());
        if (status != 0) throw core::InternalError(fmt::format("nav-sim of the flown path ended with status {}", status));
    }

    // Flat-earth offsets from the current position to a target: valid for legs of a few km
    // (Groves (2013) eqs. 2.111, 2.112 with constant radii over the leg); the longitude difference
    // the short way round, so a leg across 180 deg is as long as it is.
    Eigen::Vector3d offset_to(double lat, double lon, double alt) const {
        const double h = opt_.home_alt_m + alt_;
        const double dn = (lat - lat_) * (geo::meridian_radius_m(lat_) + h);
        const double de = geo::lon_diff_rad(lon, lon_) * (geo::transverse_radius_m(lat_) + h) * std::cos(lat_);
        return {dn, de, -(alt - alt_)};
    }

    /// Moves toward a target for dt; true when there, with `dt` reduced by the time the leg took.
    bool fly_to(double lat, double lon, double alt, double& dt, double accept_m) {
        const Eigen::Vector3d d = offset_to(lat, lon, alt);
        const double dist = d.norm();
        const double step = speed_mps_ * dt;
        const double now_s = sim_t_ - dt;  // the instant within this step that dt is left of
        if (dist <= std::max(step, accept_m)) {  // there, or within the acceptance radius
            dt = dist <= step ? dt - dist / speed_mps_ : dt;
            if (dist > 0 && !moving_) flown_.back().depart_s = now_s;
            lat_ = lat;
            lon_ = lon;
            alt_ = alt;
            v_n_.setZero();
            if (dist > 0) stop_at(sim_t_ - dt);
            return true;
        }
        if (!moving_) {
            flown_.back().depart_s = now_s;
            moving_ = true;
        }
        const Eigen::Vector3d u = d / dist;
        const double h = opt_.home_alt_m + alt_;
        lat_ += u.x() * step / (geo::meridian_radius_m(lat_) + h);
        lon_ = geo::wrap_lon_rad(lon_ + u.y() * step / ((geo::transverse_radius_m(lat_) + h) * std::cos(lat_)));
        alt_ -= u.z() * step;
        v_n_ = u * speed_mps_;
        return false;
    }

    double item_alt(const MissionItemInt& it) const {
        using link::MavFrame;
        if (it.frame == MavFrame::global || it.frame == MavFrame::global_int) return it.z - opt_.home_alt_m;
        return it.z;
    }

    void step(double dt) {
        sim_t_ += dt;
        switch (mode_) {
            case Mode::idle:
            case Mode::paused:
            case Mode::complete:
            case Mode::landed: v_n_.setZero(); return;
            case Mode::rtl: {
                if (!rtl_landing_) {  // home at the altitude it has, around what the camera maps
                    if (!fly_leg_to(home_lat_, home_lon_, alt_, dt, opt_.acceptance_m)) return;
                    rtl_landing_ = true;
                }
                if (fly_to(home_lat_, home_lon_, 0.0, dt, 0.0)) {
                    set_mode(Mode::landed);
                    event("landed");
                }
                return;
            }
            case Mode::active: break;
        }
        // Mission: one item at a time; an item is reached when its task is done.
        while (dt > 0 && mode_ == Mode::active) {
            if (current_ >= items().size() || current_ > last_item_) {
                set_mode(alt_ <= 0.01 ? Mode::landed : Mode::complete);
                event("complete");
                return;
            }
            const MissionItemInt& it = items()[current_];
            if (it.command == MavCmd::nav_return_to_launch) {
                reached(current_);
                set_mode(Mode::rtl);
                rtl_landing_ = false;
                begin_leg();
                event("rtl");
                return;
            }
            if (it.command == do_change_speed) {  // applies from here on; not a place to reach
                if (it.param2 > 0) speed_mps_ = it.param2;
                if (it.param2 == float(mission::mav::speed_default)) speed_mps_ = opt_.speed_mps;
                advance();
                continue;
            }
            if (it.command == MavCmd::do_jump) {  // to item param1, param2 times (-1: for ever)
                const std::uint16_t from = current_;
                int& done = jumps_[from];
                if (it.param2 < 0 || done < static_cast<int>(it.param2)) {
                    ++done;
                    reached(from);
                    current_ = static_cast<std::uint16_t>(it.param1);
                    begin_leg();
                    event("jumped", EventInfo{static_cast<std::int64_t>(current_), {}, {}, {}, {}});
                } else {
                    done = 0;  // a later pass through the loop jumps again (ArduPilot)
                    reached(from);
                    advance();
                }
                continue;
            }
            if (it.command == condition_delay && !arrived_) {  // waits param1 s where the vehicle is
                arrived_ = true;
                hold_left_s_ = std::max(0.0f, it.param1);
            }
            if (!positional(it.command) && it.command != condition_delay) {
                camera(it);  // other DO_* and fence/rally items: nothing to fly
                reached(current_);
                advance();
                continue;
            }
            if (it.command == MavCmd::nav_loiter_turns && std::fabs(it.param3) > opt_.acceptance_m) {
                if (!orbit(it, dt)) return;
                reached(current_);
                advance();
                continue;
            }
            if (!arrived_) {
                double lat = it.x * 1e-7 * pi / 180.0, lon = it.y * 1e-7 * pi / 180.0;
                if (it.x == 0 && it.y == 0) lat = lat_, lon = lon_;  // "here" (takeoff, land)
                // NAV_LAND: to above the spot at the altitude it has (ArduPilot, PX4), then down.
                const bool landing = it.command == MavCmd::nav_land;
                const double alt = landing ? (land_descending_ ? 0.0 : alt_) : item_alt(it);
                const double accept = it.param2 > 0 && it.command == MavCmd::nav_waypoint ? it.param2 : opt_.acceptance_m;
                if (!fly_leg_to(lat, lon, alt, dt, accept)) return;
                if (landing && !land_descending_) {
                    land_descending_ = true;  // above the spot: straight down next
                    continue;
                }
                arrived_ = true;
                hold_left_s_ = hold_time(it);
            }
            if (hold_left_s_ == std::numeric_limits<double>::infinity()) return;  // loiter unlimited
            if (hold_left_s_ > dt) {
                hold_left_s_ -= dt;
                return;
            }
            dt -= hold_left_s_;
            hold_left_s_ = 0;
            reached(current_);
            if (it.command == MavCmd::nav_land) {
                set_mode(Mode::landed);
                event("landed");
                return;
            }
            advance();
            if (dt <= 0) {
                if (current_ < items().size() && current_ <= last_item_) return;
                dt = 1e-9;  // let the loop see the end of the mission
            }
        }
    }

    /// The camera's items: the point it looks at, capturing (a vehicle_event each).
    void camera(const MissionItemInt& it) {
        if (it.command == do_set_roi_location) {
            EventInfo e{static_cast<std::int64_t>(current_), {}, {}, {}, {}};
            e.roi_lat_rad = deg2rad(it.x * 1e-7);
            e.roi_lon_rad = deg2rad(it.y * 1e-7);
            e.roi_alt_m = item_alt(it);
            event("roi_set", e);
        } else if (it.command == do_set_roi_none) {
            event("roi_cleared", EventInfo{static_cast<std::int64_t>(current_), {}, {}, {}, {}});
        } else if (it.command == image_start_capture) {
            EventInfo e{static_cast<std::int64_t>(current_), {}, {}, {}, {}};
            e.interval_s = it.param3 == 1.0f ? 0.0 : std::max(0.0f, it.param2);
            event("capture_started", e);
        } else if (it.command == image_stop_capture) {
            event("capture_stopped", EventInfo{static_cast<std::int64_t>(current_), {}, {}, {}, {}});
        } else if (skipped_command(it.command) && it.command != do_change_speed) {
            event("item_skipped", EventInfo{static_cast<std::int64_t>(current_), {}, {}, {}, {}});
        }
    }

    /// NAV_LOITER_TURNS with a radius (ArduPilot's circle): to the point of the circle nearest the
    /// vehicle, then param1 turns round the centre (clockwise for a positive param3), at the
    /// cruise speed. True when done, with `dt` reduced by the time it took.
    bool orbit(const MissionItemInt& it, double& dt) {
        const double clat = deg2rad(it.x * 1e-7), clon = deg2rad(it.y * 1e-7);
        const double r = std::fabs(static_cast<double>(it.param3));
        const double dir = it.param3 > 0 ? 1.0 : -1.0;
        const double alt = item_alt(it);
        const double h = opt_.home_alt_m + alt;
        const double rn = geo::meridian_radius_m(clat) + h, re = (geo::transverse_radius_m(clat) + h) * std::cos(clat);
        auto point = [&](double bearing) {  // flat earth about the centre (Groves (2013) eqs. 2.111, 2.112)
            return std::pair<double, double>(clat + r * std::cos(bearing) / rn,
                                             geo::wrap_lon_rad(clon + r * std::sin(bearing) / re));
        };
        if (!orbiting_) {
            if (!arrived_) {
                const Eigen::Vector3d d = offset_to(clat, clon, alt);  // from the vehicle to the centre
                orbit_bearing_ = d.head<2>().norm() > 1e-6 ? std::atan2(-d.y(), -d.x()) : 0.0;
                arrived_ = true;
            }
            const auto [elat, elon] = point(orbit_bearing_);
            if (!fly_leg_to(elat, elon, alt, dt, 0.0)) return false;
            orbiting_ = true;
            orbit_left_rad_ = std::max(0.0f, it.param1) * 2.0 * pi;
            // The orbit replaces the point where uav-sim joined the circle (nav-sim joins it at
            // the same point by itself: it would be one more stop), and no point is kept where it
            // ends (nav-sim ends on its own circle).
            if (flown_.size() > 1 && std::abs(flown_.back().lat_rad - elat) < 1e-12 &&
                std::abs(flown_.back().lon_rad - elon) < 1e-12 && std::abs(flown_.back().alt_m - alt) < 1e-6)
                flown_.pop_back();
            else
                flown_.back().depart_s = sim_t_ - dt;
            FlownPoint c{sim_t_ - dt, clat, clon, alt};
            c.orbit_turns = std::max(0.0f, it.param1);
            c.orbit_radius_m = r;
            c.orbit_ccw = dir < 0;
            flown_.push_back(c);
            moving_ = true;
            event("orbit_started", EventInfo{static_cast<std::int64_t>(current_), {}, {}, {}, {}});
        }
        const double rate = speed_mps_ / r;  // [rad/s]
        while (dt > 0 && orbit_left_rad_ > 0) {
            const double step = std::min({orbit_left_rad_, rate * dt, deg2rad(15.0)});
            orbit_bearing_ += dir * step;
            orbit_left_rad_ -= step;
            dt -= step / rate;
            const auto [plat, plon] = point(orbit_bearing_);
            lat_ = plat;
            lon_ = plon;
            alt_ = alt;
            v_n_ = Eigen::Vector3d(-std::sin(orbit_bearing_), std::cos(orbit_bearing_), 0.0) * dir * speed_mps_;
        }
        if (orbit_left_rad_ > 1e-12) return false;
        orbiting_ = false;
        v_n_.setZero();
        moving_ = false;
        flown_.back().depart_s = std::numeric_limits<double>::quiet_NaN();
        return true;
    }

    double hold_time(const MissionItemInt& it) const {
        switch (it.command) {
            case MavCmd::nav_waypoint: return std::max(0.0f, it.param1);
            case MavCmd::nav_loiter_time: return std::max(0.0f, it.param1);
            case MavCmd::nav_loiter_turns: {
                const double r = std::max(1.0, std::fabs(static_cast<double>(it.param3)));
                return std::max(0.0f, it.param1) * 2.0 * pi * r / speed_mps_;
            }
            case MavCmd::nav_loiter_unlim: return std::numeric_limits<double>::infinity();
            default: return 0.0;
        }
    }

    /// Distance from the vehicle to a shape, horizontally (flat earth about the vehicle) [m].
    double distance_to(const plan::Shape& sh) const {
        auto ne = [&](const plan::GeoPoint& p) {
            const Eigen::Vector3d d = offset_to(p.lat_rad, p.lon_rad, alt_);
            return Eigen::Vector2d(d.x(), d.y());
        };
        double best = std::numeric_limits<double>::infinity();
        if (sh.centre) best = std::max(0.0, ne(*sh.centre).norm() - sh.radius_m);
        for (const auto& ring : sh.polygons) {
            bool inside = false;
            for (std::size_t i = 0, j = ring.size() - 1; i < ring.size(); j = i++) {
                const Eigen::Vector2d a = ne(ring[j]), b = ne(ring[i]);
                const Eigen::Vector2d ab = b - a;
                const double t = std::clamp(-a.dot(ab) / std::max(ab.squaredNorm(), 1e-12), 0.0, 1.0);
                best = std::min(best, (a + t * ab).norm());
                if ((a.y() > 0) != (b.y() > 0) && 0 < a.x() + (b.x() - a.x()) * (0 - a.y()) / (b.y() - a.y()))
                    inside = !inside;  // ray along +north from the vehicle
            }
            if (inside) best = 0.0;
        }
        return best;
    }

    /// The simulated camera: maps world obstacles within sensor range at our altitude band.
    /// True if a new one was mapped.
    bool sense() {
        bool fresh = false;
        for (std::size_t i = 0; i < world_.size(); ++i) {
            if (seen_[i]) continue;
            const auto& sh = world_[i];
            if (alt_ < sh.bottom_m - opt_.clearance_m || alt_ > sh.top_m + opt_.clearance_m) continue;
            if (distance_to(sh) > opt_.sensor_range_m) continue;
            seen_[i] = true;
            known_.push_back(sh);
            fresh = true;
            std::string where;  // JSON string of Shape::where, which quotes the feature id
            for (char c : sh.where) {
                if (c == '"' || c == '\\') where += '\\';
                where += c;
            }
            event("obstacle_seen", EventInfo{{}, {}, {}, {}, std::string(where)});
        }
        return fresh;
    }

    /// Replans the rest of the leg to (lat, lon) around the mapped obstacles when they block it;
    /// logs a plan record. A leg that cannot be planned pauses the vehicle.
    void replan(double lat, double lon, double alt) {
        const Eigen::Vector3d d = offset_to(lat, lon, alt_);
        const double margin_m = std::max(100.0, 0.5 * d.head<2>().norm());
        const double dlat = margin_m / geo::meridian_radius_m(lat_);
        const double dlon = margin_m / (geo::transverse_radius_m(lat_) * std::cos(lat_));
        plan::EnvSpec spec;
        spec.lat_min_rad = std::min(lat_, lat) - dlat;
        spec.lat_max_rad = std::max(lat_, lat) + dlat;
        // West bound eastward (geo/longitude.hpp): the target unwrapped near the vehicle, so a
        // leg across 180 deg gets a narrow box across it (lon_max may exceed pi).
        const double lon_t = geo::unwrap_lon_rad(lon, lon_);
        spec.lon_min_rad = std::min(lon_, lon_t) - dlon;
        spec.lon_max_rad = std::max(lon_, lon_t) + dlon;
        spec.cell_m = opt_.cell_m;
        if (opt_.replan_3d) {  // over or around: layers from the ground to --max-alt-m
            spec.dims = 3;
            spec.layer_m = opt_.layer_m;
            spec.floor_m = 0.0;
            spec.ceiling_m = std::max({opt_.max_alt_m, alt_ + opt_.layer_m, alt + opt_.layer_m});
        } else {  // around, in the band of the leg's altitudes
            spec.dims = 2;
            spec.floor_m = std::min(alt_, alt) - 0.5;
            spec.ceiling_m = std::max(alt_, alt) + 0.5;
        }
        spec.clearance_m = opt_.clearance_m;
        const auto env = plan::build_environment(spec, known_);
        const auto a = env.geo.cell_of({lat_, lon_}, alt_);
        const auto b = env.geo.cell_of({lat, lon}, alt);
        if (!a || !b) return;
        if (plan::line_of_sight(env.grid, *a, *b)) return;  // the leg is still clear
        plan::PlanOptions po;
        po.smooth = true;
        const auto r = plan::plan(env.grid, *a, *b, algorithm_, po);
        rec::Plan pr;
        pr.from_seq = current_ > 0 ? current_ - 1 : 0;
        pr.to_seq = current_;
        pr.algo = plan::to_string(r.algorithm);
        pr.status = plan::to_string(r.status);
        pr.length_m = r.length_m;
        pr.expanded = static_cast<std::int64_t>(r.expanded);
        pr.turns = static_cast<std::int64_t>(r.turns.size() >= 2 ? r.turns.size() - 2 : 0);
        pr.time_s = r.time_s;
        out_.writer->write(pr);
        detour_.clear();
        if (!r.ok()) {
            resume_mode_ = mode_ == Mode::rtl ? Mode::rtl : Mode::active;  // continue goes on home, or on the mission
            set_mode(Mode::paused);
            event("blocked", EventInfo{static_cast<std::int64_t>(current_), {}, {}, {}, {}});
            return;
        }
        for (std::size_t i = 1; i + 1 < r.turns.size(); ++i) {
            const auto c = env.geo.centre_of(r.turns[i]);
            detour_.emplace_back(c.lat_rad, c.lon_rad, env.geo.altitude_of(r.turns[i].z));
        }
        event("replanned", EventInfo{static_cast<std::int64_t>(current_), {}, static_cast<std::int64_t>(detour_.size()), {}, {}});
    }

    /// Per-leg state back to the start of a leg (a new current item, mission, start, RTL).
    void begin_leg() {
        detour_.clear();
        leg_checked_ = false;
        arrived_ = false;
        hold_left_s_ = 0;
        land_descending_ = false;
        orbiting_ = false;
        current_dirty_ = true;
    }

    void advance() {
        ++current_;
        begin_leg();
    }

    /// Flies towards (lat, lon, alt) around what the camera has mapped (thesis 5.1): senses,
    /// replans the rest of the leg when something new is seen (and at the leg's start), and flies
    /// the detour's turns first. True on arrival (within accept_m); false when the step is used up
    /// or a leg that cannot be planned paused the vehicle. The mission's legs and the way home.
    bool fly_leg_to(double lat, double lon, double alt, double& dt, double accept_m) {
        const Mode mode = mode_;
        for (;;) {
            const bool fresh = sense();
            if ((fresh || !leg_checked_) && !known_.empty()) replan(lat, lon, alt);
            if (mode_ != mode) {  // blocked: paused; checked again on continue, not flown through
                leg_checked_ = false;
                return false;
            }
            leg_checked_ = true;
            if (detour_.empty()) break;
            const auto [dlat, dlon, dalt] = detour_.front();
            if (!fly_to(dlat, dlon, opt_.replan_3d ? dalt : alt, dt, 0.0)) return false;
            detour_.pop_front();
            event("detour", EventInfo{static_cast<std::int64_t>(current_), {}, {}, {}, {}});
        }
        return fly_to(lat, lon, alt, dt, accept_m);
    }

    void reached(std::uint16_t seq) {
        link::MissionItemReached r;
        r.seq = seq;
        if (conn_->transport().has_peer()) conn_->send(r);
        event("reached", EventInfo{static_cast<std::int64_t>(seq), {}, {}, {}, {}});
    }

    void heartbeat() {
        link::Heartbeat hb;
        hb.type = link::mav_type::quadrotor;
        hb.autopilot = opt_.ardupilot ? link::mav_autopilot::ardupilotmega : link::mav_autopilot::generic;
        hb.base_mode = link::mav_mode_flag::custom_mode_enabled;
        const bool flying = mode_ == Mode::active || mode_ == Mode::paused || mode_ == Mode::rtl || mode_ == Mode::complete;
        if (flying) hb.base_mode |= link::mav_mode_flag::safety_armed | link::mav_mode_flag::auto_enabled;
        hb.system_status = flying ? link::mav_state::active : link::mav_state::standby;
        hb.custom_mode = static_cast<std::uint32_t>(mode_);
        conn_->send(hb);
    }

    void send_current() {
        if (!conn_->transport().has_peer()) return;
        link::MissionCurrent m;
        m.seq = current_;
        m.total = static_cast<std::uint16_t>(items().size());
        if (items().empty()) m.mission_state = MissionState::no_mission;
        else if (mode_ == Mode::idle || (mode_ == Mode::landed && !flew_)) m.mission_state = MissionState::not_started;
        else if (mode_ == Mode::active) m.mission_state = MissionState::active;
        else if (mode_ == Mode::paused) m.mission_state = MissionState::paused;
        else if (mode_ == Mode::complete || current_ >= items().size()) m.mission_state = MissionState::complete;
        else m.mission_state = MissionState::paused;
        m.mission_mode = mode_ == Mode::active || mode_ == Mode::paused ? 1 : 0;
        m.mission_id = server_->plan_id(MissionType::mission);
        m.fence_id = server_->plan_id(MissionType::fence);
        m.rally_points_id = server_->plan_id(MissionType::rally);
        conn_->send(m);
        current_dirty_ = false;
    }

    void position() {
        link::GlobalPositionInt p;
        p.time_boot_ms = static_cast<std::uint32_t>(sim_t_ * 1000.0);
        p.lat_degE7 = static_cast<std::int32_t>(std::lround(rad2deg(lat_) * 1e7));
        p.lon_degE7 = static_cast<std::int32_t>(std::lround(rad2deg(lon_) * 1e7));
        p.alt_mm = static_cast<std::int32_t>(std::lround((opt_.home_alt_m + alt_) * 1000.0));
        p.relative_alt_mm = static_cast<std::int32_t>(std::lround(alt_ * 1000.0));
        p.vx_cmps = static_cast<std::int16_t>(std::lround(v_n_.x() * 100.0));
        p.vy_cmps = static_cast<std::int16_t>(std::lround(v_n_.y() * 100.0));
        p.vz_cmps = static_cast<std::int16_t>(std::lround(v_n_.z() * 100.0));
        p.hdg_cdeg = 65535;
        if (v_n_.head<2>().norm() > 0.01) {
            double h = rad2deg(std::atan2(v_n_.y(), v_n_.x()));
            if (h < 0) h += 360.0;
            p.hdg_cdeg = static_cast<std::uint16_t>(std::lround(h * 100.0) % 36000);
        }
        conn_->send(p);
    }

    /// HOME_POSITION: home on the ground (altitude --home-alt-m above MSL), level.
    void home_position() {
        link::HomePosition h;
        h.lat_degE7 = static_cast<std::int32_t>(std::lround(rad2deg(home_lat_) * 1e7));
        h.lon_degE7 = static_cast<std::int32_t>(std::lround(rad2deg(home_lon_) * 1e7));
        h.alt_mm = static_cast<std::int32_t>(std::lround(opt_.home_alt_m * 1000.0));
        h.q = {1.0f, 0.0f, 0.0f, 0.0f};
        h.time_usec = static_cast<std::uint64_t>(sim_t_ * 1e6);
        conn_->send(h);
    }

    /// AUTOPILOT_VERSION: what this vehicle speaks (MISSION_ITEM_INT, fence and rally mission types).
    void autopilot_version() {
        namespace cap = link::mav_protocol_capability;
        link::AutopilotVersion v;
        v.capabilities = cap::mission_int | cap::mavlink2 | cap::mission_fence | cap::mission_rally;
        conn_->send(v);
    }

    /// Default period of a message stream: GLOBAL_POSITION_INT at --telemetry-hz, MISSION_CURRENT
    /// at 1 Hz, HOME_POSITION off (sent on request).
    Clock::duration default_period(std::uint32_t msgid) const {
        if (msgid == link::GlobalPositionInt::id)
            return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / std::max(opt_.telemetry_hz, 0.1)));
        if (msgid == link::MissionCurrent::id) return std::chrono::seconds(1);
        return Clock::duration::zero();
    }

    /// Home from way-point 0 of --mission, or --home-lat-deg/--home-lon-deg; there is no default.
    static std::pair<double, double> home_of(const UavSimOptions& o) {
        const bool given = o.home_lat_deg || o.home_lon_deg;
        if (!o.mission_path.empty() && given)
            throw core::UsageError("give the home by --mission or by --home-lat-deg/--home-lon-deg, not both");
        if (!o.mission_path.empty()) {
            cli::Common c;
            core::NullReporter quiet;  // only home is wanted: what the items say does not matter here
            const MissionPlan plan = read_plan(o.mission_path, c, quiet, {}, true);
            const rec::Waypoint& w0 = plan.waypoints.front();
            if (w0.seq != 0) throw core::DataError(o.mission_path, "no way-point 0 (home) to take the vehicle's home from");
            return {w0.lat_rad, w0.lon_rad};
        }
        if (!o.home_lat_deg || !o.home_lon_deg)
            throw core::UsageError("give the vehicle's home: --mission FILE (its way-point 0) or --home-lat-deg and "
                                   "--home-lon-deg (there is no default: a mission far from home would be flown there)");
        return {deg2rad(*o.home_lat_deg), deg2rad(*o.home_lon_deg)};
    }

    /// Extra fields of a vehicle_event record.
    struct EventInfo {
        std::optional<std::int64_t> seq, count, turns;
        std::optional<std::string> mission_type, shape;
        std::optional<double> roi_lat_rad{}, roi_lon_rad{}, roi_alt_m{}, interval_s{};  ///< camera events
    };

    /// One vehicle_event record: simulated time (to the ms), event, mode, position, extras.
    void event(std::string_view what) { event(what, EventInfo()); }
    void event(std::string_view what, const EventInfo& extra) {
        rec::VehicleEvent e;
        e.t_s = std::round(sim_t_ * 1000.0) / 1000.0;
        e.event = std::string(what);
        e.mode = std::string(mode_name(mode_));
        e.lat_rad = lat_;
        e.lon_rad = lon_;
        e.alt_m = alt_;
        e.seq = extra.seq;
        e.count = extra.count;
        e.turns = extra.turns;
        e.mission_type = extra.mission_type;
        e.shape = extra.shape;
        e.roi_lat_rad = extra.roi_lat_rad;
        e.roi_lon_rad = extra.roi_lon_rad;
        e.roi_alt_m = extra.roi_alt_m;
        e.interval_s = extra.interval_s;
        out_.writer->write(rec::Record(e));
        std::string detail;
        if (e.seq) detail += fmt::format(" seq {}", *e.seq);
        if (e.count) detail += fmt::format(" count {}", *e.count);
        if (e.turns) detail += fmt::format(" turns {}", *e.turns);
        if (e.mission_type) detail += " " + *e.mission_type;
        if (e.shape) detail += " " + *e.shape;
        report_.info(fmt::format("{}{}", what, detail));
    }

    UavSimOptions opt_;
    core::Reporter& report_;
    std::unique_ptr<link::Connection> conn_;
    std::unique_ptr<link::MissionServer> server_;
    Output out_;
    double lat_ = 0, lon_ = 0, alt_ = 0;       ///< position [rad, rad, m above home]
    double home_lat_ = 0, home_lon_ = 0;       ///< [rad]
    Eigen::Vector3d v_n_ = Eigen::Vector3d::Zero();  ///< v_eb_n [m/s]
    double sim_t_ = 0;                          ///< simulated time since boot [s]
    std::vector<FlownPoint> flown_;             ///< where the vehicle stopped or turned
    bool moving_ = false;                       ///< on a leg (flown_.back() left)
    Mode mode_ = Mode::idle;
    Mode resume_mode_ = Mode::active;
    std::uint16_t current_ = 0;
    std::uint16_t last_item_ = 65535;
    bool arrived_ = false;
    double hold_left_s_ = 0;
    double speed_mps_ = 0;  ///< cruise speed now: --speed-mps, changed by DO_CHANGE_SPEED [m/s]
    bool rtl_landing_ = false;
    bool land_descending_ = false;  ///< a NAV_LAND item: above its spot, descending
    bool orbiting_ = false;         ///< a NAV_LOITER_TURNS item: on its circle
    double orbit_bearing_ = 0;      ///< bearing of the vehicle from the circle's centre [rad]
    double orbit_left_rad_ = 0;     ///< angle still to fly round it [rad]
    std::map<std::uint16_t, int> jumps_;  ///< DO_JUMP item -> jumps made
    bool flew_ = false;
    bool current_dirty_ = true;
    std::vector<plan::Shape> world_;            ///< obstacles of --world (unknown to the mission)
    std::vector<bool> seen_;                    ///< world_[i] mapped by the camera
    std::vector<plan::Shape> known_;            ///< mapped obstacles
    std::deque<std::tuple<double, double, double>> detour_;  ///< turn points around them [rad, rad, m]
    plan::Algorithm algorithm_ = plan::Algorithm::elos;
    bool leg_checked_ = false;                  ///< the current leg was checked against known_
    Clock::duration pos_period_{}, cur_period_{}, home_period_{};  ///< message streams; zero: off
    bool send_version_ = false, send_home_ = false;  ///< requested, sent after the COMMAND_ACK
};

}  // namespace

int uav_sim(const UavSimOptions& opt, const cli::Common& common, core::Reporter& report) {
    Vehicle v(opt, common, report);
    return v.run();
}

}  // namespace ohby::app
