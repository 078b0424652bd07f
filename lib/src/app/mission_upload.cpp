// mission-upload: start, stop, continue, cancel, download and status of a mission on a vehicle
// over MAVLink (thesis Table 3), with the mission-stream <-> MAVLink item mapping.
#include "ohby/app/mission_upload.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <functional>
#include <iterator>

#include <fmt/format.h>

#include "ohby/app/mission_edit.hpp"
#include "ohby/app/streams.hpp"
#include "ohby/core/error.hpp"
#include "ohby/core/units.hpp"
#include "ohby/geo/longitude.hpp"
#include "ohby/geo/wgs84.hpp"
#include "ohby/link/connection.hpp"
#include "ohby/link/mission_client.hpp"
#include "ohby/link/signing.hpp"
#include "ohby/mission/formats.hpp"
#include "ohby/mission/mavlink.hpp"

namespace ohby::app {

using core::deg2rad;
using core::rad2deg;
using link::MavCmd;
using link::MavFrame;
using link::MissionItemInt;
using link::MissionType;
using link::type_word;
using std::chrono::milliseconds;

namespace {

std::int32_t e7(double rad) { return static_cast<std::int32_t>(std::lround(rad2deg(rad) * 1e7)); }
/// A longitude as MAVLink's 1e-7 deg integer, in [-180, 180] deg (a bound written past 180 wraps).
std::int32_t lon_e7(double lon_rad) { return e7(geo::wrap_lon_rad(lon_rad)); }
double from_e7(std::int32_t v) { return deg2rad(v / 1e7); }

/// A MISSION_ITEM_INT from the mission library's item (degrees to 1e-7 deg integers).
MissionItemInt item_int(const mission::MavItem& m) {
    MissionItemInt it;
    it.command = static_cast<MavCmd>(m.command);
    it.frame = static_cast<MavFrame>(m.frame);
    it.param1 = static_cast<float>(m.p[0]);
    it.param2 = static_cast<float>(m.p[1]);
    it.param3 = static_cast<float>(m.p[2]);
    it.param4 = static_cast<float>(m.p[3]);
    it.x = static_cast<std::int32_t>(std::lround(m.lat_deg * 1e7));
    it.y = static_cast<std::int32_t>(std::lround(m.lon_deg * 1e7));
    it.z = static_cast<float>(m.alt_m);
    it.autocontinue = m.autocontinue ? 1 : 0;
    if (!mission::mav::global_frame(m.frame)) {  // x, y are parameters, not 1e-7 deg (common.xml MISSION_ITEM_INT)
        it.x = static_cast<std::int32_t>(std::llround(m.lat_deg));
        it.y = static_cast<std::int32_t>(std::llround(m.lon_deg));
    }
    return it;
}

/// The mission library's item of a MISSION_ITEM_INT (1e-7 deg integers to degrees in global
/// frames: the degree double nearest, as rally_from_items reads them).
mission::MavItem mav_item(const MissionItemInt& it) {
    mission::MavItem m;
    m.command = static_cast<int>(it.command);
    m.frame = static_cast<int>(it.frame);
    m.p[0] = it.param1;
    m.p[1] = it.param2;
    m.p[2] = it.param3;
    m.p[3] = it.param4;
    const bool global = mission::mav::global_frame(m.frame);
    m.lat_deg = global ? it.x / 1e7 : it.x;
    m.lon_deg = global ? it.y / 1e7 : it.y;
    m.alt_m = it.z;
    m.autocontinue = it.autocontinue != 0;
    return m;
}

MissionItemInt vertex(MavCmd cmd, std::size_t n, double lat_rad, double lon_rad) {
    MissionItemInt it;
    it.command = cmd;
    it.frame = MavFrame::global;
    it.param1 = static_cast<float>(n);
    it.x = e7(lat_rad);
    it.y = lon_e7(lon_rad);
    return it;
}

/// The interchange format of a mission file that is not a record stream: .plan or .waypoints by
/// extension, else by content ("QGC WPL", a JSON "fileType": "Plan"); nullopt for a record stream.
std::optional<mission::Interchange> interchange_of(const std::string& path, std::string* text) {
    if (path == "-") return std::nullopt;
    auto ends = [&](std::string_view e) {
        return path.size() >= e.size() && path.compare(path.size() - e.size(), e.size(), e) == 0;
    };
    if (ends(".jsonl") || ends(".csv")) return std::nullopt;
    std::ifstream f(path, std::ios::binary);
    if (!f) return std::nullopt;  // open_input reports it
    text->assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
    if (ends(".plan")) return mission::Interchange::plan;
    if (ends(".waypoints")) return mission::Interchange::wpl;
    const auto detected = mission::detect_interchange(*text);
    if (detected == mission::Interchange::wpl) return detected;
    if (detected == mission::Interchange::plan && text->find("\"fileType\"") != std::string::npos) return detected;
    return std::nullopt;
}

}  // namespace

MissionPlan read_plan(const std::string& path, const cli::Common& common, core::Reporter& report,
                      const std::string& save, bool skip_unsupported) {
    MissionPlan plan;
    std::string text;
    std::optional<mission::Document> imported;
    std::vector<rec::Record> all;
    if (const auto format = interchange_of(path, &text)) {
        // The importer of mission-edit: what `mission-edit import` reads is what is uploaded.
        mission::ImportOptions io;
        io.skip_unsupported = skip_unsupported;
        mission::Imported im = mission::import_mission(text, *format, path, io);
        for (const auto& w : im.warnings) report.warn(w);
        plan.mission = im.doc.mission;
        plan.waypoints = im.doc.waypoints;
        plan.nofly = im.doc.noflies;
        plan.rally = im.doc.rallies;
        plan.obstacles = im.doc.obstacles;
        imported = std::move(im.doc);
    } else {
        auto in = open_input(path, common, report);
        rec::Record r;
        while (in.reader->next(r)) {
            if (auto* m = std::get_if<rec::Mission>(&r)) {
                if (plan.mission) throw core::DataError(in.reader->where(), "a second mission record");
                plan.mission = *m;
            } else if (auto* w = std::get_if<rec::Waypoint>(&r)) {
                plan.waypoints.push_back(*w);
            } else if (auto* z = std::get_if<rec::Nofly>(&r)) {
                plan.nofly.push_back(*z);
            } else if (auto* p = std::get_if<rec::Rally>(&r)) {
                plan.rally.push_back(*p);
            } else if (auto* o = std::get_if<rec::Obstacle>(&r)) {
                plan.obstacles.push_back(*o);
            }
            if (!save.empty()) all.push_back(r);
        }
    }
    std::stable_sort(plan.waypoints.begin(), plan.waypoints.end(),
                     [](const rec::Waypoint& a, const rec::Waypoint& b) { return a.seq < b.seq; });
    for (std::size_t i = 1; i < plan.waypoints.size(); ++i)
        if (plan.waypoints[i].seq == plan.waypoints[i - 1].seq)
            throw core::DataError(path, fmt::format("way-point seq {} appears twice", plan.waypoints[i].seq));
    if (plan.waypoints.empty()) throw core::DataError(path, "no waypoint records");
    std::stable_sort(plan.rally.begin(), plan.rally.end(), [](const rec::Rally& a, const rec::Rally& b) { return a.seq < b.seq; });
    for (std::size_t i = 1; i < plan.rally.size(); ++i)
        if (plan.rally[i].seq == plan.rally[i - 1].seq)
            throw core::DataError(path, fmt::format("rally seq {} appears twice", plan.rally[i].seq));
    if (save.empty()) return plan;
    // Saved before the link is touched, so it survives a failed upload.
    if (imported) {
        io::Output out(save);
        out.write(mission_stream(*imported));
        out.close();
    } else {
        cli::Common c = common;
        c.output = save;
        auto out = open_output(c, "mission-upload", "mission");
        for (const auto& x : all) out.writer->write(x);
        out.writer->finish();
    }
    return plan;
}

namespace {

link::MissionClientOptions client_options(const MissionUploadOptions& o) {
    link::MissionClientOptions c;
    c.target_system = static_cast<std::uint8_t>(o.target_system);
    c.handshake_timeout = milliseconds(o.timeout_ms);
    c.item_timeout = milliseconds(o.item_timeout_ms);
    c.retries = o.retries;
    c.heartbeat_timeout = milliseconds(o.heartbeat_timeout_ms);
    return c;
}

MissionType parse_type(const std::string& s) {
    if (s == "mission") return MissionType::mission;
    if (s == "fence") return MissionType::fence;
    if (s == "rally") return MissionType::rally;
    throw core::UsageError(fmt::format("unknown mission type \"{}\" (mission, fence, rally)", s));
}

std::string_view state_name(link::MissionState s) {
    switch (s) {
        case link::MissionState::unknown: return "unknown";
        case link::MissionState::no_mission: return "no_mission";
        case link::MissionState::not_started: return "not_started";
        case link::MissionState::active: return "active";
        case link::MissionState::paused: return "paused";
        case link::MissionState::complete: return "complete";
    }
    return "unknown";
}

/// A place the pre-flight check compares: the vehicle's home or position. [rad]
struct Place {
    double lat_rad = 0.0, lon_rad = 0.0;
    std::string what;   ///< "home (HOME_POSITION)", "position (GLOBAL_POSITION_INT)"
    double alt_m = 0.0; ///< above home [m]
};

/// Straight-line distance between two points on the ellipsoid (heights 0), through ECEF
/// (Groves (2013) eq. 2.112): within 0.01 % of the surface distance up to 300 km. [m]
double distance_m(double lat1_rad, double lon1_rad, double lat2_rad, double lon2_rad) {
    return (geo::llh_to_ecef({lat1_rad, lon1_rad, 0.0}) - geo::llh_to_ecef({lat2_rad, lon2_rad, 0.0})).norm();
}

std::string distance_text(double d_m) { return d_m >= 10000.0 ? fmt::format("{:.1f} km", d_m / 1000.0) : fmt::format("{:.0f} m", d_m); }

std::string join(const std::vector<std::string>& v, std::string_view sep) {
    std::string s;
    for (const auto& x : v) s += (s.empty() ? "" : std::string(sep)) + x;
    return s;
}

class Session {
public:
    Session(const MissionUploadOptions& o, const cli::Common& common, core::Reporter& report)
        : opt_(o), common_(common), report_(report) {}

    ~Session() {
        if (!client_) return;
        const auto& s = client_->stats();
        const auto& c = conn_->stats();
        report_.info(fmt::format("link: {} frames sent, {} accepted, {} refused unsigned, {} bad signature, "
                                 "{} replayed or stale timestamp; {} resends, {} duplicates ignored, "
                                 "{} NACKs tolerated",
                                 c.frames_sent, c.frames_accepted, c.rejected_unsigned, c.rejected_bad_signature,
                                 c.rejected_timestamp, s.resends, s.duplicates_ignored, s.nacks_tolerated));
    }

    /// Runs a command; a link failure after the vehicle was heard is reported with the step that
    /// failed, what the vehicle holds now and whether it is flying (same exit status).
    int run(int (Session::*command)()) {
        try {
            return (this->*command)();
        } catch (const core::Error& e) {
            const auto st = e.status();
            const bool link_failure = st == core::Status::unavailable || st == core::Status::io ||
                                      st == core::Status::temp_fail || st == core::Status::protocol;
            if (!link_failure) throw;
            if (!connected_) throw core::Error(st, e.where(), e.message() + "; nothing was sent");
            throw core::Error(st, e.where(), e.message() + "; " + outcome());
        }
    }

    int start() {
        auto plan = read_plan(common_.input, common_, report_, opt_.save, opt_.skip_unsupported);
        check_items(plan);
        const auto fence = opt_.no_fence ? std::vector<MissionItemInt>{} : fence_items(plan);
        const auto rally = opt_.no_rally ? std::vector<MissionItemInt>{} : rally_items(plan);
        connect();
        negotiate(true, true, {link::GlobalPositionInt::id, link::MissionCurrent::id});
        require_mission_int();
        preflight(plan, true);
        const auto items = mission_items(plan, home_at_0());
        upload_extra(fence, MissionType::fence, false);
        upload_extra(rally, MissionType::rally, false);
        step_ = "mission upload";
        upload_verified(items, MissionType::mission);
        step_ = "MAV_CMD_MISSION_START";
        const std::uint16_t first = home_at_0() ? 1 : 0;
        confirmed([&] { client_->start_mission(first, static_cast<std::uint16_t>(items.size() - 1)); },
                  link::MissionState::active);
        started_ = true;
        report_.info("mission started");
        return finish();
    }

    int stop() {
        connect();
        step_ = "pause (MAV_CMD_DO_PAUSE_CONTINUE 0)";  // first: the vehicle holds as soon as it can
        confirmed([&] { client_->pause(); }, link::MissionState::paused);
        negotiate(false, true, {link::GlobalPositionInt::id, link::MissionCurrent::id});
        step_ = "MISSION_CURRENT after the pause";
        const auto cur = client_->wait_current(milliseconds(opt_.timeout_ms * (opt_.retries + 1)));
        const auto pos = position_after_pause();
        step_ = "mission download";
        const auto items = client_->download(MissionType::mission);
        std::size_t first = cur.seq;
        if (home_at_0() && first == 0) first = 1;
        if (cur.mission_state == link::MissionState::complete || cur.mission_state == link::MissionState::no_mission)
            first = items.size();
        rec::Waypoint here;
        here.seq = 0;
        if (pos) {
            here.lat_rad = from_e7(pos->lat_degE7);
            here.lon_rad = from_e7(pos->lon_degE7);
            here.alt_m = pos->relative_alt_mm / 1000.0;
            report_.info(fmt::format("paused at item {} of {} ({})", cur.seq, items.size(), state_name(cur.mission_state)));
        } else {
            here = stand_in_for_position(items, first);
            report_.warn(fmt::format("paused at item {} of {} ({}), position unknown (the vehicle sent no "
                                     "GLOBAL_POSITION_INT): way-point 0 of the remaining mission is {}, not where it holds",
                                     cur.seq, items.size(), state_name(cur.mission_state), stand_in_));
        }
        write_mission(here, waypoints_from_items(items, first, 1, here, false));
        return 0;
    }

    int resume() {
        connect();
        negotiate(opt_.input_given, opt_.input_given, {link::GlobalPositionInt::id, link::MissionCurrent::id});
        if (opt_.input_given) {
            auto plan = read_plan(common_.input, common_, report_, opt_.save, opt_.skip_unsupported);
            check_items(plan);
            require_mission_int();
            preflight(plan, false);
            const auto items = mission_items(plan, home_at_0());
            // Fence and rally points of the changed plan go up too, as with start.
            if (!opt_.no_fence) upload_extra(fence_items(plan), MissionType::fence, true);
            if (!opt_.no_rally) upload_extra(rally_items(plan), MissionType::rally, true);
            step_ = "mission download (compare)";
            const auto on_vehicle = client_->download(MissionType::mission);
            if (link::same_items(items, on_vehicle)) {
                report_.info("same mission as on the vehicle: continue signal only");
            } else {
                step_ = "mission upload";
                upload_verified(items, MissionType::mission);
                step_ = "MISSION_SET_CURRENT";
                client_->set_current(home_at_0() ? 1 : 0);
            }
        }
        step_ = "continue (MAV_CMD_DO_PAUSE_CONTINUE 1)";
        confirmed([&] { client_->resume(); }, link::MissionState::active);
        started_ = true;
        report_.info("mission continued");
        return finish();
    }

    int cancel() {
        connect();
        // Each step is tried even when one before it failed: a vehicle that missed the pause or
        // the clear still gets the RTL.
        std::vector<std::string> failed;
        std::optional<core::Status> status;
        auto attempt = [&](const std::string& step, const std::function<void()>& f) {
            step_ = step;
            try {
                f();
                return true;
            } catch (const core::Error& e) {
                if (e.status() == core::Status::unavailable) throw;  // silent: nothing more gets through
                failed.push_back(step + ": " + e.message());
                if (!status) status = e.status();
                return false;
            }
        };
        attempt("pause (MAV_CMD_DO_PAUSE_CONTINUE 0)", [&] { confirmed([&] { client_->pause(); }, link::MissionState::paused); });
        mission_touched_ = true;  // the clear is begun next, whether or not the pause was confirmed
        attempt("clear (MISSION_CLEAR_ALL)", [&] { clear_confirmed(); });
        bool rtl = false;
        if (opt_.rtl) rtl = attempt("MAV_CMD_NAV_RETURN_TO_LAUNCH", [&] { client_->return_to_launch(); });
        if (!status) {
            report_.info(opt_.rtl ? "mission cancelled, returning to launch" : "mission cancelled, holding position");
            return 0;
        }
        std::string text = "cancel: " + join(failed, "; ");
        if (rtl) text += "; MAV_CMD_NAV_RETURN_TO_LAUNCH was sent anyway and acknowledged: the vehicle is returning to launch";
        step_ = failed.front().substr(0, failed.front().find(':'));
        throw core::Error(*status, opt_.link, text);
    }

    int download() {
        connect();
        const auto type = parse_type(opt_.mission_type);
        negotiate(type != MissionType::mission, type == MissionType::mission, {});
        if (type != MissionType::mission && !capable(type))
            throw core::UnavailableError(opt_.link, fmt::format("{} download: the vehicle has no {} protocol "
                                                                "(AUTOPILOT_VERSION lacks MAV_PROTOCOL_CAPABILITY_MISSION_{})",
                                                                type_word(type), type_word(type), link::to_string(type)));
        step_ = type_word(type) + " download";
        const auto items = client_->download(type);
        if (type == MissionType::mission) {
            std::size_t first = 0;
            rec::Waypoint home = download_home(items, first);
            write_mission(home, waypoints_from_items(items, first, 1, home));
            return 0;
        }
        if (type == MissionType::rally) {  // rally records, as mission-edit writes them
            auto out = open_output(common_, "mission-upload", "rally");
            for (const auto& r : rally_from_items(items)) out.writer->write(r);
            out.writer->finish();
            return 0;
        }
        auto out = open_output(common_, "mission-upload", "mission_item");
        for (const auto& it : items) out.writer->write(item_record(it));
        out.writer->finish();
        return 0;
    }

    int status() {
        connect();
        negotiate(false, false, {link::GlobalPositionInt::id, link::MissionCurrent::id});
        auto out = open_output(common_, "mission-upload", "telemetry", true);
        const auto t0 = std::chrono::steady_clock::now();
        auto last_heard = t0;
        for (;;) {
            const auto now = std::chrono::steady_clock::now();
            if (opt_.duration_s > 0 && now - t0 >= std::chrono::duration<double>(opt_.duration_s)) break;
            if (now - last_heard > milliseconds(opt_.heartbeat_timeout_ms))
                throw core::UnavailableError(opt_.link, fmt::format("vehicle silent for {} ms", opt_.heartbeat_timeout_ms));
            auto f = client_->poll(milliseconds(100));
            if (!f) continue;
            last_heard = std::chrono::steady_clock::now();
            rec::Other o;
            if (auto p = link::try_decode<link::GlobalPositionInt>(*f)) {
                o.type = "vehicle_position";
                o.fields = {{"t_s", fmt::format("{}", p->time_boot_ms / 1000.0)},
                            {"lat_deg", fmt::format("{}", p->lat_degE7 * 1e-7)},
                            {"lon_deg", fmt::format("{}", p->lon_degE7 * 1e-7)},
                            {"alt_m", fmt::format("{}", p->alt_mm / 1000.0)},
                            {"relative_alt_m", fmt::format("{}", p->relative_alt_mm / 1000.0)},
                            {"vn_mps", fmt::format("{}", p->vx_cmps / 100.0)},
                            {"ve_mps", fmt::format("{}", p->vy_cmps / 100.0)},
                            {"vd_mps", fmt::format("{}", p->vz_cmps / 100.0)}};
                if (p->hdg_cdeg != 65535) o.fields.emplace_back("hdg_deg", fmt::format("{}", p->hdg_cdeg / 100.0));
            } else if (auto c = link::try_decode<link::MissionCurrent>(*f)) {
                o.type = "mission_current";
                o.fields = {{"seq", std::to_string(c->seq)},
                            {"total", std::to_string(c->total)},
                            {"state", fmt::format("\"{}\"", state_name(c->mission_state))}};
            } else if (auto r = link::try_decode<link::MissionItemReached>(*f)) {
                o.type = "item_reached";
                o.fields = {{"seq", std::to_string(r->seq)}};
            } else {
                continue;
            }
            out.writer->write(o);
        }
        out.writer->finish();
        return 0;
    }

private:
    /// Opens the link and waits for the vehicle's heartbeat (core::UnavailableError without one).
    void connect() {
        link::ConnectionOptions co;
        co.sysid = static_cast<std::uint8_t>(opt_.sysid);
        co.compid = static_cast<std::uint8_t>(opt_.compid);
        if (!opt_.signing_key.empty()) co.signing_key = link::read_signing_key_file(opt_.signing_key);
        if (opt_.require_signing && !co.signing_key) throw core::UsageError("--require-signing needs --signing-key");
        co.require_signing = opt_.require_signing;
        conn_ = std::make_unique<link::Connection>(link::open_link(opt_.link), co);
        client_ = std::make_unique<link::MissionClient>(*conn_, client_options(opt_));
        step_ = "heartbeat";
        const auto hb = client_->wait_heartbeat();
        connected_ = true;
        report_.info(fmt::format("vehicle {} (type {}, autopilot {}) on {}", client_->options().target_system,
                                 hb.type, hb.autopilot, opt_.link));
        if (!opt_.home_at_0 && home_at_0()) report_.info("ArduPilot heartbeat: item 0 is home (as with --home-at-0)");
    }

    /// Item 0 is home: --home-at-0, or an ArduPilot vehicle (ArduPilot keeps home in item 0).
    bool home_at_0() const {
        const auto& hb = client_->telemetry().heartbeat;
        return opt_.home_at_0 || (hb && hb->autopilot == link::mav_autopilot::ardupilotmega);
    }

    /// What the command needs from the vehicle: AUTOPILOT_VERSION (capabilities), HOME_POSITION
    /// once, and the message streams `streams` (SET_MESSAGE_INTERVAL). Optional: a vehicle that
    /// refuses or ignores them is used without.
    void negotiate(bool version, bool home, const std::vector<std::uint32_t>& streams) {
        step_ = "message requests";
        std::vector<link::StreamRequest> req;
        if (version) req.push_back({link::AutopilotVersion::id, 0, {}});
        if (home) req.push_back({link::HomePosition::id, 0, {}});
        for (auto id : streams) {
            const std::int32_t us = id == link::GlobalPositionInt::id ? 250000 : 1000000;  // 4 Hz position, 1 Hz others
            req.push_back({id, us, {}});
        }
        client_->request_messages(req);
        for (const auto& r : req) {
            if (r.msgid == link::GlobalPositionInt::id) position_streamed_ = r.result == link::MavResult::accepted;
            const std::string what = r.interval_us ? fmt::format("interval of message {}", r.msgid)
                                                   : fmt::format("message {}", r.msgid);
            const auto& t = client_->telemetry();
            const bool arrived = (r.msgid == link::AutopilotVersion::id && t.version) ||
                                 (r.msgid == link::HomePosition::id && t.home);
            report_.info(fmt::format("{}: {}{}", what,
                                     r.result ? std::string(link::to_string(*r.result)) : std::string("no answer"),
                                     arrived ? ", received" : ""));
        }
        const auto& t = client_->telemetry();
        if (version && t.version)
            report_.info(fmt::format("AUTOPILOT_VERSION: capabilities {:#x}", t.version->capabilities));
        else if (version)
            report_.info("no AUTOPILOT_VERSION: capabilities unknown (fence and rally are tried)");
    }

    /// The vehicle speaks the mission protocol for `type`: by AUTOPILOT_VERSION when it sent one.
    bool capable(MissionType type) const {
        if (no_mission_types_) return false;
        const auto& v = client_->telemetry().version;
        if (!v) return true;
        namespace cap = link::mav_protocol_capability;
        return type == MissionType::fence ? (v->capabilities & cap::mission_fence) != 0
             : type == MissionType::rally ? (v->capabilities & cap::mission_rally) != 0
                                          : true;
    }

    void require_mission_int() const {
        const auto& v = client_->telemetry().version;
        if (v && !(v->capabilities & link::mav_protocol_capability::mission_int))
            throw core::UnavailableError(opt_.link, "the vehicle does not speak MISSION_ITEM_INT (AUTOPILOT_VERSION "
                                                    "lacks MAV_PROTOCOL_CAPABILITY_MISSION_INT): nothing was sent");
    }

    /// Every item the plan maps to, checked before the link is touched (both home conventions).
    void check_items(const MissionPlan& plan) const {
        if (mission_items(plan, false).empty()) throw core::DataError(common_.input, "no way-point to fly (only home)");
        mission_items(plan, true);
    }

    /// Fence or rally items of the plan: skipped (and named in the final warning) when the
    /// vehicle has no such protocol, by AUTOPILOT_VERSION or by answering with a mission
    /// transfer. `refresh` (continue): nothing is sent when the vehicle has these items already.
    void upload_extra(const std::vector<MissionItemInt>& want, MissionType type, bool refresh) {
        const std::string what = fmt::format("{} ({} item{})", type_word(type), want.size(), want.size() == 1 ? "" : "s");
        if (want.empty() && !refresh) return;
        if (!capable(type)) {
            if (!want.empty()) skipped_.push_back(what);
            return;
        }
        try {
            step_ = type_word(type) + " download (compare)";
            if (refresh) {
                const auto have = client_->download(type);
                if (link::same_items(want, have)) return;
                if (want.empty()) {
                    // As a stopped mission's remaining way-points: they carry no fence or rally records.
                    report_.info(fmt::format("the plan has no {} items; the vehicle keeps its {}", type_word(type), have.size()));
                    return;
                }
            }
            step_ = type_word(type) + " upload";
            upload_verified(want, type);
        } catch (const link::MissionTypeUnsupported& e) {
            no_mission_types_ = true;  // it ignores mission_type: rally is no better than fence
            no_types_reason_ = e.message();
            if (!want.empty()) skipped_.push_back(what);
        }
    }

    /// 1 with one warning when fence or rally items were not sent, else 0.
    int finish() {
        if (skipped_.empty()) return 0;
        const std::string why = !no_types_reason_.empty()
                                    ? no_types_reason_
                                    : "AUTOPILOT_VERSION lacks MAV_PROTOCOL_CAPABILITY_MISSION_FENCE/_RALLY";
        report_.warn(fmt::format("not sent: {} ({}); the mission was {}", join(skipped_, ", "), why,
                                 started_ ? "uploaded and started" : "uploaded"));
        return 1;
    }

    /// Uploads and verifies by download and compare. A final MISSION_ACK that never came is
    /// settled by the download too: the vehicle holding exactly the items sent is a verified upload.
    void upload_verified(const std::vector<MissionItemInt>& items, MissionType type) {
        if (type == MissionType::mission) mission_touched_ = true;
        sent_ = items;
        sent_type_ = type;
        holds_.reset();
        bool ack_lost = false;
        try {
            client_->upload(items, type);
        } catch (const core::TimeoutError& e) {
            if (!client_->upload_progress().all_sent) throw;
            ack_lost = true;
            report_.info(e.message() + ": checking by download whether the vehicle took the items");
        }
        const std::string what = type_word(type) + " upload";
        std::vector<MissionItemInt> back;
        step_ = type_word(type) + " download (verification)";
        try {
            back = client_->download(type);
        } catch (const core::Error& e) {
            if (e.status() == core::Status::unavailable) throw;
            if (!ack_lost) holds_ = fmt::format("the {} items sent, acknowledged (MISSION_ACK ACCEPTED) but not verified", items.size());
            throw core::Error(e.status(), e.where(),
                              fmt::format("{} {}, but its verification failed: {}", what,
                                          ack_lost ? "not acknowledged" : "acknowledged", e.message()));
        }
        std::string why;
        if (!link::same_items(items, back, &why)) {
            holds_ = describe(back);
            if (ack_lost)
                throw core::TimeoutError(opt_.link, fmt::format("{}: no MISSION_ACK after the last item, and the "
                                                                "vehicle does not hold the items sent ({})", what, why));
            throw core::ProtocolError(opt_.link, fmt::format("verification of the {} upload failed: {}",
                                                             link::to_string(type), why));
        }
        holds_ = describe(back);
        if (ack_lost) report_.info(fmt::format("{}: the final MISSION_ACK was lost; the download shows the {} items on board", what, items.size()));
        report_.info(fmt::format("{} items uploaded and verified ({})", items.size(), link::to_string(type)));
    }

    /// A command that changes the mission state: one not acknowledged after all retries is done
    /// all the same when MISSION_CURRENT then shows the state it asks for.
    void confirmed(const std::function<void()>& send, link::MissionState want) {
        try {
            send();
        } catch (const core::TimeoutError& e) {
            bool done = false;
            try {
                done = client_->wait_current(milliseconds(2 * opt_.timeout_ms)).mission_state == want;
            } catch (const core::TimeoutError&) {
            }
            if (!done) throw;
            report_.warn(fmt::format("{}, but MISSION_CURRENT shows the mission {}: done", e.message(), state_name(want)));
        }
    }

    /// MISSION_CLEAR_ALL; an acknowledgement that never came is settled by a download.
    void clear_confirmed() {
        try {
            client_->clear(MissionType::mission);
        } catch (const core::TimeoutError& e) {
            std::vector<MissionItemInt> left;
            try {
                left = client_->download(MissionType::mission);
            } catch (const core::TimeoutError&) {
                throw e;
            }
            if (!left.empty()) {
                holds_ = describe(left);
                throw;
            }
            report_.warn(e.message() + ", but the download shows no mission on board: cleared");
        }
        holds_ = "no mission (cleared)";
    }

    /// The position after the pause: the next GLOBAL_POSITION_INT, when the vehicle streams it.
    std::optional<link::GlobalPositionInt> position_after_pause() {
        const auto& t = client_->telemetry();
        if (!position_streamed_ && t.position_count == 0) return std::nullopt;
        try {
            return client_->wait_position(milliseconds(2 * opt_.timeout_ms));
        } catch (const core::TimeoutError&) {
            return std::nullopt;
        }
    }

    /// Way-point 0 of stop's output when the vehicle's position is unknown: its home
    /// (HOME_POSITION), else the item before the current one, else the current item.
    rec::Waypoint stand_in_for_position(const std::vector<MissionItemInt>& items, std::size_t first) {
        rec::Waypoint w;
        w.seq = 0;
        if (const auto& h = client_->telemetry().home) {
            w.lat_rad = from_e7(h->lat_degE7);
            w.lon_rad = from_e7(h->lon_degE7);
            stand_in_ = "the vehicle's home (HOME_POSITION)";
            return w;
        }
        auto at_item = [&](std::size_t i, const std::string& which) {
            if (items[i].x == 0 && items[i].y == 0) return false;  // "here": no position of its own
            w.lat_rad = from_e7(items[i].x);
            w.lon_rad = from_e7(items[i].y);
            w.alt_m = items[i].z;
            stand_in_ = fmt::format("item {}{}", i, which);
            return true;
        };
        for (std::size_t i = std::min(first, items.size()); i-- > 0;)
            if (at_item(i, " (the last one before the current item)")) return w;
        for (std::size_t i = first; i < items.size(); ++i)
            if (at_item(i, "")) return w;
        stand_in_ = "0, 0 (no home and no item with a position)";
        return w;
    }

    /// Way-point 0 of a download: HOME_POSITION; else item 0 where the autopilot keeps home
    /// there (ArduPilot, --home-at-0) and it is a NAV_WAYPOINT; else the position if one was heard;
    /// else the first item with a position (with a warning). `first` is set past a home item 0.
    rec::Waypoint download_home(const std::vector<MissionItemInt>& items, std::size_t& first) {
        rec::Waypoint home;
        home.seq = 0;
        const bool item0_home = home_at_0() && !items.empty() && items[0].command == MavCmd::nav_waypoint;
        if (home_at_0() && !items.empty() && !item0_home)
            report_.warn(fmt::format("item 0 is {}, not a home: kept as way-point 1", link::command_name(items[0].command)));
        if (item0_home) first = 1;
        const auto& t = client_->telemetry();
        // Way-point 0 at its altitude above MSL where the vehicle tells it (HOME_POSITION,
        // GLOBAL_POSITION_INT, ArduPilot's item 0 in frame GLOBAL), so AMSL way-points relate to it.
        if (t.home) {
            home.lat_rad = from_e7(t.home->lat_degE7);
            home.lon_rad = from_e7(t.home->lon_degE7);
            home.alt_m = t.home->alt_mm / 1000.0;
            home.alt_ref = "amsl";
        } else if (item0_home) {
            home = waypoints_from_items(items, 0, 0, home).front();
        } else if (t.position) {
            home.lat_rad = from_e7(t.position->lat_degE7);
            home.lon_rad = from_e7(t.position->lon_degE7);
            home.alt_m = t.position->alt_mm / 1000.0;
            home.alt_ref = "amsl";
            report_.warn("the vehicle sent no HOME_POSITION: way-point 0 is its position (GLOBAL_POSITION_INT)");
        } else {
            for (const auto& it : items) {
                if (it.x == 0 && it.y == 0) continue;
                home.lat_rad = from_e7(it.x);
                home.lon_rad = from_e7(it.y);
                report_.warn(fmt::format("the vehicle sent no HOME_POSITION and no position: way-point 0 is item {}'s position", it.seq));
                break;
            }
        }
        home.seq = 0;
        home.task.reset();
        home.hold_s.reset();
        home.radius_m.reset();
        home.speed_mps.reset();
        return home;
    }

    /// Pre-flight safety (start, continue -i): the vehicle's home (start) or position (continue)
    /// against way-point 0, the envelope and the strict no-fly zones. Refuses with
    /// core::ConfigError (exit 78), or warns with --force.
    void preflight(const MissionPlan& plan, bool starting) {
        step_ = "pre-flight check";
        const auto& t = client_->telemetry();
        // The position matters where the home is unknown, for continue, and for an envelope or zones.
        const bool need_position = !t.home || !starting || !plan.nofly.empty() ||
                                   (plan.mission && mission::envelope_box(*plan.mission));
        if (!t.position && position_streamed_ && need_position) {
            try {
                client_->wait_position(milliseconds(opt_.timeout_ms));
            } catch (const core::TimeoutError&) {
            }
        }
        std::optional<Place> home, pos;
        if (t.home) home = Place{from_e7(t.home->lat_degE7), from_e7(t.home->lon_degE7), "home (HOME_POSITION)"};
        if (t.position)
            pos = Place{from_e7(t.position->lat_degE7), from_e7(t.position->lon_degE7), "position (GLOBAL_POSITION_INT)",
                        t.position->relative_alt_mm * 1e-3};
        const std::optional<Place>& first = starting ? home : pos;
        const std::optional<Place>& second = starting ? pos : home;
        const Place* ref = first ? &*first : second ? &*second : nullptr;
        std::vector<std::string> problems;
        if (!ref) {
            problems.push_back("the vehicle sends neither HOME_POSITION nor GLOBAL_POSITION_INT: where it is cannot be checked");
        } else {
            auto at = [](double lat, double lon) { return fmt::format("{:.7f}, {:.7f}", rad2deg(lat), rad2deg(lon)); };
            const rec::Waypoint& w0 = plan.waypoints.front();
            if (w0.seq == 0) {
                const double d = distance_m(ref->lat_rad, ref->lon_rad, w0.lat_rad, w0.lon_rad);
                report_.info(fmt::format("pre-flight: the vehicle's {} is {} from way-point 0", ref->what, distance_text(d)));
                if (d > opt_.max_home_offset_m)
                    problems.push_back(fmt::format("the vehicle's {} ({}) is {} from the mission's {} (way-point 0, {}), "
                                                   "farther than --max-home-offset-m {}",
                                                   ref->what, at(ref->lat_rad, ref->lon_rad), distance_text(d),
                                                   starting ? "home" : "start", at(w0.lat_rad, w0.lon_rad),
                                                   opt_.max_home_offset_m));
            }
            const Place& p = pos ? *pos : *ref;
            if (const auto env = plan.mission ? mission::envelope_box(*plan.mission) : std::nullopt) {
                if (!env->contains(p.lat_rad, p.lon_rad))
                    problems.push_back(fmt::format("the vehicle's {} ({}) is outside the mission's envelope", p.what,
                                                   at(p.lat_rad, p.lon_rad)));
            }
            for (const auto& z : plan.nofly) {
                if (!z.strict.value_or(true)) continue;
                // Validate's test on the zone's prism: a vehicle on the ground is not in a zone
                // that begins above it.
                if (mission::inside_nofly(z, p.lat_rad, p.lon_rad, p.alt_m))
                    problems.push_back(fmt::format("the vehicle's {} ({}) is inside the no-fly zone{}", p.what,
                                                   at(p.lat_rad, p.lon_rad), z.id ? " \"" + *z.id + "\"" : std::string()));
            }
        }
        if (problems.empty()) return;
        const std::string text = "pre-flight: " + join(problems, "; ");
        if (opt_.force) {
            report_.warn(text + " (--force: going on)");
            return;
        }
        throw core::ConfigError(opt_.link, text + ": refused, nothing was sent (--force to go on)");
    }

    /// "no mission", "the 19 items sent (verified)", "the first 4 of the 19 items sent (partial)",
    /// "a different mission of 7 items".
    std::string describe(const std::vector<MissionItemInt>& have) const {
        const std::string kind = type_word(sent_type_);
        if (have.empty()) return "no " + kind;
        if (sent_.empty())  // nothing uploaded in this run (cancel)
            return fmt::format("a {} of {} items{}", kind, have.size(), opt_.command == "cancel" ? ", not cleared" : "");
        if (link::same_items(sent_, have)) return fmt::format("the {} {} items sent (verified by download)", sent_.size(), kind);
        if (have.size() < sent_.size() &&
            link::same_items(std::vector<MissionItemInt>(sent_.begin(), sent_.begin() + static_cast<std::ptrdiff_t>(have.size())), have))
            return fmt::format("the first {} of the {} {} items sent (partial)", have.size(), sent_.size(), kind);
        return fmt::format("a {} of {} items that is not the one sent", kind, have.size());
    }

    bool silent() const {
        return std::chrono::steady_clock::now() - client_->telemetry().last_heard >= milliseconds(opt_.heartbeat_timeout_ms);
    }

    /// After a failure: the step, what the vehicle holds, whether it flies.
    std::string outcome() {
        std::vector<std::string> parts;
        parts.push_back("failed step: " + step_);
        std::string holds;
        if (!mission_touched_ && sent_type_ == MissionType::mission) {
            holds = "its mission, unchanged (no mission was sent)";
        } else if (holds_) {
            holds = *holds_;
        } else if (silent()) {
            holds = "unknown (the vehicle is silent; an upload the vehicle did not acknowledge is not committed by the protocol)";
        } else {
            try {
                holds = describe(client_->download(sent_type_)) + ", by download after the failure";
            } catch (const core::Error& e) {
                holds = "unknown (the download after the failure failed too: " + e.message() + ")";
            }
        }
        parts.push_back("the vehicle holds " + (sent_type_ == MissionType::mission ? "" : type_word(sent_type_) + ": ") + holds);
        parts.push_back(flying());
        if (sent_type_ != MissionType::mission && !mission_touched_) parts.push_back("the mission was not sent");
        else if (opt_.command == "start") parts.push_back(started_ ? "started" : "not started");
        return join(parts, "; ");
    }

    std::string flying() const {
        const auto& t = client_->telemetry();
        std::string last;
        bool armed = false;
        if (t.heartbeat) {
            armed = (t.heartbeat->base_mode & link::mav_mode_flag::safety_armed) != 0 ||
                    t.heartbeat->system_status == link::mav_state::active;
            last = armed ? "armed" : "disarmed";
        }
        if (t.current)
            last += fmt::format("{}mission {} at item {} of {}", last.empty() ? "" : ", ", state_name(t.current->mission_state),
                                t.current->seq, t.current->total);
        if (silent()) {
            const auto quiet = std::chrono::duration_cast<milliseconds>(std::chrono::steady_clock::now() - t.last_heard);
            return fmt::format("flying: unknown (silent for {:.1f} s; last heard: {})", quiet.count() / 1000.0, last);
        }
        return fmt::format("flying: {} ({})", armed ? "yes" : "no", last);
    }

    rec::Other item_record(const MissionItemInt& it) const {
        rec::Other o;
        o.type = "mission_item";
        auto num = [](float v) { return std::isnan(v) ? std::string() : fmt::format("{}", v); };
        o.fields = {{"seq", std::to_string(it.seq)},
                    {"command", std::to_string(static_cast<unsigned>(it.command))},
                    {"frame", std::to_string(static_cast<unsigned>(it.frame))},
                    {"lat_deg", fmt::format("{}", it.x * 1e-7)},
                    {"lon_deg", fmt::format("{}", it.y * 1e-7)},
                    {"z_m", fmt::format("{}", it.z)}};
        const float ps[4] = {it.param1, it.param2, it.param3, it.param4};
        for (int i = 0; i < 4; ++i)
            if (!num(ps[i]).empty()) o.fields.emplace_back(fmt::format("param{}", i + 1), num(ps[i]));
        return o;
    }

    void write_mission(const rec::Waypoint& home, const std::vector<rec::Waypoint>& rest) {
        auto out = open_output(common_, "mission-upload", "mission");
        rec::Mission m;
        m.name = opt_.name;
        out.writer->write(m);
        out.writer->write(home);
        for (const auto& w : rest) out.writer->write(w);
        out.writer->finish();
    }

    const MissionUploadOptions& opt_;
    const cli::Common& common_;
    core::Reporter& report_;
    std::unique_ptr<link::Connection> conn_;
    std::unique_ptr<link::MissionClient> client_;
    bool connected_ = false;          ///< the vehicle's heartbeat was heard
    std::string step_;                ///< the step under way, for the failure report
    bool mission_touched_ = false;    ///< a mission upload or clear was begun
    bool started_ = false;            ///< start or continue was acknowledged (or confirmed)
    std::vector<MissionItemInt> sent_;  ///< the items of the last upload begun
    MissionType sent_type_ = MissionType::mission;
    std::optional<std::string> holds_;  ///< what the vehicle holds, when a step found out
    bool position_streamed_ = false;  ///< the vehicle accepted the GLOBAL_POSITION_INT interval
    bool no_mission_types_ = false;   ///< it answered a fence/rally transfer as a mission transfer
    std::string no_types_reason_;
    std::vector<std::string> skipped_;  ///< fence/rally not sent
    std::string stand_in_;            ///< what stop wrote as way-point 0 without a position
};

}  // namespace

std::vector<MissionItemInt> mission_items(const MissionPlan& plan, bool home_at_0) {
    std::vector<MissionItemInt> items;
    if (plan.waypoints.empty()) return items;
    for (const auto& w : plan.waypoints) {
        if (w.seq < 0) throw core::DataError(mission::waypoint_name(w), "negative seq");
    }
    // The one task mapping of the mission library (mission::waypoint_items), so that what
    // mission-edit exports and what mission-upload sends are the same items.
    // Home is seq 0 (the vehicle knows its own unless home_at_0); a stream without it flies all.
    const bool has_home = plan.waypoints.front().seq == 0;
    if (home_at_0 && has_home) items.push_back(item_int(mission::home_item(plan.waypoints.front())));
    for (const auto& m : mission::leg_items(plan.waypoints, has_home ? 1 : 0, plan.obstacles)) items.push_back(item_int(m));
    return items;
}

std::vector<MissionItemInt> rally_items(const MissionPlan& plan) {
    std::vector<MissionItemInt> items;
    for (const auto& m : mission::rally_items(plan.rally)) items.push_back(item_int(m));
    return items;
}

std::vector<MissionItemInt> fence_items(const MissionPlan& plan) {
    std::vector<MissionItemInt> items;
    auto polygon = [&](MavCmd cmd, const std::vector<rec::LatLon>& v) {
        for (const auto& p : v) items.push_back(vertex(cmd, v.size(), p.lat_rad, p.lon_rad));
    };
    // The envelope and no-fly boxes as 4-vertex polygons (lon_min > lon_max: across 180 deg,
    // corners in [-180, 180]); the vehicle measures them in its local plane.
    if (const auto env = plan.mission ? mission::envelope_box(*plan.mission) : std::nullopt) {
        if (const std::string p = mission::box_problem(*env); !p.empty()) throw core::DataError("mission", "flight envelope: " + p);
        // The fence polygon an imported plan had, else the envelope box.
        polygon(MavCmd::nav_fence_polygon_vertex_inclusion,
                plan.mission->fence.size() >= 3 ? plan.mission->fence : mission::box_corners(*env));
    }
    for (const auto& z : plan.nofly) {
        if (!z.strict.value_or(true)) continue;
        if (z.polygon.size() >= 3) {
            polygon(MavCmd::nav_fence_polygon_vertex_exclusion, z.polygon);
        } else if (const auto b = mission::nofly_box(z)) {
            if (const std::string p = mission::box_problem(*b); !p.empty()) {
                throw core::DataError("nofly" + (z.id ? " \"" + *z.id + "\"" : std::string()), "box: " + p);
            }
            polygon(MavCmd::nav_fence_polygon_vertex_exclusion, mission::box_corners(*b));
        }
    }
    return items;
}

std::vector<rec::Rally> rally_from_items(const std::vector<MissionItemInt>& items) {
    std::vector<rec::Rally> out;
    for (const auto& it : items) {
        if (it.command != MavCmd::nav_rally_point) continue;
        rec::Rally r;
        r.seq = static_cast<std::int64_t>(out.size());
        // Exactly the degree double nearest the 1e-7 deg integer, so 45.0004 comes back as written.
        r.lat_rad = mission::deg_to_rad(it.x / 1e7);
        r.lon_rad = mission::deg_to_rad(it.y / 1e7);
        r.alt_m = it.z;
        if (it.frame == MavFrame::global || it.frame == MavFrame::global_int) r.alt_ref = "amsl";
        out.push_back(r);
    }
    return out;
}

std::vector<rec::Waypoint> waypoints_from_items(const std::vector<MissionItemInt>& items, std::size_t first,
                                                std::int64_t first_seq, const rec::Waypoint& here, bool exact) {
    // A DO_CHANGE_SPEED before `first` holds until the next (MAVLink): its speed is in effect.
    std::optional<double> speed;
    for (std::size_t i = 0; i < first && i < items.size(); ++i) {
        if (static_cast<int>(items[i].command) != mission::mav::do_change_speed) continue;
        if (items[i].param2 > 0) speed = items[i].param2;
        if (items[i].param2 == static_cast<float>(mission::mav::speed_default)) speed.reset();
    }
    std::vector<mission::MavItem> rest;
    for (std::size_t i = first; i < items.size(); ++i) rest.push_back(mav_item(items[i]));
    // Numbered from first_seq: `here` (and placeholders) before them.
    std::vector<rec::Waypoint> before(static_cast<std::size_t>(std::max<std::int64_t>(first_seq, 1)), here);
    before.front().seq = 0;
    auto out = mission::waypoints_from_items(rest, before, mission::Carrier::mavlink, exact && !speed, speed);
    for (auto& w : out) {
        if (w.task && *w.task == "rtl") {  // no position of its own: where the vehicle is
            w.lat_rad = here.lat_rad;
            w.lon_rad = here.lon_rad;
            w.alt_m = here.alt_m;
            w.alt_ref.reset();
        }
    }
    return out;
}

int mission_upload(const MissionUploadOptions& opt, const cli::Common& common, core::Reporter& report) {
    if (opt.link.empty()) throw core::UsageError("--link is required");
    Session s(opt, common, report);
    if (opt.command == "start") return s.run(&Session::start);
    if (opt.command == "stop") return s.run(&Session::stop);
    if (opt.command == "continue") return s.run(&Session::resume);
    if (opt.command == "cancel") return s.run(&Session::cancel);
    if (opt.command == "download") return s.run(&Session::download);
    if (opt.command == "status") return s.run(&Session::status);
    throw core::UsageError(fmt::format("unknown command \"{}\"", opt.command));
}

}  // namespace ohby::app
