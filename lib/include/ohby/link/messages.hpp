// MAVLink common-dialect messages the mission tools need, as plain structs with encode/decode.
//
// Payload layout (MAVLink serialization spec): base fields sorted by type size, largest first
// (stable for equal sizes), then extension fields in XML order, not reordered; little-endian.
// CRC_EXTRA covers the base fields only, so extensions do not change it.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "ohby/link/frame.hpp"

namespace ohby::link {

// ---------------------------------------------------------------------------------------------
// Enumerations (values from common.xml / minimal.xml)

/// MAV_MISSION_TYPE.
enum class MissionType : std::uint8_t {
    mission = 0,  ///< main mission items
    fence = 1,    ///< geofence items (MAV_CMD_NAV_FENCE_*)
    rally = 2,    ///< rally points (MAV_CMD_NAV_RALLY_POINT)
    all = 255,    ///< only in MISSION_CLEAR_ALL
};

/// MAV_MISSION_RESULT, carried by MISSION_ACK.type.
enum class MissionResult : std::uint8_t {
    accepted = 0,
    error = 1,
    unsupported_frame = 2,
    unsupported = 3,
    no_space = 4,
    invalid = 5,
    invalid_param1 = 6,
    invalid_param2 = 7,
    invalid_param3 = 8,
    invalid_param4 = 9,
    invalid_param5_x = 10,
    invalid_param6_y = 11,
    invalid_param7 = 12,
    invalid_sequence = 13,
    denied = 14,
    operation_cancelled = 15,
};

/// MAV_RESULT, carried by COMMAND_ACK.result.
enum class MavResult : std::uint8_t {
    accepted = 0,
    temporarily_rejected = 1,
    denied = 2,
    unsupported = 3,
    failed = 4,
    in_progress = 5,
    cancelled = 6,
    command_long_only = 7,
    command_int_only = 8,
    command_unsupported_mav_frame = 9,
};

/// MAV_FRAME.
enum class MavFrame : std::uint8_t {
    global = 0,                 ///< WGS-84, altitude above MSL
    local_ned = 1,
    mission = 2,                ///< not a coordinate frame: the item is not a position
    global_relative_alt = 3,    ///< WGS-84, altitude above home
    local_enu = 4,
    global_int = 5,             ///< deprecated alias of global for *_INT messages
    global_relative_alt_int = 6,///< deprecated alias of global_relative_alt for *_INT messages
    local_offset_ned = 7,
    body_ned = 8,
    body_offset_ned = 9,
    global_terrain_alt = 10,    ///< WGS-84, altitude above terrain
    global_terrain_alt_int = 11,
    body_frd = 12,
    local_frd = 20,
    local_flu = 21,
};

/// MAV_CMD values the project uses (others pass through as their number).
enum class MavCmd : std::uint16_t {
    nav_waypoint = 16,
    nav_loiter_unlim = 17,
    nav_loiter_turns = 18,
    nav_loiter_time = 19,
    nav_return_to_launch = 20,
    nav_land = 21,
    nav_takeoff = 22,
    nav_loiter_to_alt = 31,
    nav_spline_waypoint = 82,
    do_jump = 177,
    do_pause_continue = 193,  ///< param1: 0 pause, 1 continue
    do_mount_control = 205,
    mission_start = 300,      ///< param1 first item, param2 last item
    get_home_position = 410,  ///< asks for HOME_POSITION (deprecated for REQUEST_MESSAGE 242)
    set_message_interval = 511,  ///< param1 message id, param2 interval [us] (0 default, -1 off)
    request_message = 512,    ///< param1 message id: send it once
    request_autopilot_capabilities = 520,  ///< param1 1: send AUTOPILOT_VERSION (deprecated for 512)
    nav_fence_polygon_vertex_inclusion = 5001,  ///< param1 vertex count, x/y vertex
    nav_fence_polygon_vertex_exclusion = 5002,
    nav_fence_circle_inclusion = 5003,          ///< param1 radius [m], x/y centre
    nav_fence_circle_exclusion = 5004,
    nav_rally_point = 5100,
};

/// MISSION_STATE, carried by MISSION_CURRENT.mission_state.
enum class MissionState : std::uint8_t {
    unknown = 0,
    no_mission = 1,
    not_started = 2,
    active = 3,
    paused = 4,
    complete = 5,
};

/// MAV_PROTOCOL_CAPABILITY bits, carried by AUTOPILOT_VERSION.capabilities.
namespace mav_protocol_capability {
constexpr std::uint64_t mission_float = 1;
constexpr std::uint64_t mission_int = 4;       ///< speaks MISSION_ITEM_INT
constexpr std::uint64_t command_int = 8;
constexpr std::uint64_t mavlink2 = 8192;
constexpr std::uint64_t mission_fence = 16384; ///< mission protocol for mission type FENCE
constexpr std::uint64_t mission_rally = 32768; ///< mission protocol for mission type RALLY
}  // namespace mav_protocol_capability

/// MAV_SEVERITY (RFC 5424), carried by STATUSTEXT.severity.
enum class MavSeverity : std::uint8_t {
    emergency = 0, alert = 1, critical = 2, error = 3,
    warning = 4, notice = 5, info = 6, debug = 7,
};

/// MAV_TYPE values used here (HEARTBEAT.type).
namespace mav_type {
constexpr std::uint8_t generic = 0;
constexpr std::uint8_t fixed_wing = 1;
constexpr std::uint8_t quadrotor = 2;
constexpr std::uint8_t helicopter = 4;
constexpr std::uint8_t gcs = 6;
constexpr std::uint8_t hexarotor = 13;
constexpr std::uint8_t octorotor = 14;
}  // namespace mav_type

/// MAV_AUTOPILOT values used here (HEARTBEAT.autopilot).
namespace mav_autopilot {
constexpr std::uint8_t generic = 0;
constexpr std::uint8_t ardupilotmega = 3;
constexpr std::uint8_t invalid = 8;   ///< not a flight controller (a GCS)
constexpr std::uint8_t px4 = 12;
}  // namespace mav_autopilot

/// MAV_STATE (HEARTBEAT.system_status).
namespace mav_state {
constexpr std::uint8_t uninit = 0;
constexpr std::uint8_t boot = 1;
constexpr std::uint8_t calibrating = 2;
constexpr std::uint8_t standby = 3;
constexpr std::uint8_t active = 4;
constexpr std::uint8_t critical = 5;
constexpr std::uint8_t emergency = 6;
constexpr std::uint8_t poweroff = 7;
constexpr std::uint8_t flight_termination = 8;
}  // namespace mav_state

/// MAV_MODE_FLAG bits (HEARTBEAT.base_mode).
namespace mav_mode_flag {
constexpr std::uint8_t custom_mode_enabled = 1;
constexpr std::uint8_t test_enabled = 2;
constexpr std::uint8_t auto_enabled = 4;
constexpr std::uint8_t guided_enabled = 8;
constexpr std::uint8_t stabilize_enabled = 16;
constexpr std::uint8_t hil_enabled = 32;
constexpr std::uint8_t manual_input_enabled = 64;
constexpr std::uint8_t safety_armed = 128;
}  // namespace mav_mode_flag

/// Protocol version a HEARTBEAT announces (mavlink_version field).
constexpr std::uint8_t mavlink_version = 3;

/// Upper-case spec name ("INVALID_SEQUENCE"), or "" for a value this library does not name.
std::string_view to_string(MissionResult r);
std::string_view to_string(MavResult r);
std::string_view to_string(MissionType t);
std::string_view to_string(MavCmd c);
/// The plain word for messages: "mission", "fence", "rally", "all" ("type N" for another value).
std::string type_word(MissionType t);

// ---------------------------------------------------------------------------------------------
// Messages. Members are in wire order. Defaults are the values a zero-extended payload gives.

/// HEARTBEAT (0): presence and type of a system, sent at 1 Hz.
struct Heartbeat {
    static constexpr std::uint32_t id = 0;
    static constexpr std::uint8_t crc_extra = 50;
    static constexpr std::uint8_t min_len = 9, max_len = 9;
    std::uint32_t custom_mode = 0;    ///< autopilot-specific mode
    std::uint8_t type = 0;            ///< MAV_TYPE (mav_type::*)
    std::uint8_t autopilot = 0;       ///< MAV_AUTOPILOT (mav_autopilot::*)
    std::uint8_t base_mode = 0;       ///< MAV_MODE_FLAG bits (mav_mode_flag::*)
    std::uint8_t system_status = 0;   ///< MAV_STATE (mav_state::*)
    std::uint8_t mavlink_version = link::mavlink_version;  ///< protocol version, 3
};

/// GLOBAL_POSITION_INT (33): filtered global position.
struct GlobalPositionInt {
    static constexpr std::uint32_t id = 33;
    static constexpr std::uint8_t crc_extra = 104;
    static constexpr std::uint8_t min_len = 28, max_len = 28;
    std::uint32_t time_boot_ms = 0;   ///< time since boot [ms]
    std::int32_t lat_degE7 = 0;       ///< latitude, WGS-84 [deg * 1e7]
    std::int32_t lon_degE7 = 0;       ///< longitude, WGS-84 [deg * 1e7]
    std::int32_t alt_mm = 0;          ///< altitude above MSL [mm]
    std::int32_t relative_alt_mm = 0; ///< altitude above home [mm]
    std::int16_t vx_cmps = 0;         ///< ground speed north [cm/s, n]
    std::int16_t vy_cmps = 0;         ///< ground speed east [cm/s, n]
    std::int16_t vz_cmps = 0;         ///< ground speed down [cm/s, n]
    std::uint16_t hdg_cdeg = 0;       ///< heading 0..35999 [cdeg]; 65535 unknown
};

/// MISSION_REQUEST (40): legacy per-item request (float items), still sent by ArduPilot.
struct MissionRequest {
    static constexpr std::uint32_t id = 40;
    static constexpr std::uint8_t crc_extra = 230;
    static constexpr std::uint8_t min_len = 4, max_len = 5;
    std::uint16_t seq = 0;              ///< requested item
    std::uint8_t target_system = 0;
    std::uint8_t target_component = 0;
    MissionType mission_type = MissionType::mission;  ///< extension
};

/// MISSION_SET_CURRENT (41): make item `seq` the current one (deprecated in favour of
/// MAV_CMD_DO_SET_MISSION_CURRENT, still widely used).
struct MissionSetCurrent {
    static constexpr std::uint32_t id = 41;
    static constexpr std::uint8_t crc_extra = 28;
    static constexpr std::uint8_t min_len = 4, max_len = 4;
    std::uint16_t seq = 0;
    std::uint8_t target_system = 0;
    std::uint8_t target_component = 0;
};

/// MISSION_CURRENT (42): the item the vehicle is flying to, streamed at about 1 Hz.
struct MissionCurrent {
    static constexpr std::uint32_t id = 42;
    static constexpr std::uint8_t crc_extra = 28;
    static constexpr std::uint8_t min_len = 2, max_len = 18;
    std::uint16_t seq = 0;
    std::uint16_t total = 0;            ///< extension: items on the vehicle; 0 not supported
    MissionState mission_state = MissionState::unknown;  ///< extension
    std::uint8_t mission_mode = 0;      ///< extension: 0 unknown, 1 in mission mode, 2 suspended
    std::uint32_t mission_id = 0;       ///< extension: opaque id of the mission plan
    std::uint32_t fence_id = 0;         ///< extension: opaque id of the fence plan
    std::uint32_t rally_points_id = 0;  ///< extension: opaque id of the rally plan
};

/// MISSION_REQUEST_LIST (43): ask for the item count (start of a download).
struct MissionRequestList {
    static constexpr std::uint32_t id = 43;
    static constexpr std::uint8_t crc_extra = 132;
    static constexpr std::uint8_t min_len = 2, max_len = 3;
    std::uint8_t target_system = 0;
    std::uint8_t target_component = 0;
    MissionType mission_type = MissionType::mission;  ///< extension
};

/// MISSION_COUNT (44): number of items (start of an upload, or answer to a request list).
struct MissionCount {
    static constexpr std::uint32_t id = 44;
    static constexpr std::uint8_t crc_extra = 221;
    static constexpr std::uint8_t min_len = 4, max_len = 9;
    std::uint16_t count = 0;
    std::uint8_t target_system = 0;
    std::uint8_t target_component = 0;
    MissionType mission_type = MissionType::mission;  ///< extension
    std::uint32_t opaque_id = 0;        ///< extension: plan id on download, 0 on upload
};

/// MISSION_CLEAR_ALL (45): delete all items of a mission type.
struct MissionClearAll {
    static constexpr std::uint32_t id = 45;
    static constexpr std::uint8_t crc_extra = 232;
    static constexpr std::uint8_t min_len = 2, max_len = 3;
    std::uint8_t target_system = 0;
    std::uint8_t target_component = 0;
    MissionType mission_type = MissionType::mission;  ///< extension
};

/// MISSION_ITEM_REACHED (46): the vehicle reached item `seq`.
struct MissionItemReached {
    static constexpr std::uint32_t id = 46;
    static constexpr std::uint8_t crc_extra = 11;
    static constexpr std::uint8_t min_len = 2, max_len = 2;
    std::uint16_t seq = 0;
};

/// MISSION_ACK (47): end of a transfer (accepted or the reason it failed).
struct MissionAck {
    static constexpr std::uint32_t id = 47;
    static constexpr std::uint8_t crc_extra = 153;
    static constexpr std::uint8_t min_len = 3, max_len = 8;
    std::uint8_t target_system = 0;
    std::uint8_t target_component = 0;
    MissionResult type = MissionResult::accepted;
    MissionType mission_type = MissionType::mission;  ///< extension
    std::uint32_t opaque_id = 0;        ///< extension: id of the new plan, on upload accepted
};

/// MISSION_REQUEST_INT (51): request item `seq` as MISSION_ITEM_INT.
struct MissionRequestInt {
    static constexpr std::uint32_t id = 51;
    static constexpr std::uint8_t crc_extra = 196;
    static constexpr std::uint8_t min_len = 4, max_len = 5;
    std::uint16_t seq = 0;
    std::uint8_t target_system = 0;
    std::uint8_t target_component = 0;
    MissionType mission_type = MissionType::mission;  ///< extension
};

/// MISSION_ITEM_INT (73): one mission item with integer-scaled position.
struct MissionItemInt {
    static constexpr std::uint32_t id = 73;
    static constexpr std::uint8_t crc_extra = 38;
    static constexpr std::uint8_t min_len = 37, max_len = 38;
    float param1 = 0;   ///< command-specific (e.g. hold time [s] for NAV_WAYPOINT)
    float param2 = 0;
    float param3 = 0;
    float param4 = 0;   ///< often yaw [deg]; NaN means "unchanged"
    std::int32_t x = 0; ///< global frames: latitude [deg * 1e7]; local: x [m * 1e4]
    std::int32_t y = 0; ///< global frames: longitude [deg * 1e7]; local: y [m * 1e4]
    float z = 0;        ///< altitude [m] in the item's frame
    std::uint16_t seq = 0;
    MavCmd command = MavCmd::nav_waypoint;
    std::uint8_t target_system = 0;
    std::uint8_t target_component = 0;
    MavFrame frame = MavFrame::global;
    std::uint8_t current = 0;        ///< 1 for the current item (deprecated on upload)
    std::uint8_t autocontinue = 0;   ///< 1: continue to the next item when done
    MissionType mission_type = MissionType::mission;  ///< extension
};

/// AUTOPILOT_VERSION (148): capabilities and versions, sent on MAV_CMD_REQUEST_MESSAGE 148.
struct AutopilotVersion {
    static constexpr std::uint32_t id = 148;
    static constexpr std::uint8_t crc_extra = 178;
    static constexpr std::uint8_t min_len = 60, max_len = 78;
    std::uint64_t capabilities = 0;       ///< MAV_PROTOCOL_CAPABILITY bits (mav_protocol_capability::*)
    std::uint64_t uid = 0;                ///< hardware id, 0 unknown
    std::uint32_t flight_sw_version = 0;  ///< major, minor, patch, type bytes
    std::uint32_t middleware_sw_version = 0;
    std::uint32_t os_sw_version = 0;
    std::uint32_t board_version = 0;
    std::uint16_t vendor_id = 0;
    std::uint16_t product_id = 0;
    std::array<std::uint8_t, 8> flight_custom_version{};  ///< e.g. the first bytes of a git hash
    std::array<std::uint8_t, 8> middleware_custom_version{};
    std::array<std::uint8_t, 8> os_custom_version{};
    std::array<std::uint8_t, 18> uid2{};  ///< extension: 18-byte hardware id
};

/// HOME_POSITION (242): the position the vehicle returns to.
struct HomePosition {
    static constexpr std::uint32_t id = 242;
    static constexpr std::uint8_t crc_extra = 104;
    static constexpr std::uint8_t min_len = 52, max_len = 60;
    std::int32_t lat_degE7 = 0;       ///< latitude, WGS-84 [deg * 1e7]
    std::int32_t lon_degE7 = 0;       ///< longitude, WGS-84 [deg * 1e7]
    std::int32_t alt_mm = 0;          ///< altitude above MSL [mm]
    float x_m = 0, y_m = 0, z_m = 0;  ///< local position of home [m, local NED]
    std::array<float, 4> q{};         ///< surface orientation (w, x, y, z)
    float approach_x_m = 0, approach_y_m = 0, approach_z_m = 0;  ///< approach vector end [m, local NED]
    std::uint64_t time_usec = 0;      ///< extension: timestamp [us], 0 unknown
};

/// COMMAND_LONG (76): a MAV_CMD with seven float parameters.
struct CommandLong {
    static constexpr std::uint32_t id = 76;
    static constexpr std::uint8_t crc_extra = 152;
    static constexpr std::uint8_t min_len = 33, max_len = 33;
    float param1 = 0, param2 = 0, param3 = 0, param4 = 0, param5 = 0, param6 = 0, param7 = 0;
    MavCmd command = MavCmd::nav_waypoint;
    std::uint8_t target_system = 0;
    std::uint8_t target_component = 0;
    std::uint8_t confirmation = 0;   ///< 0 first transmission, +1 per retransmission
};

/// COMMAND_ACK (77): result of a command.
struct CommandAck {
    static constexpr std::uint32_t id = 77;
    static constexpr std::uint8_t crc_extra = 143;
    static constexpr std::uint8_t min_len = 3, max_len = 10;
    MavCmd command = MavCmd::nav_waypoint;
    MavResult result = MavResult::accepted;
    std::uint8_t progress = 0;          ///< extension: percent while in progress, 255 unknown
    std::int32_t result_param2 = 0;     ///< extension: command-specific
    std::uint8_t target_system = 0;     ///< extension
    std::uint8_t target_component = 0;  ///< extension
};

/// STATUSTEXT (253): a human-readable status line.
struct StatusText {
    static constexpr std::uint32_t id = 253;
    static constexpr std::uint8_t crc_extra = 83;
    static constexpr std::uint8_t min_len = 51, max_len = 54;
    static constexpr std::size_t text_len = 50;
    MavSeverity severity = MavSeverity::emergency;
    std::string text;                ///< at most 50 bytes, no NUL on the wire if 50 long
    std::uint16_t chunk_id = 0;      ///< extension "id": groups chunks of one long text; 0 single
    std::uint8_t chunk_seq = 0;      ///< extension: chunk number from 0
};

// ---------------------------------------------------------------------------------------------
// Payload packing. `p` points to M::max_len bytes; unpack reads a zero-extended payload.

void pack(const Heartbeat& m, std::uint8_t* p);
void pack(const GlobalPositionInt& m, std::uint8_t* p);
void pack(const MissionRequest& m, std::uint8_t* p);
void pack(const MissionSetCurrent& m, std::uint8_t* p);
void pack(const MissionCurrent& m, std::uint8_t* p);
void pack(const MissionRequestList& m, std::uint8_t* p);
void pack(const MissionCount& m, std::uint8_t* p);
void pack(const MissionClearAll& m, std::uint8_t* p);
void pack(const MissionItemReached& m, std::uint8_t* p);
void pack(const MissionAck& m, std::uint8_t* p);
void pack(const MissionRequestInt& m, std::uint8_t* p);
void pack(const MissionItemInt& m, std::uint8_t* p);
void pack(const AutopilotVersion& m, std::uint8_t* p);
void pack(const HomePosition& m, std::uint8_t* p);
void pack(const CommandLong& m, std::uint8_t* p);
void pack(const CommandAck& m, std::uint8_t* p);
/// Throws core::UsageError if the text is longer than 50 bytes.
void pack(const StatusText& m, std::uint8_t* p);

void unpack(const std::uint8_t* p, Heartbeat& m);
void unpack(const std::uint8_t* p, GlobalPositionInt& m);
void unpack(const std::uint8_t* p, MissionRequest& m);
void unpack(const std::uint8_t* p, MissionSetCurrent& m);
void unpack(const std::uint8_t* p, MissionCurrent& m);
void unpack(const std::uint8_t* p, MissionRequestList& m);
void unpack(const std::uint8_t* p, MissionCount& m);
void unpack(const std::uint8_t* p, MissionClearAll& m);
void unpack(const std::uint8_t* p, MissionItemReached& m);
void unpack(const std::uint8_t* p, MissionAck& m);
void unpack(const std::uint8_t* p, MissionRequestInt& m);
void unpack(const std::uint8_t* p, MissionItemInt& m);
void unpack(const std::uint8_t* p, AutopilotVersion& m);
void unpack(const std::uint8_t* p, HomePosition& m);
void unpack(const std::uint8_t* p, CommandLong& m);
void unpack(const std::uint8_t* p, CommandAck& m);
void unpack(const std::uint8_t* p, StatusText& m);

namespace detail {
[[noreturn]] void throw_wrong_message(std::uint32_t got, std::uint32_t want);
[[noreturn]] void throw_payload_too_long(std::uint32_t msgid, std::size_t len, std::size_t max);
}  // namespace detail

/// Encode a message as one MAVLink 2 frame (truncated; signed when `signing` is given).
template <class M>
std::vector<std::uint8_t> encode(const M& m, const Header& header, Signing* signing = nullptr) {
    std::array<std::uint8_t, M::max_len> buf{};
    pack(m, buf.data());
    return encode_frame(header, M::id, M::crc_extra, buf.data(), buf.size(), signing);
}

/// Decode a frame's payload as message M (zero-extending a truncated payload).
/// Throws core::DataError if the frame holds another message id or too long a payload.
template <class M>
M decode(const Frame& f) {
    if (f.msgid != M::id) detail::throw_wrong_message(f.msgid, M::id);
    if (f.payload.size() > M::max_len) detail::throw_payload_too_long(f.msgid, f.payload.size(), M::max_len);
    std::array<std::uint8_t, M::max_len> buf{};
    for (std::size_t i = 0; i < f.payload.size(); ++i) buf[i] = f.payload[i];
    M m{};
    unpack(buf.data(), m);
    return m;
}

/// Decode `f` as M if it holds message M, else nullopt.
template <class M>
std::optional<M> try_decode(const Frame& f) {
    if (f.msgid != M::id) return std::nullopt;
    return decode<M>(f);
}

}  // namespace ohby::link
