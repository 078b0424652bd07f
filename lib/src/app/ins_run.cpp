// ins-run: reads imu (and gps) records, integrates the strapdown INS, writes nav records and
// passes every other record through, in time order.
#include "ohby/app/ins_run.hpp"

#include <cmath>
#include <fstream>
#include <memory>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "ohby/app/streams.hpp"
#include "ohby/core/error.hpp"
#include "ohby/core/units.hpp"
#include "ohby/ins/align.hpp"
#include "ohby/ins/strapdown.hpp"
#include "ohby/math/rotation.hpp"

namespace ohby::app {

using core::deg2rad;
using core::rad2deg;

namespace {

Eigen::Vector3d vec3(const std::vector<double>& v, double scale, const char* what) {
    if (v.empty()) return Eigen::Vector3d::Zero();
    if (v.size() != 3) throw core::UsageError(fmt::format("{}: expected 3 values (x y z), got {}", what, v.size()));
    return Eigen::Vector3d(v[0], v[1], v[2]) * scale;
}

/// Fills options missing on the command line from a JSON config file (keys carry units).
void apply_config(InsRunOptions& o) {
    if (o.config.empty()) return;
    std::ifstream f(o.config);
    if (!f) throw core::NoInputError(o.config, "cannot open the config file");
    nlohmann::json j;
    try {
        f >> j;
    } catch (const nlohmann::json::exception& e) {
        throw core::ConfigError(o.config, fmt::format("not valid JSON: {}", e.what()));
    }
    if (!j.is_object()) throw core::ConfigError(o.config, "expected a JSON object");
    auto vec = [&](const char* key, std::vector<double>& dst) {
        if (!j.contains(key) || !dst.empty()) return;
        const auto& v = j[key];
        if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number()) {
            throw core::ConfigError(o.config, fmt::format("key \"{}\": expected [x, y, z] numbers", key));
        }
        dst = {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
    };
    static const char* known[] = {"gyro_bias_dph", "accel_bias_mg", "gyro_scale_ppm", "accel_scale_ppm",
                                  "mount_rpy_deg", "axes"};
    for (const auto& [k, v] : j.items()) {
        bool ok = false;
        for (const char* n : known) ok = ok || k == n;
        if (!ok) throw core::ConfigError(o.config, fmt::format("unknown key \"{}\"", k));
    }
    vec("gyro_bias_dph", o.gyro_bias_dph);
    vec("accel_bias_mg", o.accel_bias_mg);
    vec("gyro_scale_ppm", o.gyro_scale_ppm);
    vec("accel_scale_ppm", o.accel_scale_ppm);
    vec("mount_rpy_deg", o.mount_rpy_deg);
    if (j.contains("axes") && o.axes.empty()) {
        if (!j["axes"].is_string()) throw core::ConfigError(o.config, "key \"axes\": expected a string such as \"-x,-y,-z\"");
        o.axes = j["axes"].get<std::string>();
    }
}

/// A record held back during the alignment window, with its input line.
struct Held {
    rec::Record r;
    std::string line;
};

class InsRun {
public:
    InsRun(InsRunOptions o, const cli::Common& c, core::Reporter& rep) : opt_(std::move(o)), common_(c), report_(rep) {
        apply_config(opt_);
        ins::ImuErrors err;
        err.bg_b = vec3(opt_.gyro_bias_dph, core::dph2radps(1.0), "--gyro-bias-dph");
        err.ba_b = vec3(opt_.accel_bias_mg, core::mg2mps2(1.0), "--accel-bias-mg");
        err.sg_b = vec3(opt_.gyro_scale_ppm, 1e-6, "--gyro-scale-ppm");
        err.sa_b = vec3(opt_.accel_scale_ppm, 1e-6, "--accel-scale-ppm");
        ins_.set_imu_errors(err);
        if (!opt_.axes.empty()) mount_.set_axes(opt_.axes);
        if (!opt_.mount_rpy_deg.empty()) {
            Eigen::Vector3d rpy = vec3(opt_.mount_rpy_deg, deg2rad(1.0), "--mount-rpy-deg");
            mount_.set_rotation({rpy.x(), rpy.y(), rpy.z()});
        }
        if (!opt_.vel_ned_mps.empty()) v0_ = vec3(opt_.vel_ned_mps, 1.0, "--vel-ned-mps");
        const int npos = opt_.lat_deg.has_value() + opt_.lon_deg.has_value() + opt_.h_m.has_value();
        if (npos != 0 && npos != 3) throw core::UsageError("give all of --lat-deg --lon-deg --h-m, or none");
        if (npos == 3) pos_ = geo::Llh{deg2rad(*opt_.lat_deg), deg2rad(*opt_.lon_deg), *opt_.h_m};
        attitude_given_ = (opt_.roll_deg && opt_.pitch_deg && opt_.yaw_deg) || !opt_.init_nav_source.empty();
        if (!opt_.init_nav_source.empty() && (npos || opt_.roll_deg || opt_.pitch_deg || opt_.yaw_deg)) {
            throw core::UsageError("--init-nav-source gives the whole initial state: drop the position and attitude options");
        }
        if (!attitude_given_ && (opt_.roll_deg || opt_.pitch_deg)) {
            throw core::UsageError("give --roll-deg, --pitch-deg and --yaw-deg together, or only --yaw-deg with alignment");
        }
        if (!attitude_given_ && !(opt_.align_s > 0)) {
            throw core::UsageError("no initial attitude: give --roll-deg --pitch-deg --yaw-deg, or --align-s > 0");
        }
        if (opt_.rate_hz < 0) throw core::UsageError("--rate-hz must not be negative");
    }

    int run() {
        Input in = open_input(common_.input, common_, report_);
        out_ = open_output(common_, "ins-run", "nav");
        reader_ = in.reader.get();
        rec::Record r;
        bool header_done = false;
        while (in.reader->next(r)) {
            if (!header_done) {
                header_done = true;
                if (in.reader->has_header()) out_.writer->header().time = in.reader->header().time;
                // The imu records forwarded are in body axes: which mapping made them so.
                if (!opt_.drop_imu) put_mount_meta(out_.writer->header(), opt_.axes, opt_.mount_rpy_deg);
            }
            if (auto* imu = std::get_if<rec::Imu>(&r)) {
                on_imu(*imu, r);
            } else {
                if (auto* g = std::get_if<rec::Gps>(&r)) on_gps(*g);
                if (auto* n = std::get_if<rec::Nav>(&r)) on_nav(*n);
                emit_pass(r);
            }
        }
        if (!started_) {
            if (!held_.empty() || samples_seen_ > 0) {
                flush_held();
                if (aligning()) {
                    throw core::DataError(in.reader->where(), fmt::format(
                        "input ended while gathering the still window ({:.3f} s of still data, {:.3f} s needed at least; "
                        "--align-s {} is its longest, a window ended by motion needs {} s); give a shorter --align-s or the initial attitude",
                        finder_ ? finder_->window().duration_s() : 0.0, std::min(opt_.align_s, opt_.align_min_s),
                        opt_.align_s, opt_.align_min_s));
                }
                if (!opt_.init_nav_source.empty()) {
                    throw core::DataError(in.reader->where(), fmt::format("no nav record of source \"{}\" in the stream to "
                                                                          "start from", opt_.init_nav_source));
                }
                throw core::DataError(in.reader->where(),
                                      "no initial position: no gps record in the stream; give --lat-deg --lon-deg --h-m");
            }
        }
        out_.writer->finish();
        out_.out->close();
        if (in.reader->skipped() > 0) report_.warn(fmt::format("{} record(s) skipped", in.reader->skipped()));
        return finish_status(in.reader->skipped());
    }

private:
    bool aligning() const { return !attitude_given_ && !aligned_; }

    /// Writes a record, or holds it (with its input line) while the alignment window lasts.
    void emit(const rec::Record& r, bool unchanged) {
        if (holding_) {
            held_.push_back({r, unchanged ? std::string(reader_->line()) : std::string()});
            return;
        }
        if (unchanged) out_.writer->pass(*reader_, r);
        else out_.writer->write(r);
    }
    void emit_pass(const rec::Record& r) { emit(r, true); }

    /// Writes the held records up to time `until_s` (untimed ones with them), in order.
    void flush_held(double until_s = INFINITY) {
        std::size_t i = 0;
        for (; i < held_.size(); ++i) {
            const Held& h = held_[i];
            if (rec::time_of(h.r).value_or(-INFINITY) > until_s + 1e-9) break;
            if (h.line.empty()) out_.writer->write(h.r);
            else out_.writer->pass_line(h.line, reader_->format(), h.r);
        }
        held_.erase(held_.begin(), held_.begin() + static_cast<std::ptrdiff_t>(i));
    }

    void on_gps(const rec::Gps& g) {
        if (!pos_) {
            pos_ = geo::Llh{g.lat_rad, g.lon_rad, g.h_m};
            if (!opt_.vel_ned_mps.size() && g.vn_mps && g.ve_mps && g.vd_mps && attitude_given_) {
                v0_ = Eigen::Vector3d(*g.vn_mps, *g.ve_mps, *g.vd_mps);
            }
            report_.info(fmt::format("initial position from the gps record at t = {} s", g.t_s));
        }
    }

    /// With --init-nav-source: the first nav record of that source gives the whole initial state.
    void on_nav(const rec::Nav& n) {
        if (started_ || opt_.init_nav_source.empty() || n.source != opt_.init_nav_source) return;
        init_nav_ = n;
        report_.info(fmt::format("initial state from the {} nav record at t = {} s", n.source, n.t_s));
    }

    void on_imu(const rec::Imu& imu, rec::Record& r) {
        ++samples_seen_;
        ins::ImuSample s;
        s.t_s = imu.t_s;
        s.dt_s = imu.dt_s;
        s.w_ib_b = Eigen::Vector3d(imu.wx_radps, imu.wy_radps, imu.wz_radps);
        s.f_ib_b = Eigen::Vector3d(imu.fx_mps2, imu.fy_mps2, imu.fz_mps2);
        const bool mapped = !mount_.identity();
        if (mapped) {
            s.w_ib_b = mount_.gyro_to_body(s.w_ib_b);
            s.f_ib_b = mount_.accel_to_body(s.f_ib_b);
        }
        check_gap(s);
        last_t_ = s.t_s;
        // The imu record forwarded is the one used: in body axes when a mapping applies.
        auto forward = [&]() {
            if (opt_.drop_imu) return;
            if (mapped) {
                rec::Imu& m = std::get<rec::Imu>(r);
                m.wx_radps = s.w_ib_b.x(); m.wy_radps = s.w_ib_b.y(); m.wz_radps = s.w_ib_b.z();
                m.fx_mps2 = s.f_ib_b.x(); m.fy_mps2 = s.f_ib_b.y(); m.fz_mps2 = s.f_ib_b.z();
            }
            emit(r, !mapped);
        };
        if (started_) {
            ins_.update(s);
            forward();
            maybe_nav();
            if ((ins_.samples() & 0xFFFF) == 0) report_.progress(static_cast<double>(ins_.samples()), -1, "samples");
            return;
        }
        if (aligning()) {
            // Hold everything from the first alignment sample on, so that records stay in time
            // order around the first nav record at the window's end.
            holding_ = true;
            if (!finder_) finder_ = std::make_unique<ins::StillFinder>(finder_options());
            ins::ImuSample c = ins::compensate(s, ins_.imu_errors());
            const ins::StillFinder::State state = finder_->add(c);
            forward();
            if (state == ins::StillFinder::State::failed) {
                throw core::DataError(reader_->where(), fmt::format(
                    "no still window of at least {:.3g} s in the first {:.3g} s of imu samples (last: {}); start at a "
                    "stationary interval or give --roll-deg --pitch-deg --yaw-deg",
                    std::min(opt_.align_min_s, opt_.align_s), std::max(opt_.align_s, 30.0), finder_->ended_by()));
            }
            if (state == ins::StillFinder::State::done) finish_alignment();
            return;
        }
        if (!opt_.init_nav_source.empty()) {
            // Start from the nav record's state with the first sample that ends after it.
            if (!init_nav_ || s.t_s <= init_nav_->t_s + 1e-9) {
                forward();
                return;
            }
            pos_ = geo::Llh{init_nav_->lat_rad, init_nav_->lon_rad, init_nav_->h_m};
            v0_ = Eigen::Vector3d(init_nav_->vn_mps, init_nav_->ve_mps, init_nav_->vd_mps);
            start(s.t_s - s.dt_s, {init_nav_->roll_rad, init_nav_->pitch_rad, init_nav_->yaw_rad});
            ins_.update(s);
            forward();
            maybe_nav();
            return;
        }
        // Attitude given: start at the first sample once the position is known.
        if (!pos_) {
            forward();
            return;
        }
        start(s.t_s - s.dt_s, given_attitude());
        ins_.update(s);
        forward();
        maybe_nav();
    }

    void check_gap(ins::ImuSample& s) {
        if (!last_t_) return;
        const double gap = (s.t_s - s.dt_s) - *last_t_;
        // A sample whose interval mostly lies before the previous one ended (a duplicated record,
        // or overlapping timestamps) would integrate the same motion twice: refused, never
        // integrated silently. Half a sample of jitter is tolerated (real logs show none).
        if (-gap > 0.5 * s.dt_s) {
            throw core::DataError(reader_->where(), fmt::format(
                "field \"t_s\": imu sample {} s (dt {} s) starts {:.6g} s before the previous one ended at {} s "
                "(a duplicated or overlapping record)", s.t_s, s.dt_s, -gap, *last_t_));
        }
        if (gap > opt_.max_gap_s) {
            const std::string what = fmt::format("gap of {:.6g} s in the imu samples before t = {} s (--max-gap-s {})",
                                                 gap, s.t_s, opt_.max_gap_s);
            if (!opt_.gap_warn) throw core::DataError(reader_->where(), what + "; use --on-gap warn to bridge it");
            report_.warn(fmt::format("{}: {}; bridged by integrating the sample over the gap", reader_->where(), what));
            s.dt_s = s.t_s - *last_t_;
        }
    }

    /// The still-window search (shared with kf-fuse): --align-s is the longest window.
    ins::StillFinder::Options finder_options() const {
        return ins::still_finder_options(opt_.align_s, opt_.align_min_s, opt_.align_accel_tol_mps2,
                                         deg2rad(opt_.align_gyro_tol_dps), pos_);
    }

    void finish_alignment() {
        const ins::StaticWindow& window = finder_->window();
        const double t_s = finder_->end_s();
        if (!pos_) {
            throw core::DataError(reader_->where(),
                                  "no initial position at the end of the alignment window: give --lat-deg --lon-deg --h-m "
                                  "or a gps record within the window");
        }
        ins::Alignment a;
        if (opt_.yaw_deg) {
            a.euler = ins::level(window.mean_f_ib_b(), *pos_, deg2rad(*opt_.yaw_deg));
        } else {
            const double err = ins::gyrocompass_error_radps(window, core::dph2radps(opt_.align_gyro_bias_dph));
            a = ins::gyrocompass(window.mean_w_ib_b(), window.mean_f_ib_b(), *pos_, err);
            if (rad2deg(a.yaw_std_rad) > opt_.max_yaw_std_deg) {
                throw core::DataError(reader_->where(), fmt::format(
                    "the gyros are not good enough for gyrocompassing (expected yaw error {:.3g} deg, "
                    "--max-yaw-std-deg {}): give --yaw-deg", rad2deg(a.yaw_std_rad), opt_.max_yaw_std_deg));
            }
            report_.warn(fmt::format("gyrocompassing over {:.1f} s: yaw {:.3f} deg, expected accuracy {:.3g} deg",
                                     window.duration_s(), rad2deg(a.euler.yaw_rad), rad2deg(a.yaw_std_rad)));
        }
        const ins::RestNoise rest = finder_->noise();
        report_.info(fmt::format("levelled on the still window {:.3f} to {:.3f} s ({:.1f} s, {}): roll {:.4f} deg, pitch "
                                 "{:.4f} deg; rest noise {:.3g} deg/s, {:.3g} m/s^2 per sample", finder_->start_s(), t_s,
                                 window.duration_s(), finder_->ended_by().empty() ? "--align-s reached" : finder_->ended_by(),
                                 rad2deg(a.euler.roll_rad), rad2deg(a.euler.pitch_rad),
                                 rad2deg(rest.w_std_radps.norm()), rest.f_std_mps2.norm()));
        aligned_ = true;
        // The solution starts at the end of the window, at rest; the samples read after it (the
        // block that moved) are integrated from there, their records written in time order.
        if (opt_.vel_ned_mps.empty()) v0_.setZero();
        start(t_s, a.euler);
        holding_ = false;
        flush_held(t_s);
        write_nav();
        const std::vector<ins::ImuSample> after = finder_->after();
        finder_.reset();
        for (const ins::ImuSample& x : after) {
            ins_.update(x);
            flush_held(x.t_s);
            maybe_nav();
        }
        flush_held();
    }

    math::Euler given_attitude() const {
        return {deg2rad(*opt_.roll_deg), deg2rad(*opt_.pitch_deg), deg2rad(*opt_.yaw_deg)};
    }

    void start(double t0_s, const math::Euler& e) {
        ins::NavState st;
        st.t_s = t0_s;
        st.llh = *pos_;
        st.v_eb_n = v0_;
        st.q_b_n = math::euler_to_quat(e);
        ins_.init(st);
        started_ = true;
        next_out_t_ = t0_s;
    }

    void maybe_nav() {
        const double t = ins_.state().t_s;
        if (opt_.rate_hz > 0) {
            if (t + 1e-9 < next_out_t_) return;
            const double step = 1.0 / opt_.rate_hz;
            while (next_out_t_ <= t + 1e-9) next_out_t_ += step;
        }
        write_nav();
    }

    void write_nav() {
        const ins::NavState& st = ins_.state();
        nav_.t_s = st.t_s;
        nav_.lat_rad = st.llh.lat_rad;
        nav_.lon_rad = st.llh.lon_rad;
        nav_.h_m = st.llh.h_m;
        nav_.vn_mps = st.v_eb_n.x();
        nav_.ve_mps = st.v_eb_n.y();
        nav_.vd_mps = st.v_eb_n.z();
        const math::Euler e = math::quat_to_euler(st.q_b_n);
        nav_.roll_rad = e.roll_rad;
        nav_.pitch_rad = e.pitch_rad;
        nav_.yaw_rad = e.yaw_rad;
        nav_.source = "ins";
        out_.writer->write(nav_);
    }

    InsRunOptions opt_;
    const cli::Common& common_;
    core::Reporter& report_;
    Output out_;
    io::RecordReader* reader_ = nullptr;
    ins::Strapdown ins_;
    ins::SensorMount mount_;
    std::unique_ptr<ins::StillFinder> finder_;
    std::optional<geo::Llh> pos_;
    Eigen::Vector3d v0_ = Eigen::Vector3d::Zero();
    bool attitude_given_ = false, aligned_ = false, started_ = false, holding_ = false;
    std::optional<double> last_t_;
    std::optional<rec::Nav> init_nav_;
    double next_out_t_ = 0;
    std::size_t samples_seen_ = 0;
    std::vector<Held> held_;
    rec::Nav nav_;
};

}  // namespace

int ins_run(InsRunOptions opt, const cli::Common& common, core::Reporter& report) {
    InsRun run(std::move(opt), common, report);
    return run.run();
}

}  // namespace ohby::app
