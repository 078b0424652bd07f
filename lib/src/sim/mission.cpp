// Way-point mission -> Motion: legs with speed changes and climbs, fly-by turns or stops.
#include "ohby/sim/mission.hpp"

#include <cmath>

#include "ohby/core/error.hpp"
#include "ohby/core/units.hpp"
#include "ohby/math/rotation.hpp"
#include "text.hpp"

namespace ohby::sim {

using Eigen::Vector2d;

namespace {

double bearing(const Vector2d& from, const Vector2d& to) { return std::atan2(to.y() - from.y(), to.x() - from.x()); }

Segment seg(const std::string& kind, const std::string& where) {
    Segment s;
    s.kind = kind;
    s.where = where;
    return s;
}

}  // namespace

Motion mission_motion(const std::vector<MissionPoint>& pts, const MissionOptions& o) {
    if (pts.size() < 2) throw core::DataError(pts.empty() ? "" : pts.front().where, "a mission needs at least 2 way-points");
    if (!(o.speed_mps > 0.0)) throw core::UsageError("mission speed " + detail::num(o.speed_mps) + " m/s is not positive");
    if (!(o.bank_rad > 0.0 && o.bank_rad < core::deg2rad(80.0)) && !(o.turn_rate_radps > 0.0)) {
        throw core::UsageError("turn bank " + detail::deg(o.bank_rad) + " deg is outside (0, 80)");
    }
    if (!(o.climb_rate_mps > 0.0) || !(o.yaw_rate_radps > 0.0) || !(o.transition_s > 0.0)) {
        throw core::UsageError("climb rate, yaw rate and transition time must be positive");
    }
    const geo::LocalNed ned(pts.front().llh);
    std::vector<Vector2d> p;
    for (const MissionPoint& w : pts) p.push_back(ned.llh_to_ned(w.llh).head<2>());
    const std::size_t n = pts.size();
    auto horizontal = [&](std::size_t i, std::size_t j) { return (p[j] - p[i]).norm() >= 1.0; };

    // Initial heading: towards the first way-point that is not straight above the start.
    double yaw0 = 0.0;
    for (std::size_t k = 1; k < n; ++k) {
        if (horizontal(0, k)) {
            yaw0 = bearing(p[0], p[k]);
            break;
        }
    }
    Motion m(o.t0_s, pts.front().llh, yaw0, 0.0);
    MotionOptions mo;
    mo.transition_s = o.transition_s;
    mo.climb_rate_mps = o.climb_rate_mps;
    Vector2d pos = p[0];  // planned position at m.t_end_s()
    auto advance = [&](const Segment& s) {
        const double t = m.t_end_s();
        m.append(s, mo);
        pos += m.displacement_m(t, m.t_end_s());
    };
    auto yaw_to = [&](double target, const std::string& where) {  // on the spot, at rest
        const double d = math::wrap_pi(target - m.yaw_end_rad());
        if (std::abs(d) < 1e-12) return;
        Segment s = seg("pirouette", where);
        s.yaw_rate_radps = d > 0 ? o.yaw_rate_radps : -o.yaw_rate_radps;
        s.turn_rad = d;
        advance(s);
    };
    auto climb_to = [&](double h, const std::string& where) {
        if (std::abs(h - m.height_m(m.t_end_s())) < 1e-6) return;
        Segment s = seg("climb", where);
        s.to_h_m = h;
        advance(s);
    };

    auto hold = [&](double duration_s) {  // keep speed and heading for duration_s
        const double t = m.t_end_s();
        m.hold(duration_s);
        pos += m.displacement_m(t, m.t_end_s());
    };
    // A straight leg from rest to rest: up to speed u (distance u T / 2), on, and down again.
    auto straight_to = [&](const Vector2d& target, double u, const std::string& where) {
        const double L = (target - pos).norm();
        if (L < 1e-3) return;
        yaw_to(bearing(pos, target), where);
        const double ur = std::min(u, L / o.transition_s);
        Segment s = seg("speed", where);
        s.speed_mps = ur;
        advance(s);
        hold(std::max(0.0, (L - ur * o.transition_s) / ur));
        advance(seg("hover", where));
    };
    // Circles about `centre`, clockwise unless counter_clockwise (see the header): the start point
    // is found from a trial of the entry (speed ramp, then turn-rate ramp) from rest at heading psi.
    auto loiter = [&](const MissionPoint& w, const Vector2d& centre, const Vector2d& next, double u_leg) {
        const double dir = w.counter_clockwise ? -1.0 : 1.0;  // the sign of the yaw rate
        const double r = w.loiter_radius_m;
        const double u = std::min(u_leg, std::sqrt(r * core::g0_mps2 * std::tan(std::min(o.bank_rad, core::deg2rad(45.0)))));
        const double rate = u / r;
        const double turn = w.loiter_turns > 0.0 ? 2.0 * core::pi * w.loiter_turns : rate * w.loiter_s;
        const double psi = bearing(centre, next) + dir * 0.5 * core::pi;  // tangent heading at the start
        Motion trial(0.0, pts.front().llh, psi, 0.0);
        Segment sp = seg("speed", w.where);
        sp.speed_mps = u;
        trial.append(sp, mo);
        Segment ts = seg("turn", w.where);
        ts.yaw_rate_radps = dir * rate;
        ts.turn_rad = dir * turn;
        const double t_turn = trial.t_end_s();
        trial.append(ts, mo);
        const double t_steady = t_turn + o.transition_s;  // the rate has ramped in
        const Vector2d d = trial.displacement_m(0.0, t_steady);
        const double yaw_s = trial.at(t_steady).euler.yaw_rad;
        const Vector2d right(-std::sin(yaw_s), std::cos(yaw_s));  // [n, e] to the right of the heading
        const Vector2d start = centre - (d + r * dir * right);   // the centre on the inside of the turn
        straight_to(start, u_leg, w.where);
        yaw_to(psi, w.where);
        advance(sp);
        advance(ts);
        advance(seg("hover", w.where));
    };

    m.hold(pts[0].hold_s);  // at rest on the first way-point for its hold time, then away
    for (std::size_t k = 1; k < n; ++k) {
        const MissionPoint& w = pts[k];
        const double speed = w.speed_mps > 0.0 ? w.speed_mps : o.speed_mps;
        if (w.orbit_only && (w.loiter_turns > 0.0 || w.loiter_s > 0.0) && w.loiter_radius_m > 0.0) {
            // At rest (the point before stopped): round the centre from the circle's point nearest
            // the vehicle; the next leg starts where the circle ends.
            climb_to(w.llh.h_m, w.where);
            loiter(w, p[k], pos, speed);
            continue;
        }
        // A vertical leg, at rest: from where the vehicle is (after a loiter it is on the circle,
        // not on the previous way-point), so that it ends on the way-point.
        if ((p[k] - pos).norm() < 1.0 && m.speed_end_mps() == 0.0) {
            climb_to(w.llh.h_m, w.where);  // (a landing: straight down)
            m.hold(w.hold_s);
            continue;
        }
        if (m.speed_end_mps() == 0.0) yaw_to(bearing(pos, p[k]), w.where);
        const double yaw = m.yaw_end_rad();
        const Vector2d e_in(std::cos(yaw), std::sin(yaw));
        if (m.speed_end_mps() != speed) {
            Segment s = seg("speed", w.where);
            s.speed_mps = speed;
            advance(s);
        }
        if (!w.land) climb_to(w.llh.h_m, w.where);  // a landing keeps its height until above the spot
        const double u = speed;
        const double remaining = (p[k] - pos).dot(e_in);  // along-track distance left [m]
        const bool last = k + 1 == n;
        const bool loiters = (w.loiter_turns > 0.0 || w.loiter_s > 0.0) && w.loiter_radius_m > 0.0;
        bool stop = last || w.land || w.hold_s > 0.0 || loiters || !horizontal(k, k + 1) || pts[k + 1].orbit_only;
        double turn = 0.0, lead = 0.0;
        Segment ts = seg("turn", w.where);
        const double rate = o.turn_rate_radps > 0.0 ? o.turn_rate_radps : core::g0_mps2 * std::tan(o.bank_rad) / u;
        if (!stop) {
            turn = math::wrap_pi(bearing(p[k], p[k + 1]) - yaw);
            if (std::abs(turn) > o.stop_turn_rad) stop = true;
            // Fixed point: the symmetric turn of angle `turn` starting `lead` before the way-point
            // must end pointing at the next way-point.
            for (int it = 0; it < 30 && !stop && std::abs(turn) > 1e-12; ++it) {
                ts.yaw_rate_radps = turn > 0 ? rate : -rate;
                ts.turn_rad = turn;
                Motion trial = m;
                const double t = trial.t_end_s();
                trial.append(ts, mo);
                const Vector2d d = trial.displacement_m(t, trial.t_end_s());
                const double a = d.dot(e_in), b = e_in.x() * d.y() - e_in.y() * d.x();  // along, right of track
                const double c = 1.0 + std::cos(turn), s = std::sin(turn);
                lead = (a * c + b * s) / (c * c + s * s);  // least squares of d = lead (e_in + e_out)
                const Vector2d exit = p[k] - lead * e_in + d;
                const double next = math::wrap_pi(bearing(exit, p[k + 1]) - yaw);
                const bool converged = std::abs(next - turn) < 1e-10;
                turn = next;
                if (std::abs(turn) > o.stop_turn_rad) stop = true;
                if (converged) break;
            }
        }
        if (stop) {
            // Decelerate from u to rest over the transition: distance u T / 2 (smoothstep mean 1/2).
            hold(std::max(0.0, (remaining - 0.5 * u * o.transition_s) / u));
            Segment h = seg("hover", w.where);
            h.duration_s = w.land ? 0.0 : w.hold_s;
            advance(h);
            if (w.land) {
                climb_to(w.llh.h_m, w.where);  // straight down, then at rest on the ground
                m.hold(w.hold_s);
            }
            if (loiters) {
                loiter(w, p[k], last ? Vector2d(p[k] + Vector2d(1.0, 0.0)) : p[k + 1], u);
            }
        } else {
            hold(std::max(0.0, (remaining - lead) / u));
            if (std::abs(turn) > 1e-12) {
                ts.yaw_rate_radps = turn > 0 ? rate : -rate;
                ts.turn_rad = turn;
                advance(ts);
            }
        }
    }
    return m;
}

}  // namespace ohby::sim
