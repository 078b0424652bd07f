// Ground-station mission protocol client: upload, download, clear, set current, commands.
#include "ohby/link/mission_client.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "ohby/core/error.hpp"

namespace ohby::link {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

namespace {

milliseconds left_until(Clock::time_point t) {
    const auto d = std::chrono::duration_cast<milliseconds>(t - Clock::now());
    return d.count() > 0 ? d : milliseconds(0);
}

std::string result_name(MissionResult r) {
    const auto s = to_string(r);
    return s.empty() ? "MAV_MISSION_RESULT " + std::to_string(static_cast<int>(r)) : "MAV_MISSION_" + std::string(s);
}

std::string result_name(MavResult r) {
    const auto s = to_string(r);
    return s.empty() ? "MAV_RESULT " + std::to_string(static_cast<int>(r)) : "MAV_RESULT_" + std::string(s);
}

bool same_float(float a, float b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

}  // namespace

std::string command_name(MavCmd cmd) {
    const auto s = to_string(cmd);
    return s.empty() ? "MAV_CMD " + std::to_string(static_cast<unsigned>(cmd)) : "MAV_CMD_" + std::string(s);
}

MissionClient::MissionClient(Connection& conn, MissionClientOptions options)
    : conn_(conn), options_(options) {
    telemetry_.last_heard = Clock::now();  // a vehicle never heard is silent from here on
    if (options_.retries < 0) throw core::UsageError("retries must not be negative: " + std::to_string(options_.retries));
    if (options_.item_timeout.count() <= 0 || options_.handshake_timeout.count() <= 0)
        throw core::UsageError("timeouts must be positive");
}

bool MissionClient::from_target(const Frame& f) const {
    if (options_.target_system != 0 && f.sysid != options_.target_system) return false;
    if (options_.target_component != 0 && f.compid != options_.target_component) return false;
    return true;
}

bool MissionClient::addressed_to_us(std::uint8_t target_system) const {
    return target_system == 0 || target_system == conn_.options().sysid;
}

std::optional<Frame> MissionClient::poll(milliseconds timeout) {
    const auto deadline = Clock::now() + timeout;
    for (;;) {
        auto f = conn_.receive(left_until(deadline));
        if (!f) return std::nullopt;
        if (f->sysid == conn_.options().sysid && f->compid == conn_.options().compid) continue;  // our echo
        if (auto hb = try_decode<Heartbeat>(*f)) {
            if (hb->type == mav_type::gcs || hb->autopilot == mav_autopilot::invalid) continue;
            if (!from_target(*f)) continue;
            telemetry_.heartbeat = *hb;
            telemetry_.last_heard = Clock::now();
            return f;
        }
        if (!from_target(*f)) continue;
        // Before the first heartbeat the target is not known: only a heartbeat says "vehicle".
        if (options_.target_system != 0) telemetry_.last_heard = Clock::now();
        if (auto m = try_decode<MissionCurrent>(*f)) {
            telemetry_.current = *m;
            ++telemetry_.current_count;
        } else if (auto p = try_decode<GlobalPositionInt>(*f)) {
            telemetry_.position = *p;
            ++telemetry_.position_count;
        } else if (auto h = try_decode<HomePosition>(*f)) {
            telemetry_.home = *h;
        } else if (auto v = try_decode<AutopilotVersion>(*f)) {
            telemetry_.version = *v;
        } else if (auto r = try_decode<MissionItemReached>(*f)) {
            telemetry_.reached.push_back(r->seq);
        } else if (auto t = try_decode<StatusText>(*f)) {
            telemetry_.texts.push_back(*t);
        }
        return f;
    }
}

Heartbeat MissionClient::wait_heartbeat() {
    const auto deadline = Clock::now() + options_.heartbeat_timeout;
    // A listening vehicle (udpin:, tcpin:) learns where we are from our first frame: announce
    // ourselves as a ground station every 500 ms while waiting.
    Heartbeat gcs;
    gcs.type = mav_type::gcs;
    gcs.autopilot = mav_autopilot::invalid;
    gcs.system_status = mav_state::active;
    auto next_announce = Clock::now();
    for (;;) {
        if (Clock::now() >= next_announce) {
            conn_.send(gcs);
            next_announce = Clock::now() + milliseconds(500);
        }
        auto f = poll(std::min(left_until(deadline), left_until(next_announce)));
        if (!f && Clock::now() < deadline) continue;
        if (!f) {
            const std::string who = options_.target_system ? "system " + std::to_string(options_.target_system)
                                                           : std::string("any vehicle");
            throw core::UnavailableError(conn_.transport().name(),
                                         "no heartbeat from " + who + " in " +
                                             std::to_string(options_.heartbeat_timeout.count()) + " ms");
        }
        if (f->msgid != Heartbeat::id) continue;
        if (options_.target_system == 0) options_.target_system = f->sysid;
        if (options_.target_component == 0) options_.target_component = f->compid;
        return *telemetry_.heartbeat;
    }
}

void MissionClient::ensure_target() {
    if (options_.target_system == 0 || options_.target_component == 0) wait_heartbeat();
}

void MissionClient::check_alive(const std::string& step) const {
    const auto quiet = std::chrono::duration_cast<milliseconds>(Clock::now() - telemetry_.last_heard);
    if (quiet >= options_.heartbeat_timeout)
        throw core::UnavailableError(conn_.transport().name(), step + ": vehicle silent for " +
                                                                   std::to_string(quiet.count()) +
                                                                   " ms (no heartbeat or other frame)");
}

void MissionClient::give_up(const std::string& step, const std::string& what) {
    // Alive but not answering (75), or gone (69): wait for any frame until the heartbeat timeout
    // since the last one; a live vehicle heartbeats at 1 Hz or more.
    const auto heard = telemetry_.last_heard;
    while (telemetry_.last_heard == heard) {
        const auto left = left_until(heard + options_.heartbeat_timeout);
        if (left.count() == 0) check_alive(step);
        poll(left);
    }
    throw core::TimeoutError(conn_.transport().name(), what);
}

void MissionClient::type_unsupported(MissionType type, const std::string& what, const std::string& how) {
    MissionAck cancel;  // ends the transfer the vehicle believes it is in
    cancel.target_system = options_.target_system;
    cancel.target_component = options_.target_component;
    cancel.type = MissionResult::operation_cancelled;
    cancel.mission_type = MissionType::mission;
    conn_.send(cancel);
    throw MissionTypeUnsupported(conn_.transport().name(),
                                 what + ": the vehicle answered with " + how +
                                     " for mission type 0: it has no " + type_word(type) + " protocol",
                                 type);
}

void MissionClient::upload(std::vector<MissionItemInt> items, MissionType type) {
    ensure_target();
    const auto n = static_cast<std::uint16_t>(items.size());
    if (items.size() > 65535) throw core::UsageError("too many mission items: " + std::to_string(items.size()));
    for (std::size_t i = 0; i < items.size(); ++i) {
        items[i].seq = static_cast<std::uint16_t>(i);
        items[i].mission_type = type;
        items[i].target_system = options_.target_system;
        items[i].target_component = options_.target_component;
        items[i].current = 0;
    }
    MissionCount count;
    count.count = n;
    count.target_system = options_.target_system;
    count.target_component = options_.target_component;
    count.mission_type = type;
    conn_.send(count);
    progress_ = UploadProgress{type, n, 0, n == 0};

    const std::string what = type_word(type) + " upload";
    bool started = false;           // a request was heard
    bool final_sent = n == 0;       // the last item went out at least once
    int attempts = 0;
    std::optional<std::uint16_t> last_sent;
    Clock::time_point last_sent_at{};
    bool nacked = false;  // a NACK waiting to be confirmed by silence
    MissionResult nack = MissionResult::accepted;
    std::optional<std::uint16_t> nack_item;
    auto last_activity = Clock::now();

    for (;;) {
        const auto wait = (started || nacked) ? options_.item_timeout : options_.handshake_timeout;
        auto f = poll(left_until(last_activity + wait));
        if (!f) {
            check_alive(what);
            if (nacked) {
                const std::string item = nack_item ? "item " + std::to_string(*nack_item) + " of " + std::to_string(n) +
                                                         " (" + command_name(items[*nack_item].command) + ")"
                                                   : "the item count " + std::to_string(n);
                if (nack == MissionResult::operation_cancelled)  // the vehicle timed out on us
                    throw core::TimeoutError(conn_.transport().name(), "vehicle gave up the " + what + " at " + item +
                                                                           ": " + result_name(nack));
                throw core::ProtocolError(conn_.transport().name(),
                                          "vehicle refused the " + what + " at " + item + ": " + result_name(nack));
            }
            if (++attempts > options_.retries) {
                if (!started)
                    give_up(what, what + ": MISSION_COUNT not answered after " + std::to_string(options_.retries + 1) +
                                      " tries");
                give_up(what, what + ": no request or MISSION_ACK after item " + std::to_string(*last_sent) + " of " +
                                  std::to_string(n) + " (" + std::to_string(options_.retries + 1) + " tries)");
            }
            ++stats_.resends;
            if (!started) {
                conn_.send(count);
            } else {
                conn_.send(items[*last_sent]);  // lost item or lost request: the vehicle re-requests or acks
                last_sent_at = Clock::now();
            }
            last_activity = Clock::now();
            continue;
        }
        std::optional<std::uint16_t> req;
        // A vehicle without mission types answers a fence or rally COUNT as a mission upload:
        // broken off before any item is sent, so no fence vertex becomes a way-point.
        const bool typed = type != MissionType::mission;
        if (auto r = try_decode<MissionRequestInt>(*f)) {
            if (!addressed_to_us(r->target_system)) continue;
            if (typed && !started && r->mission_type == MissionType::mission)
                type_unsupported(type, what, "MISSION_REQUEST_INT " + std::to_string(r->seq));
            if (r->mission_type == type) req = r->seq;
        } else if (auto r1 = try_decode<MissionRequest>(*f)) {
            if (!addressed_to_us(r1->target_system)) continue;
            if (typed && !started && r1->mission_type == MissionType::mission)
                type_unsupported(type, what, "MISSION_REQUEST " + std::to_string(r1->seq));
            if (r1->mission_type == type) req = r1->seq;
        } else if (auto a = try_decode<MissionAck>(*f)) {
            if (!addressed_to_us(a->target_system)) continue;
            if (typed && !started && a->mission_type == MissionType::mission && a->type != MissionResult::accepted)
                type_unsupported(type, what, "MISSION_ACK " + result_name(a->type));
            if (a->mission_type != type) continue;
            if (a->type == MissionResult::accepted) {
                if (!final_sent) {
                    ++stats_.stale_acks_ignored;
                    continue;
                }
                return;
            }
            if (nacked) ++stats_.nacks_tolerated;
            nack = a->type;
            nacked = true;
            nack_item = last_sent;
            last_activity = Clock::now();
            continue;
        }
        if (!req) continue;
        if (*req >= n)
            throw core::ProtocolError(conn_.transport().name(), what + ": vehicle requested item " +
                                                                     std::to_string(*req) + " of " + std::to_string(n));
        if (nacked) {
            ++stats_.nacks_tolerated;
            nacked = false;
        }
        started = true;
        attempts = 0;
        const auto now = Clock::now();
        if (last_sent && *last_sent == *req && now - last_sent_at < options_.debounce) {
            ++stats_.duplicates_ignored;
            last_activity = now;
            continue;
        }
        conn_.send(items[*req]);
        last_sent = *req;
        last_sent_at = now;
        last_activity = now;
        progress_.items_sent = std::max<std::uint16_t>(progress_.items_sent, static_cast<std::uint16_t>(*req + 1));
        if (*req + 1 == n) final_sent = progress_.all_sent = true;
    }
}

std::vector<MissionItemInt> MissionClient::download(MissionType type) {
    ensure_target();
    const std::string what = type_word(type) + " download";
    MissionRequestList list;
    list.target_system = options_.target_system;
    list.target_component = options_.target_component;
    list.mission_type = type;
    conn_.send(list);

    std::optional<std::uint16_t> count;
    int attempts = 0;
    auto last_activity = Clock::now();
    while (!count) {
        auto f = poll(left_until(last_activity + options_.handshake_timeout));
        if (!f) {
            check_alive(what);
            if (++attempts > options_.retries)
                give_up(what, what + ": MISSION_REQUEST_LIST not answered after " + std::to_string(options_.retries + 1) +
                                  " tries");
            ++stats_.resends;
            conn_.send(list);
            last_activity = Clock::now();
            continue;
        }
        if (auto c = try_decode<MissionCount>(*f)) {
            if (!addressed_to_us(c->target_system)) continue;
            if (type != MissionType::mission && c->mission_type == MissionType::mission)
                type_unsupported(type, what, "MISSION_COUNT " + std::to_string(c->count));
            if (c->mission_type == type) count = c->count;
        } else if (auto a = try_decode<MissionAck>(*f)) {
            if (a->mission_type == type && addressed_to_us(a->target_system) && a->type != MissionResult::accepted)
                throw core::ProtocolError(conn_.transport().name(),
                                          "vehicle refused the " + what + ": " + result_name(a->type));
        }
    }

    std::vector<MissionItemInt> items;
    items.reserve(*count);
    for (std::uint16_t seq = 0; seq < *count; ++seq) {
        MissionRequestInt req;
        req.seq = seq;
        req.target_system = options_.target_system;
        req.target_component = options_.target_component;
        req.mission_type = type;
        conn_.send(req);
        attempts = 0;
        last_activity = Clock::now();
        for (;;) {
            auto f = poll(left_until(last_activity + options_.item_timeout));
            if (!f) {
                check_alive(what);
                if (++attempts > options_.retries)
                    give_up(what, what + ": item " + std::to_string(seq) + " of " + std::to_string(*count) +
                                      " not received after " + std::to_string(options_.retries + 1) + " tries");
                ++stats_.resends;
                conn_.send(req);
                last_activity = Clock::now();
                continue;
            }
            if (auto it = try_decode<MissionItemInt>(*f)) {
                if (it->mission_type != type || !addressed_to_us(it->target_system)) continue;
                if (it->seq != seq) {
                    ++stats_.duplicates_ignored;
                    continue;
                }
                items.push_back(*it);
                break;
            }
            if (auto a = try_decode<MissionAck>(*f)) {
                if (a->mission_type == type && addressed_to_us(a->target_system) && a->type != MissionResult::accepted) {
                    ++stats_.nacks_tolerated;  // e.g. a late NACK of a duplicate request; the retry decides
                }
            }
        }
    }
    MissionAck ack;
    ack.target_system = options_.target_system;
    ack.target_component = options_.target_component;
    ack.type = MissionResult::accepted;
    ack.mission_type = type;
    conn_.send(ack);
    return items;
}

void MissionClient::clear(MissionType type) {
    ensure_target();
    MissionClearAll m;
    m.target_system = options_.target_system;
    m.target_component = options_.target_component;
    m.mission_type = type;
    conn_.send(m);
    int attempts = 0;
    auto last_activity = Clock::now();
    for (;;) {
        auto f = poll(left_until(last_activity + options_.handshake_timeout));
        const std::string what = "clear (" + type_word(type) + ")";
        if (!f) {
            check_alive(what);
            if (++attempts > options_.retries)
                give_up(what, "MISSION_CLEAR_ALL (" + type_word(type) + ") not acknowledged after " +
                                  std::to_string(options_.retries + 1) + " tries");
            ++stats_.resends;
            conn_.send(m);
            last_activity = Clock::now();
            continue;
        }
        if (auto a = try_decode<MissionAck>(*f)) {
            if (!addressed_to_us(a->target_system)) continue;
            if ((type == MissionType::fence || type == MissionType::rally) && a->mission_type == MissionType::mission)
                type_unsupported(type, what, "MISSION_ACK " + result_name(a->type));
            if (a->mission_type != type) continue;
            if (a->type != MissionResult::accepted)
                throw core::ProtocolError(conn_.transport().name(),
                                          "vehicle refused to clear the " + type_word(type) + ": " + result_name(a->type));
            return;
        }
    }
}

MissionCurrent MissionClient::set_current(std::uint16_t seq) {
    ensure_target();
    MissionSetCurrent m;
    m.seq = seq;
    m.target_system = options_.target_system;
    m.target_component = options_.target_component;
    conn_.send(m);
    int attempts = 0;
    auto last_activity = Clock::now();
    for (;;) {
        auto f = poll(left_until(last_activity + options_.handshake_timeout));
        if (!f) {
            check_alive("set current");
            if (++attempts > options_.retries)
                give_up("set current", "MISSION_SET_CURRENT " + std::to_string(seq) + " not confirmed after " +
                                           std::to_string(options_.retries + 1) + " tries");
            ++stats_.resends;
            conn_.send(m);
            last_activity = Clock::now();
            continue;
        }
        if (auto c = try_decode<MissionCurrent>(*f)) {
            if (c->seq == seq) return *c;
        }
    }
}

CommandAck MissionClient::command(MavCmd cmd, const std::array<float, 7>& p) {
    ensure_target();
    CommandLong m;
    m.param1 = p[0], m.param2 = p[1], m.param3 = p[2], m.param4 = p[3];
    m.param5 = p[4], m.param6 = p[5], m.param7 = p[6];
    m.command = cmd;
    m.target_system = options_.target_system;
    m.target_component = options_.target_component;
    m.confirmation = 0;
    conn_.send(m);
    int attempts = 0;
    auto last_activity = Clock::now();
    for (;;) {
        auto f = poll(left_until(last_activity + options_.handshake_timeout));
        if (!f) {
            check_alive(command_name(cmd));
            if (++attempts > options_.retries)
                give_up(command_name(cmd),
                        command_name(cmd) + " not acknowledged after " + std::to_string(options_.retries + 1) + " tries");
            ++stats_.resends;
            m.confirmation = static_cast<std::uint8_t>(std::min(attempts, 255));
            conn_.send(m);
            last_activity = Clock::now();
            continue;
        }
        auto a = try_decode<CommandAck>(*f);
        if (!a || a->command != cmd) continue;
        if (a->target_system != 0 && !addressed_to_us(a->target_system)) continue;
        if (a->result == MavResult::in_progress) {
            last_activity = Clock::now();
            continue;
        }
        if (a->result != MavResult::accepted)
            throw core::ProtocolError(conn_.transport().name(),
                                      "vehicle refused " + command_name(cmd) + ": " + result_name(a->result));
        return *a;
    }
}

CommandAck MissionClient::start_mission(std::uint16_t first, std::uint16_t last) {
    return command(MavCmd::mission_start, {static_cast<float>(first), static_cast<float>(last), 0, 0, 0, 0, 0});
}

CommandAck MissionClient::pause() { return command(MavCmd::do_pause_continue, {0, 0, 0, 0, 0, 0, 0}); }

CommandAck MissionClient::resume() { return command(MavCmd::do_pause_continue, {1, 0, 0, 0, 0, 0, 0}); }

CommandAck MissionClient::return_to_launch() { return command(MavCmd::nav_return_to_launch); }

void MissionClient::request_messages(std::vector<StreamRequest>& requests) {
    ensure_target();
    // Commands of one MAV_CMD share their COMMAND_ACK (it names no parameter): one at a time.
    for (auto& r : requests) {
        const bool once = r.interval_us == 0;
        auto arrived = [&] {
            return (r.msgid == AutopilotVersion::id && telemetry_.version) ||
                   (r.msgid == HomePosition::id && telemetry_.home);
        };
        CommandLong m;
        m.target_system = options_.target_system;
        m.target_component = options_.target_component;
        m.command = once ? MavCmd::request_message : MavCmd::set_message_interval;
        m.param1 = static_cast<float>(r.msgid);
        m.param2 = once ? 0.0f : static_cast<float>(r.interval_us);
        bool fallback = false;  // the older command for the same message
        bool heard = false;     // any answer to this request
        for (int attempt = 0; attempt <= options_.retries; ++attempt) {
            if (once && arrived()) break;
            conn_.send(m);  // a fresh request each time (confirmation 0): asking again is wanted
            if (attempt > 0) ++stats_.resends;
            const auto deadline = Clock::now() + options_.item_timeout;
            bool done = false;
            while (!done) {
                auto f = poll(left_until(deadline));
                if (!f) break;
                if (once && arrived()) {
                    heard = done = true;
                    break;
                }
                auto a = try_decode<CommandAck>(*f);
                if (!a || a->command != m.command) continue;
                if (a->target_system != 0 && !addressed_to_us(a->target_system)) continue;
                heard = true;
                r.result = a->result;
                if (a->result == MavResult::in_progress) continue;
                if (!once || a->result != MavResult::accepted) done = true;
            }
            if (!done) {
                check_alive("message request");
                continue;
            }
            if (!once || arrived() || *r.result == MavResult::accepted) break;
            // Refused: autopilots older than REQUEST_MESSAGE know a command of their own.
            const MavCmd older = r.msgid == AutopilotVersion::id ? MavCmd::request_autopilot_capabilities
                               : r.msgid == HomePosition::id   ? MavCmd::get_home_position
                                                               : m.command;
            if (fallback || older == m.command) break;
            fallback = true;
            m.command = older;
            m.param1 = 1;  // REQUEST_AUTOPILOT_CAPABILITIES: 1 asks; GET_HOME_POSITION ignores it
            r.result.reset();
        }
        if (!heard) return;  // the vehicle ignores these requests: do not spend time on the rest
    }
}

MissionCurrent MissionClient::wait_current(milliseconds timeout) {
    ensure_target();
    const auto deadline = Clock::now() + timeout;
    for (;;) {
        auto f = poll(left_until(deadline));
        if (!f) give_up("MISSION_CURRENT", "no MISSION_CURRENT in " + std::to_string(timeout.count()) + " ms");
        if (f->msgid == MissionCurrent::id) return *telemetry_.current;
    }
}

GlobalPositionInt MissionClient::wait_position(milliseconds timeout) {
    ensure_target();
    const auto deadline = Clock::now() + timeout;
    for (;;) {
        auto f = poll(left_until(deadline));
        if (!f) give_up("GLOBAL_POSITION_INT", "no GLOBAL_POSITION_INT in " + std::to_string(timeout.count()) + " ms");
        if (f->msgid == GlobalPositionInt::id) return *telemetry_.position;
    }
}

bool same_items(const std::vector<MissionItemInt>& a, const std::vector<MissionItemInt>& b, std::string* why) {
    auto fail = [&](const std::string& s) {
        if (why) *why = s;
        return false;
    };
    if (a.size() != b.size())
        return fail("item count " + std::to_string(a.size()) + " differs from " + std::to_string(b.size()));
    for (std::size_t i = 0; i < a.size(); ++i) {
        const auto& x = a[i];
        const auto& y = b[i];
        const std::string at = "item " + std::to_string(i) + ": ";
        if (x.command != y.command) return fail(at + command_name(x.command) + " differs from " + command_name(y.command));
        if (x.frame != y.frame)
            return fail(at + "frame " + std::to_string(static_cast<int>(x.frame)) + " differs from " +
                        std::to_string(static_cast<int>(y.frame)));
        if (!same_float(x.param1, y.param1) || !same_float(x.param2, y.param2) || !same_float(x.param3, y.param3) ||
            !same_float(x.param4, y.param4))
            return fail(at + "parameters differ");
        if (x.x != y.x || x.y != y.y) return fail(at + "position differs");
        if (std::fabs(x.z - y.z) > 1e-3f) return fail(at + "altitude differs");
        if (x.autocontinue != y.autocontinue) return fail(at + "autocontinue differs");
    }
    return true;
}

}  // namespace ohby::link
