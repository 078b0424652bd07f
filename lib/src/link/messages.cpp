// Payload packing of the MAVLink messages in messages.hpp, and the message table of the parser.
#include "ohby/link/messages.hpp"

#include <cstring>
#include <cctype>
#include <string>
#include <type_traits>

#include "ohby/core/error.hpp"

namespace ohby::link {
namespace {

// Little-endian field access (MAVLink serialization spec: all fields little-endian, floats
// IEEE 754 binary32 by bit pattern, so NaN payloads survive a round trip).
class Writer {
public:
    explicit Writer(std::uint8_t* p) : p_(p) {}
    template <class T>
    Writer& put(T v) {
        static_assert(std::is_integral_v<T> || std::is_same_v<T, float>);
        if constexpr (std::is_same_v<T, float>) {
            std::uint32_t bits;
            std::memcpy(&bits, &v, sizeof bits);
            return put(bits);
        } else {
            const auto u = static_cast<std::make_unsigned_t<T>>(v);
            for (std::size_t i = 0; i < sizeof(T); ++i) p_[i] = static_cast<std::uint8_t>(u >> (8 * i));
            p_ += sizeof(T);
            return *this;
        }
    }
    template <class E>
    Writer& put_enum(E v) {
        return put(static_cast<std::underlying_type_t<E>>(v));
    }

private:
    std::uint8_t* p_;
};

class Reader {
public:
    explicit Reader(const std::uint8_t* p) : p_(p) {}
    template <class T>
    T get() {
        static_assert(std::is_integral_v<T> || std::is_same_v<T, float>);
        if constexpr (std::is_same_v<T, float>) {
            const std::uint32_t bits = get<std::uint32_t>();
            float v;
            std::memcpy(&v, &bits, sizeof v);
            return v;
        } else {
            std::make_unsigned_t<T> u = 0;
            for (std::size_t i = 0; i < sizeof(T); ++i)
                u = static_cast<std::make_unsigned_t<T>>(u | (std::make_unsigned_t<T>{p_[i]} << (8 * i)));
            p_ += sizeof(T);
            return static_cast<T>(u);
        }
    }
    template <class E>
    E get_enum() {
        return static_cast<E>(get<std::underlying_type_t<E>>());
    }

private:
    const std::uint8_t* p_;
};

}  // namespace

// --- HEARTBEAT: custom_mode u32, type, autopilot, base_mode, system_status, mavlink_version
void pack(const Heartbeat& m, std::uint8_t* p) {
    Writer(p).put(m.custom_mode).put(m.type).put(m.autopilot).put(m.base_mode)
        .put(m.system_status).put(m.mavlink_version);
}
void unpack(const std::uint8_t* p, Heartbeat& m) {
    Reader r(p);
    m.custom_mode = r.get<std::uint32_t>();
    m.type = r.get<std::uint8_t>();
    m.autopilot = r.get<std::uint8_t>();
    m.base_mode = r.get<std::uint8_t>();
    m.system_status = r.get<std::uint8_t>();
    m.mavlink_version = r.get<std::uint8_t>();
}

// --- GLOBAL_POSITION_INT: time_boot_ms u32, lat lon alt relative_alt i32, vx vy vz i16, hdg u16
void pack(const GlobalPositionInt& m, std::uint8_t* p) {
    Writer(p).put(m.time_boot_ms).put(m.lat_degE7).put(m.lon_degE7).put(m.alt_mm)
        .put(m.relative_alt_mm).put(m.vx_cmps).put(m.vy_cmps).put(m.vz_cmps).put(m.hdg_cdeg);
}
void unpack(const std::uint8_t* p, GlobalPositionInt& m) {
    Reader r(p);
    m.time_boot_ms = r.get<std::uint32_t>();
    m.lat_degE7 = r.get<std::int32_t>();
    m.lon_degE7 = r.get<std::int32_t>();
    m.alt_mm = r.get<std::int32_t>();
    m.relative_alt_mm = r.get<std::int32_t>();
    m.vx_cmps = r.get<std::int16_t>();
    m.vy_cmps = r.get<std::int16_t>();
    m.vz_cmps = r.get<std::int16_t>();
    m.hdg_cdeg = r.get<std::uint16_t>();
}

// --- MISSION_REQUEST / MISSION_REQUEST_INT: seq u16, target_system, target_component | mission_type
void pack(const MissionRequest& m, std::uint8_t* p) {
    Writer(p).put(m.seq).put(m.target_system).put(m.target_component).put_enum(m.mission_type);
}
void unpack(const std::uint8_t* p, MissionRequest& m) {
    Reader r(p);
    m.seq = r.get<std::uint16_t>();
    m.target_system = r.get<std::uint8_t>();
    m.target_component = r.get<std::uint8_t>();
    m.mission_type = r.get_enum<MissionType>();
}
void pack(const MissionRequestInt& m, std::uint8_t* p) {
    Writer(p).put(m.seq).put(m.target_system).put(m.target_component).put_enum(m.mission_type);
}
void unpack(const std::uint8_t* p, MissionRequestInt& m) {
    Reader r(p);
    m.seq = r.get<std::uint16_t>();
    m.target_system = r.get<std::uint8_t>();
    m.target_component = r.get<std::uint8_t>();
    m.mission_type = r.get_enum<MissionType>();
}

// --- MISSION_SET_CURRENT: seq u16, target_system, target_component
void pack(const MissionSetCurrent& m, std::uint8_t* p) {
    Writer(p).put(m.seq).put(m.target_system).put(m.target_component);
}
void unpack(const std::uint8_t* p, MissionSetCurrent& m) {
    Reader r(p);
    m.seq = r.get<std::uint16_t>();
    m.target_system = r.get<std::uint8_t>();
    m.target_component = r.get<std::uint8_t>();
}

// --- MISSION_CURRENT: seq u16 | total u16, mission_state, mission_mode, mission_id u32,
//     fence_id u32, rally_points_id u32 (extensions in XML order, not size-sorted)
void pack(const MissionCurrent& m, std::uint8_t* p) {
    Writer(p).put(m.seq).put(m.total).put_enum(m.mission_state).put(m.mission_mode)
        .put(m.mission_id).put(m.fence_id).put(m.rally_points_id);
}
void unpack(const std::uint8_t* p, MissionCurrent& m) {
    Reader r(p);
    m.seq = r.get<std::uint16_t>();
    m.total = r.get<std::uint16_t>();
    m.mission_state = r.get_enum<MissionState>();
    m.mission_mode = r.get<std::uint8_t>();
    m.mission_id = r.get<std::uint32_t>();
    m.fence_id = r.get<std::uint32_t>();
    m.rally_points_id = r.get<std::uint32_t>();
}

// --- MISSION_REQUEST_LIST / MISSION_CLEAR_ALL: target_system, target_component | mission_type
void pack(const MissionRequestList& m, std::uint8_t* p) {
    Writer(p).put(m.target_system).put(m.target_component).put_enum(m.mission_type);
}
void unpack(const std::uint8_t* p, MissionRequestList& m) {
    Reader r(p);
    m.target_system = r.get<std::uint8_t>();
    m.target_component = r.get<std::uint8_t>();
    m.mission_type = r.get_enum<MissionType>();
}
void pack(const MissionClearAll& m, std::uint8_t* p) {
    Writer(p).put(m.target_system).put(m.target_component).put_enum(m.mission_type);
}
void unpack(const std::uint8_t* p, MissionClearAll& m) {
    Reader r(p);
    m.target_system = r.get<std::uint8_t>();
    m.target_component = r.get<std::uint8_t>();
    m.mission_type = r.get_enum<MissionType>();
}

// --- MISSION_COUNT: count u16, target_system, target_component | mission_type, opaque_id u32
void pack(const MissionCount& m, std::uint8_t* p) {
    Writer(p).put(m.count).put(m.target_system).put(m.target_component).put_enum(m.mission_type)
        .put(m.opaque_id);
}
void unpack(const std::uint8_t* p, MissionCount& m) {
    Reader r(p);
    m.count = r.get<std::uint16_t>();
    m.target_system = r.get<std::uint8_t>();
    m.target_component = r.get<std::uint8_t>();
    m.mission_type = r.get_enum<MissionType>();
    m.opaque_id = r.get<std::uint32_t>();
}

// --- MISSION_ITEM_REACHED: seq u16
void pack(const MissionItemReached& m, std::uint8_t* p) { Writer(p).put(m.seq); }
void unpack(const std::uint8_t* p, MissionItemReached& m) { m.seq = Reader(p).get<std::uint16_t>(); }

// --- MISSION_ACK: target_system, target_component, type | mission_type, opaque_id u32
void pack(const MissionAck& m, std::uint8_t* p) {
    Writer(p).put(m.target_system).put(m.target_component).put_enum(m.type)
        .put_enum(m.mission_type).put(m.opaque_id);
}
void unpack(const std::uint8_t* p, MissionAck& m) {
    Reader r(p);
    m.target_system = r.get<std::uint8_t>();
    m.target_component = r.get<std::uint8_t>();
    m.type = r.get_enum<MissionResult>();
    m.mission_type = r.get_enum<MissionType>();
    m.opaque_id = r.get<std::uint32_t>();
}

// --- MISSION_ITEM_INT: param1..4 f32, x y i32, z f32, seq u16, command u16, target_system,
//     target_component, frame, current, autocontinue | mission_type
void pack(const MissionItemInt& m, std::uint8_t* p) {
    Writer(p).put(m.param1).put(m.param2).put(m.param3).put(m.param4).put(m.x).put(m.y).put(m.z)
        .put(m.seq).put_enum(m.command).put(m.target_system).put(m.target_component)
        .put_enum(m.frame).put(m.current).put(m.autocontinue).put_enum(m.mission_type);
}
void unpack(const std::uint8_t* p, MissionItemInt& m) {
    Reader r(p);
    m.param1 = r.get<float>();
    m.param2 = r.get<float>();
    m.param3 = r.get<float>();
    m.param4 = r.get<float>();
    m.x = r.get<std::int32_t>();
    m.y = r.get<std::int32_t>();
    m.z = r.get<float>();
    m.seq = r.get<std::uint16_t>();
    m.command = r.get_enum<MavCmd>();
    m.target_system = r.get<std::uint8_t>();
    m.target_component = r.get<std::uint8_t>();
    m.frame = r.get_enum<MavFrame>();
    m.current = r.get<std::uint8_t>();
    m.autocontinue = r.get<std::uint8_t>();
    m.mission_type = r.get_enum<MissionType>();
}

// --- AUTOPILOT_VERSION: capabilities u64, uid u64, flight/middleware/os sw version u32,
//     board_version u32, vendor_id u16, product_id u16, flight/middleware/os custom u8[8] | uid2 u8[18]
void pack(const AutopilotVersion& m, std::uint8_t* p) {
    Writer w(p);
    w.put(m.capabilities).put(m.uid).put(m.flight_sw_version).put(m.middleware_sw_version).put(m.os_sw_version)
        .put(m.board_version).put(m.vendor_id).put(m.product_id);
    for (auto b : m.flight_custom_version) w.put(b);
    for (auto b : m.middleware_custom_version) w.put(b);
    for (auto b : m.os_custom_version) w.put(b);
    for (auto b : m.uid2) w.put(b);
}
void unpack(const std::uint8_t* p, AutopilotVersion& m) {
    Reader r(p);
    m.capabilities = r.get<std::uint64_t>();
    m.uid = r.get<std::uint64_t>();
    m.flight_sw_version = r.get<std::uint32_t>();
    m.middleware_sw_version = r.get<std::uint32_t>();
    m.os_sw_version = r.get<std::uint32_t>();
    m.board_version = r.get<std::uint32_t>();
    m.vendor_id = r.get<std::uint16_t>();
    m.product_id = r.get<std::uint16_t>();
    for (auto& b : m.flight_custom_version) b = r.get<std::uint8_t>();
    for (auto& b : m.middleware_custom_version) b = r.get<std::uint8_t>();
    for (auto& b : m.os_custom_version) b = r.get<std::uint8_t>();
    for (auto& b : m.uid2) b = r.get<std::uint8_t>();
}

// --- HOME_POSITION: latitude longitude altitude i32, x y z f32, q f32[4], approach_x/y/z f32 |
//     time_usec u64
void pack(const HomePosition& m, std::uint8_t* p) {
    Writer w(p);
    w.put(m.lat_degE7).put(m.lon_degE7).put(m.alt_mm).put(m.x_m).put(m.y_m).put(m.z_m);
    for (float q : m.q) w.put(q);
    w.put(m.approach_x_m).put(m.approach_y_m).put(m.approach_z_m).put(m.time_usec);
}
void unpack(const std::uint8_t* p, HomePosition& m) {
    Reader r(p);
    m.lat_degE7 = r.get<std::int32_t>();
    m.lon_degE7 = r.get<std::int32_t>();
    m.alt_mm = r.get<std::int32_t>();
    m.x_m = r.get<float>();
    m.y_m = r.get<float>();
    m.z_m = r.get<float>();
    for (auto& q : m.q) q = r.get<float>();
    m.approach_x_m = r.get<float>();
    m.approach_y_m = r.get<float>();
    m.approach_z_m = r.get<float>();
    m.time_usec = r.get<std::uint64_t>();
}

// --- COMMAND_LONG: param1..7 f32, command u16, target_system, target_component, confirmation
void pack(const CommandLong& m, std::uint8_t* p) {
    Writer(p).put(m.param1).put(m.param2).put(m.param3).put(m.param4).put(m.param5).put(m.param6)
        .put(m.param7).put_enum(m.command).put(m.target_system).put(m.target_component)
        .put(m.confirmation);
}
void unpack(const std::uint8_t* p, CommandLong& m) {
    Reader r(p);
    m.param1 = r.get<float>();
    m.param2 = r.get<float>();
    m.param3 = r.get<float>();
    m.param4 = r.get<float>();
    m.param5 = r.get<float>();
    m.param6 = r.get<float>();
    m.param7 = r.get<float>();
    m.command = r.get_enum<MavCmd>();
    m.target_system = r.get<std::uint8_t>();
    m.target_component = r.get<std::uint8_t>();
    m.confirmation = r.get<std::uint8_t>();
}

// --- COMMAND_ACK: command u16, result | progress, result_param2 i32, target_system,
//     target_component
void pack(const CommandAck& m, std::uint8_t* p) {
    Writer(p).put_enum(m.command).put_enum(m.result).put(m.progress).put(m.result_param2)
        .put(m.target_system).put(m.target_component);
}
void unpack(const std::uint8_t* p, CommandAck& m) {
    Reader r(p);
    m.command = r.get_enum<MavCmd>();
    m.result = r.get_enum<MavResult>();
    m.progress = r.get<std::uint8_t>();
    m.result_param2 = r.get<std::int32_t>();
    m.target_system = r.get<std::uint8_t>();
    m.target_component = r.get<std::uint8_t>();
}

// --- STATUSTEXT: severity, text char[50] | id u16, chunk_seq
void pack(const StatusText& m, std::uint8_t* p) {
    if (m.text.size() > StatusText::text_len)
        throw core::UsageError("statustext text is " + std::to_string(m.text.size()) +
                               " bytes long, at most 50 fit in one message");
    p[0] = static_cast<std::uint8_t>(m.severity);
    std::memset(p + 1, 0, StatusText::text_len);
    std::memcpy(p + 1, m.text.data(), m.text.size());
    Writer(p + 1 + StatusText::text_len).put(m.chunk_id).put(m.chunk_seq);
}
void unpack(const std::uint8_t* p, StatusText& m) {
    m.severity = static_cast<MavSeverity>(p[0]);
    const char* t = reinterpret_cast<const char*>(p + 1);
    std::size_t n = 0;
    while (n < StatusText::text_len && t[n] != '\0') ++n;
    m.text.assign(t, n);
    Reader r(p + 1 + StatusText::text_len);
    m.chunk_id = r.get<std::uint16_t>();
    m.chunk_seq = r.get<std::uint8_t>();
}

// --- message table

namespace {
template <class M>
constexpr MessageInfo info_of(const char* name) {
    return MessageInfo{M::id, name, M::crc_extra, M::min_len, M::max_len};
}
constexpr MessageInfo message_table[] = {
    info_of<Heartbeat>("HEARTBEAT"),
    info_of<GlobalPositionInt>("GLOBAL_POSITION_INT"),
    info_of<MissionRequest>("MISSION_REQUEST"),
    info_of<MissionSetCurrent>("MISSION_SET_CURRENT"),
    info_of<MissionCurrent>("MISSION_CURRENT"),
    info_of<MissionRequestList>("MISSION_REQUEST_LIST"),
    info_of<MissionCount>("MISSION_COUNT"),
    info_of<MissionClearAll>("MISSION_CLEAR_ALL"),
    info_of<MissionItemReached>("MISSION_ITEM_REACHED"),
    info_of<MissionAck>("MISSION_ACK"),
    info_of<MissionRequestInt>("MISSION_REQUEST_INT"),
    info_of<MissionItemInt>("MISSION_ITEM_INT"),
    info_of<AutopilotVersion>("AUTOPILOT_VERSION"),
    info_of<HomePosition>("HOME_POSITION"),
    info_of<CommandLong>("COMMAND_LONG"),
    info_of<CommandAck>("COMMAND_ACK"),
    info_of<StatusText>("STATUSTEXT"),
};
}  // namespace

const MessageInfo* find_message_info(std::uint32_t msgid) {
    for (const auto& info : message_table)
        if (info.id == msgid) return &info;
    return nullptr;
}

namespace detail {
void throw_wrong_message(std::uint32_t got, std::uint32_t want) {
    const MessageInfo* g = find_message_info(got);
    const MessageInfo* w = find_message_info(want);
    throw core::DataError("frame holds message id " + std::to_string(got) +
                          (g ? std::string(" (") + g->name + ")" : std::string()) +
                          ", not " + (w ? std::string(w->name) : std::to_string(want)));
}
void throw_payload_too_long(std::uint32_t msgid, std::size_t len, std::size_t max) {
    throw core::DataError("message id " + std::to_string(msgid) + ": payload of " +
                          std::to_string(len) + " bytes exceeds the " + std::to_string(max) +
                          " bytes it can have");
}
}  // namespace detail

// --- names

std::string_view to_string(MissionResult r) {
    switch (r) {
        case MissionResult::accepted: return "ACCEPTED";
        case MissionResult::error: return "ERROR";
        case MissionResult::unsupported_frame: return "UNSUPPORTED_FRAME";
        case MissionResult::unsupported: return "UNSUPPORTED";
        case MissionResult::no_space: return "NO_SPACE";
        case MissionResult::invalid: return "INVALID";
        case MissionResult::invalid_param1: return "INVALID_PARAM1";
        case MissionResult::invalid_param2: return "INVALID_PARAM2";
        case MissionResult::invalid_param3: return "INVALID_PARAM3";
        case MissionResult::invalid_param4: return "INVALID_PARAM4";
        case MissionResult::invalid_param5_x: return "INVALID_PARAM5_X";
        case MissionResult::invalid_param6_y: return "INVALID_PARAM6_Y";
        case MissionResult::invalid_param7: return "INVALID_PARAM7";
        case MissionResult::invalid_sequence: return "INVALID_SEQUENCE";
        case MissionResult::denied: return "DENIED";
        case MissionResult::operation_cancelled: return "OPERATION_CANCELLED";
    }
    return "";
}

std::string_view to_string(MavResult r) {
    switch (r) {
        case MavResult::accepted: return "ACCEPTED";
        case MavResult::temporarily_rejected: return "TEMPORARILY_REJECTED";
        case MavResult::denied: return "DENIED";
        case MavResult::unsupported: return "UNSUPPORTED";
        case MavResult::failed: return "FAILED";
        case MavResult::in_progress: return "IN_PROGRESS";
        case MavResult::cancelled: return "CANCELLED";
        case MavResult::command_long_only: return "COMMAND_LONG_ONLY";
        case MavResult::command_int_only: return "COMMAND_INT_ONLY";
        case MavResult::command_unsupported_mav_frame: return "COMMAND_UNSUPPORTED_MAV_FRAME";
    }
    return "";
}

std::string_view to_string(MissionType t) {
    switch (t) {
        case MissionType::mission: return "MISSION";
        case MissionType::fence: return "FENCE";
        case MissionType::rally: return "RALLY";
        case MissionType::all: return "ALL";
    }
    return "";
}

std::string type_word(MissionType t) {
    const std::string_view s = to_string(t);
    if (s.empty()) return "type " + std::to_string(static_cast<int>(t));
    std::string w(s);
    for (char& c : w) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return w;
}

std::string_view to_string(MavCmd c) {
    switch (c) {
        case MavCmd::nav_waypoint: return "NAV_WAYPOINT";
        case MavCmd::nav_loiter_unlim: return "NAV_LOITER_UNLIM";
        case MavCmd::nav_loiter_turns: return "NAV_LOITER_TURNS";
        case MavCmd::nav_loiter_time: return "NAV_LOITER_TIME";
        case MavCmd::nav_return_to_launch: return "NAV_RETURN_TO_LAUNCH";
        case MavCmd::nav_land: return "NAV_LAND";
        case MavCmd::nav_takeoff: return "NAV_TAKEOFF";
        case MavCmd::nav_loiter_to_alt: return "NAV_LOITER_TO_ALT";
        case MavCmd::nav_spline_waypoint: return "NAV_SPLINE_WAYPOINT";
        case MavCmd::do_jump: return "DO_JUMP";
        case MavCmd::do_pause_continue: return "DO_PAUSE_CONTINUE";
        case MavCmd::do_mount_control: return "DO_MOUNT_CONTROL";
        case MavCmd::mission_start: return "MISSION_START";
        case MavCmd::get_home_position: return "GET_HOME_POSITION";
        case MavCmd::set_message_interval: return "SET_MESSAGE_INTERVAL";
        case MavCmd::request_message: return "REQUEST_MESSAGE";
        case MavCmd::request_autopilot_capabilities: return "REQUEST_AUTOPILOT_CAPABILITIES";
        case MavCmd::nav_fence_polygon_vertex_inclusion: return "NAV_FENCE_POLYGON_VERTEX_INCLUSION";
        case MavCmd::nav_fence_polygon_vertex_exclusion: return "NAV_FENCE_POLYGON_VERTEX_EXCLUSION";
        case MavCmd::nav_fence_circle_inclusion: return "NAV_FENCE_CIRCLE_INCLUSION";
        case MavCmd::nav_fence_circle_exclusion: return "NAV_FENCE_CIRCLE_EXCLUSION";
        case MavCmd::nav_rally_point: return "NAV_RALLY_POINT";
    }
    return "";
}

}  // namespace ohby::link
