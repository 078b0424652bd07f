// kf-fuse: reads imu and gps records (ins-run output or raw), runs the INS/GPS error-state filter,
// writes nav records (source kf, or smoother) and passes every other record through.
#include "ohby/app/kf_fuse.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <fstream>
#include <memory>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "ohby/app/nav_eval.hpp"
#include "ohby/app/streams.hpp"
#include "ohby/core/error.hpp"
#include "ohby/core/units.hpp"
#include "ohby/ins/align.hpp"
#include "ohby/kf/filter.hpp"
#include "ohby/math/rotation.hpp"

namespace ohby::app {

using core::deg2rad;
using core::rad2deg;

namespace {

/// Applies the JSON config (keys carry units) over the preset.
void apply_config(const std::string& path, kf::Noise& n, KfFuseOptions& o) {
    std::ifstream f(path);
    if (!f) throw core::NoInputError(path, "cannot open the config file");
    nlohmann::json j;
    try {
        f >> j;
    } catch (const nlohmann::json::exception& e) {
        throw core::ConfigError(path, fmt::format("not valid JSON: {}", e.what()));
    }
    if (!j.is_object()) throw core::ConfigError(path, "expected a JSON object");
    for (const auto& item : j.items()) {
        // (not a structured binding: capturing one in a lambda is C++20, and clang refuses it)
        const std::string& k = item.key();
        const nlohmann::json& v = item.value();
        auto num = [&]() {
            if (!v.is_number()) throw core::ConfigError(path, fmt::format("key \"{}\": expected a number", k));
            const double x = v.get<double>();
            if (!(x >= 0.0)) throw core::ConfigError(path, fmt::format("key \"{}\": {} is negative", k, x));
            return x;
        };
        if (k == "gyro_arw_dpsh") n.gyro_arw_radpss = core::dpsh2radpss(num());
        else if (k == "accel_vrw_mpsh") n.accel_vrw_mpsss = core::mpssh2mpsss(num());
        else if (k == "gyro_bias_instability_dph") n.gyro_bias_std_radps = core::dph2radps(num());
        else if (k == "accel_bias_instability_mg") n.accel_bias_std_mps2 = core::mg2mps2(num());
        else if (k == "gyro_corr_time_s") n.gyro_bias_corr_s = num();
        else if (k == "accel_corr_time_s") n.accel_bias_corr_s = num();
        else if (k == "corr_time_s") n.gyro_bias_corr_s = n.accel_bias_corr_s = num();
        else if (k == "gyro_bias_dph") n.init_gyro_bias_std_radps = core::dph2radps(num());
        else if (k == "accel_bias_mg") n.init_accel_bias_std_mps2 = core::mg2mps2(num());
        else if (k == "gyro_scale_ppm") n.init_gyro_scale_std = num() * 1e-6;
        else if (k == "accel_scale_ppm") n.init_accel_scale_std = num() * 1e-6;
        else if (k == "gyro_misalign_mrad") n.gyro_misalign_std_rad = num() * 1e-3;
        else if (k == "gyro_scale_noise_ppm") n.gyro_scale_noise_std = num() * 1e-6;
        else if (k == "gyro_rate_noise_corr_time_s") {
            n.gyro_rate_noise_corr_s = num();
            if (!(n.gyro_rate_noise_corr_s > 0.0)) throw core::ConfigError(path, "key \"gyro_rate_noise_corr_time_s\": must be > 0");
        }
        else if (k == "init_pos_std_m") n.init_pos_std_m = num();
        else if (k == "init_vel_std_mps") n.init_vel_std_mps = num();
        else if (k == "init_level_std_deg") n.init_level_std_rad = deg2rad(num());
        else if (k == "init_yaw_std_deg") n.init_yaw_std_rad = deg2rad(num());
        else if (k == "gps_pos_std_m") o.gps_pos_std_m = num();
        else if (k == "gps_vel_std_mps") o.gps_vel_std_mps = num();
        else if (k == "lever_arm_m") {
            if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number()) {
                throw core::ConfigError(path, "key \"lever_arm_m\": expected [x, y, z] numbers");
            }
            if (o.lever_arm_m.empty()) o.lever_arm_m = {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
        } else {
            throw core::ConfigError(path, fmt::format("unknown key \"{}\"", k));
        }
    }
}

/// One input source of records with one record of look-ahead (for merging by time).
struct Source {
    Input in;
    rec::Record r;
    std::string line;
    bool have = false;
    bool done = false;
    bool imu_lines = true;  ///< keep the text of imu records (for passing them through)
    void fill() {
        if (have || done) return;
        if (in.reader->next(r)) {
            have = true;
            if (imu_lines || !std::holds_alternative<rec::Imu>(r)) line = std::string(in.reader->line());
        } else {
            done = true;
        }
    }
};

/// What a gps record reported, fused or not (the course for an unknown yaw).
struct Reported {
    std::optional<Eigen::Vector3d> v_n;  ///< antenna velocity [m/s, n]
    double vel_std_mps = 0.0;            ///< its std, 0 unknown [m/s]
};

/// An input record waiting for its turn (held while the gps delay window lasts).
struct Pending {
    rec::Record r;
    std::string line;
    io::Format format;
};

class KfFuse {
public:
    KfFuse(KfFuseOptions o, const cli::Common& c, core::Reporter& rep) : opt_(std::move(o)), common_(c), report_(rep) {
        noise_ = kf::noise_preset(opt_.preset);
        if (!opt_.config.empty()) apply_config(opt_.config, noise_, opt_);
        if (opt_.gyro_arw_dpsh) noise_.gyro_arw_radpss = core::dpsh2radpss(*opt_.gyro_arw_dpsh);
        if (opt_.accel_vrw_mpsh) noise_.accel_vrw_mpsss = core::mpssh2mpsss(*opt_.accel_vrw_mpsh);
        if (opt_.gyro_bias_instability_dph) noise_.gyro_bias_std_radps = core::dph2radps(*opt_.gyro_bias_instability_dph);
        if (opt_.accel_bias_instability_mg) noise_.accel_bias_std_mps2 = core::mg2mps2(*opt_.accel_bias_instability_mg);
        if (opt_.gyro_bias_dph) noise_.init_gyro_bias_std_radps = core::dph2radps(*opt_.gyro_bias_dph);
        if (opt_.accel_bias_mg) noise_.init_accel_bias_std_mps2 = core::mg2mps2(*opt_.accel_bias_mg);
        if (opt_.corr_time_s) noise_.gyro_bias_corr_s = noise_.accel_bias_corr_s = *opt_.corr_time_s;
        report_.info(fmt::format(
            "noise: preset {}{}, gyro ARW {:.6g} deg/sqrt(h), VRW {:.6g} m/s/sqrt(h), bias instability {:.6g} deg/h "
            "(tau {:.6g} s) and {:.6g} mg (tau {:.6g} s), turn-on bias std {:.6g} deg/h and {:.6g} mg, unmodelled gyro "
            "misalignment {:.6g} mrad and scale factor {:.6g} ppm (tau {:.6g} s)",
            opt_.preset, opt_.config.empty() ? "" : " with " + opt_.config, noise_.gyro_arw_radpss / core::dpsh2radpss(1.0),
            noise_.accel_vrw_mpsss / core::mpssh2mpsss(1.0), core::radps2dph(noise_.gyro_bias_std_radps),
            noise_.gyro_bias_corr_s, core::mps22mg(noise_.accel_bias_std_mps2), noise_.accel_bias_corr_s,
            core::radps2dph(noise_.init_gyro_bias_std_radps), core::mps22mg(noise_.init_accel_bias_std_mps2),
            noise_.gyro_misalign_std_rad * 1e3, noise_.gyro_scale_noise_std * 1e6, noise_.gyro_rate_noise_corr_s));
        kfo_.variant = opt_.states == 9 ? kf::Variant::nav9 : opt_.states == 21 ? kf::Variant::scale21 : kf::Variant::bias15;
        if (opt_.states != 9 && opt_.states != 15 && opt_.states != 21) {
            throw core::UsageError(fmt::format("--states {}: expected 9, 15 or 21", opt_.states));
        }
        kfo_.closed_loop = !opt_.open_loop;
        kfo_.propagate_every = opt_.propagate_every;
        kfo_.gate_prob = opt_.gate_prob;
        kfo_.smoother = opt_.smooth;
        if (!opt_.lever_arm_m.empty()) {
            if (opt_.lever_arm_m.size() != 3) throw core::UsageError("--lever-arm-m: expected 3 values (x y z)");
            kfo_.lever_arm_b = Eigen::Vector3d(opt_.lever_arm_m[0], opt_.lever_arm_m[1], opt_.lever_arm_m[2]);
        }
        filter_ = kf::make_filter(kfo_, noise_);  // checks the options before any input is read
        const int npos = opt_.lat_deg.has_value() + opt_.lon_deg.has_value() + opt_.h_m.has_value();
        if (npos != 0 && npos != 3) throw core::UsageError("give all of --lat-deg --lon-deg --h-m, or none");
        if (npos == 3) pos_ = geo::Llh{deg2rad(*opt_.lat_deg), deg2rad(*opt_.lon_deg), *opt_.h_m};
        attitude_given_ = opt_.roll_deg && opt_.pitch_deg && opt_.yaw_deg;
        if (!attitude_given_ && (opt_.roll_deg || opt_.pitch_deg)) {
            throw core::UsageError("give --roll-deg, --pitch-deg and --yaw-deg together, or only --yaw-deg with alignment");
        }
        if (!(opt_.rate_hz > 0)) throw core::UsageError("--rate-hz must be > 0");
        if (opt_.gps_delay_s < 0 || opt_.gps_delay_s > 2.0) throw core::UsageError("--gps-delay-s must be in [0, 2] s");
        if (!(opt_.zupt_gps_age_s > 0)) throw core::UsageError("--zupt-gps-age-s must be > 0");
        if (opt_.restart_at_yaw && opt_.smooth) throw core::UsageError("--restart-at-yaw cannot be combined with --smooth");
        for (const std::string& w : opt_.gps_outages) outages_.push_back(parse_interval(w, "--gps-outage"));
    }

    /// file:line of the record last read, as io::RecordReader::where() names it.
    std::string where() const {
        if (!where_lines_) return {};
        return where_line_ ? fmt::format("{}:{}", where_lines_->name(), where_line_) : where_lines_->name();
    }

    int run() {
        sources_.push_back(Source{open_input(common_.input, common_, report_), {}, {}, false, false, !opt_.drop_imu});
        if (!opt_.gps_file.empty()) {
            sources_.push_back(Source{open_input(opt_.gps_file, common_, report_), {}, {}, false, false, !opt_.drop_imu});
        }
        out_ = open_output(common_, "kf-fuse", "nav");
        if (!opt_.innovations.empty()) {
            cli::Common ic = common_;
            ic.output = opt_.innovations;
            ic.out_format = "jsonl";
            innov_ = open_output(ic, "kf-fuse", "innovation");
        }
        bool header_done = false;
        for (;;) {
            Source* s = next_source();
            if (!s) break;
            if (!header_done && s == &sources_[0]) {
                header_done = true;
                if (s->in.reader->has_header()) out_.writer->header().time = s->in.reader->header().time;
            }
            // Only the position: formatting where() for every record cost 7 % of the run time.
            where_lines_ = s->in.lines.get();
            where_line_ = s->in.lines->line_no();
            if (!outages_written_) write_outages();
            on_record(std::move(s->r), std::move(s->line), s->in.reader->format());
            s->have = false;
        }
        drain(true);
        if (!started_) {
            if (aligning_) {
                throw core::DataError(where(), fmt::format("input ended after {:.3f} s of the {:.3f} s alignment window; "
                                                          "give a shorter --align-s or the initial attitude",
                                                          window_.duration_s(), opt_.align_s));
            }
            if (imu_seen_ == 0) throw core::DataError(where(), "no imu records in the input");
            throw core::DataError(where(), "no initial position: no gps or nav record; give --lat-deg --lon-deg --h-m");
        }
        if (opt_.smooth) {
            report_.info(fmt::format("smoothing {} epochs ({:.1f} MiB)", filter_->smoother_epochs(),
                                     filter_->smoother_epochs() * filter_->smoother_bytes_per_epoch() / 1048576.0));
            // The other records were held back: merge them with the smoothed nav records by time.
            std::size_t i = 0;
            filter_->smooth([&](const kf::Solution& s) {
                while (i < held_.size() && rec::time_of(held_[i].r).value_or(-1e300) <= s.nav.t_s) write_held(held_[i++]);
                write_nav(s, "smoother");
            });
            while (i < held_.size()) write_held(held_[i++]);
            held_.clear();
        }
        out_.writer->finish();
        out_.out->close();
        if (innov_.writer) {
            innov_.writer->finish();
            innov_.out->close();
        }
        kf::Counts c = filter_->counts();  // plus those before a --restart-at-yaw
        c.samples += counts_before_.samples;
        c.propagations += counts_before_.propagations;
        c.accepted += counts_before_.accepted;
        c.rejected += counts_before_.rejected;
        c.forced += counts_before_.forced;
        c.zupts += counts_before_.zupts;
        c.zarus += counts_before_.zarus;
        c.nhcs += counts_before_.nhcs;
        if (c.rejected > 0 || c.forced > 0) {
            report_.warn(fmt::format("{} gps update(s) rejected by the chi-square gate, {} accepted after {} rejections in a row",
                                     c.rejected, c.forced, kfo_.max_consecutive_rejects));
        }
        report_.info(fmt::format("{} imu samples, {} covariance propagations, {} gps updates accepted, {} rejected, "
                                 "{} zupt, {} nhc", c.samples, c.propagations, c.accepted, c.rejected, c.zupts, c.nhcs));
        if (!outages_.empty()) report_.info(fmt::format("{} gps record(s) left out in the --gps-outage windows", outage_dropped_));
        std::size_t skipped = 0;
        for (auto& s : sources_) skipped += s.in.reader->skipped();
        if (skipped > 0) report_.warn(fmt::format("{} record(s) skipped", skipped));
        return finish_status(skipped);
    }

private:
    /// The source whose next record is earliest (the main input wins ties and untimed records).
    Source* next_source() {
        Source* best = nullptr;
        double best_t = 0;
        for (auto& s : sources_) {
            s.fill();
            if (!s.have) continue;
            const std::optional<double> t = rec::time_of(s.r);
            if (!best) {
                best = &s;
                best_t = t.value_or(-1e300);
                if (!t) return best;
                continue;
            }
            if (t && *t < best_t) {
                best = &s;
                best_t = *t;
            }
        }
        return best;
    }

    /// One outage record per --gps-outage window, untimed, ahead of the records (nav-eval reads them).
    void write_outages() {
        outages_written_ = true;
        for (auto [a, b] : outages_) {
            rec::Outage o;
            o.start_s = a;
            o.end_s = b;
            out_.writer->write(rec::Record(o));
        }
    }

    bool in_outage(double t_s) const {
        for (auto [a, b] : outages_) {
            if (t_s >= a && t_s <= b) return true;
        }
        return false;
    }

    void on_record(rec::Record r, std::string line, io::Format fmt) {
        if (const auto t = rec::time_of(r)) latest_t_ = std::max(latest_t_, *t);
        if (auto* g = std::get_if<rec::Gps>(&r)) {
            if (in_outage(g->t_s)) {  // a simulated outage: the fix is neither used nor passed on
                ++outage_dropped_;
                return;
            }
            on_gps(*g);
        }
        if (auto* n = std::get_if<rec::Nav>(&r)) {
            if (n->source == "ins") {  // ins-run's solution: its first record is our initial state
                if (!started_ && !init_nav_) init_nav_ = *n;
                return;  // replaced by the filter's nav records
            }
        }
        if (std::holds_alternative<rec::Imu>(r)) ++imu_seen_;
        pending_.push_back({std::move(r), std::move(line), fmt});
        drain(false);
    }

    void on_gps(const rec::Gps& g) {
        if (!pos_) pos_ = geo::Llh{g.lat_rad, g.lon_rad, g.h_m};
        kf::GpsFix f;
        f.t_s = g.t_s - opt_.gps_delay_s;
        f.llh = {g.lat_rad, g.lon_rad, g.h_m};
        if (g.pos_n_std_m && g.pos_e_std_m && g.pos_d_std_m) {
            f.pos_std_n = Eigen::Vector3d(*g.pos_n_std_m, *g.pos_e_std_m, *g.pos_d_std_m);
        } else if (opt_.gps_pos_std_m > 0) {
            f.pos_std_n.setConstant(opt_.gps_pos_std_m);
        } else {
            throw core::DataError(where(), fmt::format("gps record at t = {} s has no pos_n/e/d_std_m; give --gps-pos-std-m", g.t_s));
        }
        for (int i = 0; i < 3; ++i) {
            if (!(f.pos_std_n[i] > 0.0)) {
                throw core::DataError(where(), fmt::format("gps record at t = {} s: position std {} m is not > 0", g.t_s, f.pos_std_n[i]));
            }
        }
        // The ZUPT speed test uses the reported speed whether or not the velocity is fused.
        last_gps_t_ = f.t_s;
        if (g.vn_mps && g.ve_mps) last_gps_speed_ = std::hypot(*g.vn_mps, *g.ve_mps);
        if (!opt_.no_gps_vel && g.vn_mps && g.ve_mps && g.vd_mps) {
            double sd = g.vel_std_mps.value_or(opt_.gps_vel_std_mps);
            if (g.vel_std_mps && !(*g.vel_std_mps > 0.0)) {
                throw core::DataError(where(), fmt::format("gps record at t = {} s: velocity std {} m/s is not > 0", g.t_s, *g.vel_std_mps));
            }
            if (sd > 0) {
                f.v_ea_n = Eigen::Vector3d(*g.vn_mps, *g.ve_mps, *g.vd_mps);
                f.vel_std_mps = sd;
            }
        }
        fixes_.push_back(f);
        // The reported velocity gives the course (unknown yaw) even when it is not fused.
        Reported rep;
        if (g.vn_mps && g.ve_mps) {
            rep.v_n = Eigen::Vector3d(*g.vn_mps, *g.ve_mps, g.vd_mps.value_or(0.0));
            rep.vel_std_mps = g.vel_std_mps.value_or(opt_.gps_vel_std_mps);
        }
        reported_.push_back(rep);
    }

    /// Processes held records whose turn has come (imu samples wait gps_delay_s for late fixes).
    void drain(bool all) {
        while (!pending_.empty()) {
            Pending& p = pending_.front();
            if (auto* imu = std::get_if<rec::Imu>(&p.r)) {
                if (!all && imu->t_s > latest_t_ - opt_.gps_delay_s + 1e-12 && opt_.gps_delay_s > 0) return;
                on_imu(*imu);
                if (!opt_.drop_imu) emit(p);
            } else {
                emit(p);
            }
            pending_.pop_front();
        }
    }

    void write_held(const Pending& p) { out_.writer->pass_line(p.line, p.format, p.r); }

    void emit(const Pending& p) {
        if (holding_ || opt_.smooth) {
            held_.push_back(p);
            return;
        }
        out_.writer->pass_line(p.line, p.format, p.r);
    }

    void flush_held() {
        holding_ = false;
        if (opt_.smooth) return;  // kept until the smoother has run
        for (const Pending& p : held_) out_.writer->pass_line(p.line, p.format, p.r);
        held_.clear();
    }

    void on_imu(const rec::Imu& imu) {
        ins::ImuSample s;
        s.t_s = imu.t_s;
        s.dt_s = imu.dt_s;
        s.w_ib_b = Eigen::Vector3d(imu.wx_radps, imu.wy_radps, imu.wz_radps);
        s.f_ib_b = Eigen::Vector3d(imu.fx_mps2, imu.fy_mps2, imu.fz_mps2);
        if (!(s.dt_s > 0)) throw core::DataError(where(), fmt::format("imu record at t = {} s: dt_s {} is not > 0", s.t_s, s.dt_s));
        if (last_t_) {
            const double gap = (s.t_s - s.dt_s) - *last_t_;
            // A duplicated or overlapping sample would integrate the same motion twice (as in ins-run).
            if (-gap > 0.5 * s.dt_s) {
                throw core::DataError(where(), fmt::format(
                    "field \"t_s\": imu sample {} s (dt {} s) starts {:.6g} s before the previous one ended at {} s "
                    "(a duplicated or overlapping record)", s.t_s, s.dt_s, -gap, *last_t_));
            }
            if (gap > opt_.max_gap_s) {
                throw core::DataError(where(), fmt::format("gap of {:.6g} s in the imu samples before t = {} s (--max-gap-s {})",
                                                          gap, s.t_s, opt_.max_gap_s));
            }
        }
        last_t_ = s.t_s;
        if (!started_) {
            try_start(s);
            return;
        }
        step(s);
    }

    void try_start(const ins::ImuSample& s) {
        if (init_nav_ && init_nav_->t_s <= s.t_s - s.dt_s + 1e-9) {
            ins::NavState st;
            st.t_s = init_nav_->t_s;
            st.llh = {init_nav_->lat_rad, init_nav_->lon_rad, init_nav_->h_m};
            st.v_eb_n = Eigen::Vector3d(init_nav_->vn_mps, init_nav_->ve_mps, init_nav_->vd_mps);
            st.q_b_n = math::euler_to_quat({init_nav_->roll_rad, init_nav_->pitch_rad, init_nav_->yaw_rad});
            ins::ImuErrors e;
            if (init_nav_->bg_x_radps && init_nav_->bg_y_radps && init_nav_->bg_z_radps) {
                e.bg_b = Eigen::Vector3d(*init_nav_->bg_x_radps, *init_nav_->bg_y_radps, *init_nav_->bg_z_radps);
            }
            if (init_nav_->ba_x_mps2 && init_nav_->ba_y_mps2 && init_nav_->ba_z_mps2) {
                e.ba_b = Eigen::Vector3d(*init_nav_->ba_x_mps2, *init_nav_->ba_y_mps2, *init_nav_->ba_z_mps2);
            }
            report_.info(fmt::format("initial state from the ins nav record at t = {} s", st.t_s));
            start(st, e, true);
            step(s);
            return;
        }
        if (attitude_given_) {
            if (!pos_) return;
            ins::NavState st;
            st.t_s = s.t_s - s.dt_s;
            st.llh = *pos_;
            st.q_b_n = math::euler_to_quat({deg2rad(*opt_.roll_deg), deg2rad(*opt_.pitch_deg), deg2rad(*opt_.yaw_deg)});
            start(st, {}, true);
            step(s);
            return;
        }
        if (!(opt_.align_s > 0)) {
            throw core::UsageError("no initial attitude: give --roll-deg --pitch-deg --yaw-deg, or --align-s > 0");
        }
        // Static alignment over the leading window, as ins-run (ins::StaticWindow, ins::level, ins::gyrocompass).
        aligning_ = true;
        holding_ = true;
        window_.add(s.w_ib_b, s.f_ib_b, s.dt_s);
        const double tol_w = deg2rad(opt_.align_gyro_tol_dps);
        if (window_.max_f_deviation_mps2() > opt_.align_accel_tol_mps2 || window_.max_w_radps() > tol_w) {
            throw core::DataError(where(), fmt::format(
                "motion during the alignment window ({:.3f} s in: f moves {:.3g} m/s^2 from its mean, tolerance {}; "
                "|w| up to {:.3g} deg/s, tolerance {}); start at a stationary interval or give --roll-deg --pitch-deg --yaw-deg",
                window_.duration_s(), window_.max_f_deviation_mps2(), opt_.align_accel_tol_mps2,
                rad2deg(window_.max_w_radps()), opt_.align_gyro_tol_dps));
        }
        if (window_.duration_s() + 1e-9 < opt_.align_s) return;
        if (!pos_) {
            throw core::DataError(where(), "no initial position at the end of the alignment window: give --lat-deg --lon-deg "
                                          "--h-m or a gps record within the window");
        }
        math::Euler e = ins::level(window_.mean_f_ib_b(), *pos_, opt_.yaw_deg ? deg2rad(*opt_.yaw_deg) : 0.0);
        bool yaw_known = true;
        double yaw_std = noise_.init_yaw_std_rad;
        if (opt_.yaw_deg) {
            e.yaw_rad = deg2rad(*opt_.yaw_deg);
        } else {
            const double n = static_cast<double>(window_.samples());
            const double err = std::max({std::abs(window_.mean_w_ib_b().norm() - geo::wgs84::omega_ie_radps),
                                         (window_.w_std_radps() / std::sqrt(n)).norm(), noise_.gyro_bias_std_radps});
            const ins::Alignment a = ins::gyrocompass(window_.mean_w_ib_b(), window_.mean_f_ib_b(), *pos_, err);
            if (rad2deg(a.yaw_std_rad) <= opt_.max_yaw_std_deg) {
                e = a.euler;
                yaw_std = std::max(yaw_std, a.yaw_std_rad);
                report_.info(fmt::format("gyrocompassing: yaw {:.3f} deg, expected accuracy {:.3g} deg",
                                         rad2deg(e.yaw_rad), rad2deg(a.yaw_std_rad)));
            } else {
                yaw_known = false;
                e.yaw_rad = 0.0;
                report_.info(fmt::format("yaw unknown (gyrocompassing would be good to {:.3g} deg only): taken from the gps "
                                         "course above {} m/s", rad2deg(a.yaw_std_rad), opt_.yaw_speed_mps));
            }
        }
        report_.info(fmt::format("levelled over {:.1f} s: roll {:.4f} deg, pitch {:.4f} deg", window_.duration_s(),
                                 rad2deg(e.roll_rad), rad2deg(e.pitch_rad)));
        ins::NavState st;
        st.t_s = s.t_s;
        st.llh = *pos_;
        st.q_b_n = math::euler_to_quat(e);
        aligning_ = false;
        if (!yaw_known) noise_.init_yaw_std_rad = core::deg2rad(60.0);
        else noise_.init_yaw_std_rad = yaw_std;
        ins::ImuErrors e0;
        if (opt_.align_gyro_bias && opt_.states >= 15) {
            // Still IMU: w_ib_b = C_n_b w_ie_n + b_g (Groves (2013) section 5.6.1, the bias kept), so
            // b_g = mean rate - C_n_b w_ie_n. With the yaw unknown the horizontal Earth rate
            // (omega_ie cos lat) has an unknown direction: it bounds the error, as does the mean's noise.
            const Eigen::Matrix3d C_b_n = math::quat_to_dcm(st.q_b_n);
            e0.bg_b = window_.mean_w_ib_b() - C_b_n.transpose() * geo::w_ie_n(st.llh.lat_rad);
            const double n = static_cast<double>(window_.samples());
            const double horiz = yaw_known ? 0.0 : geo::wgs84::omega_ie_radps * std::cos(st.llh.lat_rad);
            const double sd = std::max({horiz, (window_.w_std_radps() / std::sqrt(n)).maxCoeff(), noise_.gyro_bias_std_radps});
            noise_.init_gyro_bias_std_radps = sd;
            report_.info(fmt::format("gyro bias from the alignment window: {:.1f} {:.1f} {:.1f} deg/h, std {:.3g} deg/h",
                                     core::radps2dph(e0.bg_b.x()), core::radps2dph(e0.bg_b.y()),
                                     core::radps2dph(e0.bg_b.z()), core::radps2dph(sd)));
        }
        filter_ = kf::make_filter(kfo_, noise_);
        flush_held();  // the window's records come before the first nav record
        start(st, e0, yaw_known);
    }

    void start(const ins::NavState& st, const ins::ImuErrors& e, bool yaw_known) {
        filter_->init(st, e);
        started_ = true;
        aligning_ = false;
        if (holding_) flush_held();  // an alignment window begun before the stream's ins nav record
        yaw_known_ = yaw_known;
        next_out_t_ = st.t_s;
        // Fixes before the start only gave the position.
        while (!fixes_.empty() && fixes_.front().t_s < st.t_s - 1e-9) {
            fixes_.pop_front();
            reported_.pop_front();
        }
        output();
    }

    /// Integrates one sample, applying the fixes that fall inside it at their own epoch.
    void step(ins::ImuSample s) {
        for (;;) {
            if (fixes_.empty() || fixes_.front().t_s > s.t_s + 1e-9) break;
            const kf::GpsFix f = fixes_.front();
            const Reported rep = reported_.front();
            fixes_.pop_front();
            reported_.pop_front();
            const double t0 = s.t_s - s.dt_s;
            if (f.t_s > t0 + 1e-9 && f.t_s < s.t_s - 1e-9) {
                auto [a, b] = kf::split_sample(s, f.t_s);
                predict(a);
                s = b;
            }
            apply_fix(f, rep);
        }
        predict(s);
    }

    void predict(const ins::ImuSample& s) {
        filter_->predict(s);
        if (opt_.zupt || opt_.nhc) aids(s);
        if (filter_->ins().state().t_s + 1e-9 >= next_out_t_) output();
    }

    void aids(const ins::ImuSample& s) {
        ++aid_count_;
        const bool still = still_.add(filter_->ins().w_ib_b(), filter_->ins().f_ib_b(), s.dt_s,
                                      geo::normal_gravity_mps2(filter_->ins().state().llh.lat_rad, filter_->ins().state().llh.h_m));
        block_w_dt_ += filter_->ins().w_ib_b() * s.dt_s;
        block_s_ += s.dt_s;
        if (aid_count_ % 20 != 0) return;
        // Zero-rate update from the mean rate of this block of samples only (blocks have
        // independent noise, std ARW / sqrt(block length); the still stretch's running mean would
        // reuse the same samples in every update).
        const Eigen::Vector3d block_w = block_w_dt_ / block_s_;
        const double block_s = block_s_;
        block_w_dt_.setZero();
        block_s_ = 0.0;
        // The speed test guards against a smooth motion that looks still to the IMU (a steady
        // cruise). It uses the last gps speed while the fix is younger than --zupt-gps-age-s; in
        // an outage, the filter's own horizontal speed (which follows a stop the accelerometers
        // sense; a stale walking speed would disable ZUPT for the whole outage).
        const bool gps_recent = filter_->ins().state().t_s - last_gps_t_ < opt_.zupt_gps_age_s;
        const double speed = gps_recent ? last_gps_speed_ : filter_->ins().state().v_eb_n.head<2>().norm();
        const bool slow = speed < opt_.zupt_speed_mps;
        if (opt_.zupt && still && slow) {
            log(filter_->update_zupt(0.02));
            // Floored (0.02 deg/h, below a navigation-grade ARW over a block): an error-free preset
            // (ARW 0) would otherwise give the update a zero noise.
            constexpr double zaru_std_floor_radps = 1e-7;
            log(filter_->update_zaru(block_w, std::max(noise_.gyro_arw_radpss / std::sqrt(block_s), zaru_std_floor_radps)));
        } else if (opt_.nhc) {
            const kf::UpdateInfo i = filter_->update_nhc(0.1);
            log(i);
            check_ground_vehicle(i);
        }
    }

    /// --nhc is for ground vehicles: warns once when the motion clearly is not (docs/kf-fuse.md,
    /// AIDS): a roll or pitch above 30 deg, or the constraint's NIS averaging above 25 (2 expected)
    /// over 10 updates in a row.
    void check_ground_vehicle(const kf::UpdateInfo& i) {
        if (nhc_warned_) return;
        const math::Euler e = math::quat_to_euler(filter_->ins().state().q_b_n);
        const double limit = deg2rad(30.0);
        std::string why;
        if (std::abs(e.roll_rad) > limit || std::abs(e.pitch_rad) > limit) {
            why = fmt::format("roll {:.1f} deg, pitch {:.1f} deg", rad2deg(e.roll_rad), rad2deg(e.pitch_rad));
        }
        nhc_nis_sum_ += i.nis;
        if (++nhc_n_ == 10) {
            const double mean = nhc_nis_sum_ / nhc_n_;
            if (mean > 25.0 && why.empty()) {
                why = fmt::format("the sideways and vertical body velocity violate the constraint (mean NIS {:.3g} "
                                  "over 10 updates, 2 expected)", mean);
            }
            nhc_nis_sum_ = 0.0;
            nhc_n_ = 0;
        }
        if (why.empty()) return;
        nhc_warned_ = true;
        report_.warn(fmt::format("--nhc: at t = {} s {}: the motion does not look like a ground vehicle's, for which "
                                 "the non-holonomic constraint is meant", i.t_s, why));
    }

    void apply_fix(const kf::GpsFix& f, const Reported& rep) {
        if (!yaw_known_) {
            const double speed = rep.v_n ? rep.v_n->head<2>().norm() : 0.0;
            if (rep.v_n && speed >= opt_.yaw_speed_mps) {
                const double course = std::atan2(rep.v_n->y(), rep.v_n->x());
                const double sd = std::max(rep.vel_std_mps / speed, deg2rad(opt_.yaw_course_std_deg));
                yaw_known_ = true;
                report_.info(fmt::format("yaw {:.2f} deg from the gps course at t = {} s", rad2deg(course), f.t_s));
                if (opt_.restart_at_yaw) {
                    restart(f, rep, course, sd);
                    return;
                }
                filter_->reset_yaw(course, sd);
            } else if (opt_.restart_at_yaw && (!rep.v_n || speed >= opt_.zupt_speed_mps)) {
                return;  // moving with the yaw unknown: a fix would pull the other states through a wrong yaw
            }
        }
        for (const kf::UpdateInfo& i : filter_->update_gps(f)) log(i);
    }

    /// --restart-at-yaw: starts the filter again at the fix: its position and reported velocity
    /// moved from the antenna to the IMU (by l_n = C_b_n l_ba_b, and the velocity by w x l as in
    /// Groves (2013) eq. 14.122 without the Earth-rate term), the current roll and pitch (the gyros integrate them whatever
    /// the yaw), the course as yaw, the sensor-error estimates, and the initial covariance.
    void restart(const kf::GpsFix& f, const Reported& rep, double course_rad, double yaw_std_rad) {
        const kf::Solution s = filter_->solution();
        ins::NavState st = s.nav;
        math::Euler e = math::quat_to_euler(st.q_b_n);
        e.yaw_rad = course_rad;
        st.q_b_n = math::euler_to_quat(e);
        const Eigen::Matrix3d C_b_n = math::quat_to_dcm(st.q_b_n);
        const Eigen::Vector3d l_n = C_b_n * kfo_.lever_arm_b;
        const double lat = f.llh.lat_rad;
        st.llh.lat_rad = lat - l_n.x() / (geo::meridian_radius_m(lat) + f.llh.h_m);
        st.llh.lon_rad = f.llh.lon_rad - l_n.y() / ((geo::transverse_radius_m(lat) + f.llh.h_m) * std::cos(lat));
        st.llh.h_m = f.llh.h_m + l_n.z();
        st.v_eb_n = *rep.v_n - C_b_n * filter_->ins().w_ib_b().cross(kfo_.lever_arm_b);
        noise_.init_yaw_std_rad = yaw_std_rad;
        noise_.init_pos_std_m = std::max(noise_.init_pos_std_m, f.pos_std_n.maxCoeff());
        noise_.init_vel_std_mps = std::max(noise_.init_vel_std_mps, rep.vel_std_mps);
        const kf::Counts before = filter_->counts();
        filter_ = kf::make_filter(kfo_, noise_);
        filter_->init(st, s.imu);
        counts_before_ = before;
        report_.info(fmt::format("filter restarted at t = {} s with the course yaw", st.t_s));
    }

    void log(const kf::UpdateInfo& i) {
        if (!innov_.writer || i.dim == 0) return;
        static const char* ned[] = {"n", "e", "d"};
        static const char* xyz[] = {"x", "y", "z"};
        static const char* yz[] = {"y", "z"};
        const char** axes = ned;
        const char* unit = "mps";
        switch (i.kind) {
            case kf::Measurement::gps_pos: unit = "m"; break;
            case kf::Measurement::zaru: axes = xyz; unit = "radps"; break;
            case kf::Measurement::nhc: axes = yz; break;
            default: break;
        }
        rec::Other o;
        o.type = "innovation";
        o.fields.emplace_back("t_s", fmt::format("{}", i.t_s));
        o.fields.emplace_back("kind", fmt::format("\"{}\"", kf::measurement_name(i.kind)));
        for (int k = 0; k < i.dim; ++k) o.fields.emplace_back(fmt::format("{}_{}", axes[k], unit), fmt::format("{}", i.innovation[k]));
        for (int k = 0; k < i.dim; ++k) {
            o.fields.emplace_back(fmt::format("{}_std_{}", axes[k], unit), fmt::format("{}", i.innovation_std[k]));
        }
        o.fields.emplace_back("nis", fmt::format("{}", i.nis));
        if (i.gate > 0) o.fields.emplace_back("gate", fmt::format("{}", i.gate));
        o.fields.emplace_back("accepted", i.accepted ? "true" : "false");
        if (i.forced) o.fields.emplace_back("forced", "true");
        innov_.writer->write(rec::Record(o));
    }

    void output() {
        const double step = 1.0 / opt_.rate_hz;
        while (next_out_t_ <= filter_->ins().state().t_s + 1e-9) next_out_t_ += step;
        filter_->mark_epoch(true);
        if (!opt_.smooth) write_nav(filter_->solution(), "kf");
    }

    void write_nav(const kf::Solution& s, const char* source) {
        rec::Nav n;
        n.t_s = s.nav.t_s;
        n.lat_rad = s.nav.llh.lat_rad;
        n.lon_rad = s.nav.llh.lon_rad;
        n.h_m = s.nav.llh.h_m;
        n.vn_mps = s.nav.v_eb_n.x();
        n.ve_mps = s.nav.v_eb_n.y();
        n.vd_mps = s.nav.v_eb_n.z();
        const math::Euler e = math::quat_to_euler(s.nav.q_b_n);
        n.roll_rad = e.roll_rad;
        n.pitch_rad = e.pitch_rad;
        n.yaw_rad = e.yaw_rad;
        n.pos_n_std_m = s.pos_std_n.x();
        n.pos_e_std_m = s.pos_std_n.y();
        n.pos_d_std_m = s.pos_std_n.z();
        n.vel_n_std_mps = s.vel_std_n.x();
        n.vel_e_std_mps = s.vel_std_n.y();
        n.vel_d_std_mps = s.vel_std_n.z();
        n.roll_std_rad = s.euler_std.x();
        n.pitch_std_rad = s.euler_std.y();
        n.yaw_std_rad = s.euler_std.z();
        if (s.states >= 15) {
            n.bg_x_radps = s.imu.bg_b.x();
            n.bg_y_radps = s.imu.bg_b.y();
            n.bg_z_radps = s.imu.bg_b.z();
            n.ba_x_mps2 = s.imu.ba_b.x();
            n.ba_y_mps2 = s.imu.ba_b.y();
            n.ba_z_mps2 = s.imu.ba_b.z();
        }
        if (s.states >= 21) {
            n.sg_x = s.imu.sg_b.x();
            n.sg_y = s.imu.sg_b.y();
            n.sg_z = s.imu.sg_b.z();
            n.sa_x = s.imu.sa_b.x();
            n.sa_y = s.imu.sa_b.y();
            n.sa_z = s.imu.sa_b.z();
        }
        n.source = source;
        out_.writer->write(n);
    }

    KfFuseOptions opt_;
    const cli::Common& common_;
    core::Reporter& report_;
    kf::Noise noise_;
    kf::Options kfo_;
    std::unique_ptr<kf::Filter> filter_;
    std::vector<Source> sources_;
    Output out_, innov_;
    const io::LineReader* where_lines_ = nullptr;  ///< source of the record last read (messages)
    std::size_t where_line_ = 0;                   ///< ... and its line
    std::deque<Pending> pending_;
    std::vector<Pending> held_;
    std::deque<kf::GpsFix> fixes_;
    std::deque<Reported> reported_;  ///< parallel to fixes_
    std::optional<rec::Nav> init_nav_;
    std::optional<geo::Llh> pos_;
    std::optional<double> last_t_;
    ins::StaticWindow window_;
    kf::StillDetector still_;
    double latest_t_ = -1e300, next_out_t_ = 0.0, last_gps_speed_ = 0.0, last_gps_t_ = -1e300;
    std::vector<std::pair<double, double>> outages_;
    std::size_t outage_dropped_ = 0;
    kf::Counts counts_before_;
    bool outages_written_ = false;
    std::uint64_t aid_count_ = 0;
    Eigen::Vector3d block_w_dt_ = Eigen::Vector3d::Zero();
    double block_s_ = 0.0;
    std::size_t imu_seen_ = 0;
    bool nhc_warned_ = false;
    double nhc_nis_sum_ = 0.0;
    int nhc_n_ = 0;
    bool attitude_given_ = false, started_ = false, aligning_ = false, holding_ = false, yaw_known_ = true;
};

}  // namespace

std::string kf_fuse_presets_help() {
    std::string s = fmt::format(
        "Noise presets (--preset; the grades are nav-sim's --imu-grade of the same name; then --config, then\n"
        "the noise options override single values). GM: Gauss-Markov bias std with its correlation time;\n"
        "turn-on: initial bias std; SF: scale-factor std (21 states); level, yaw: initial attitude std.\n"
        "  {:<10} {:>7} {:>8} {:>8} {:>6} {:>7} {:>6} {:>8} {:>7} {:>7} {:>6} {:>6}\n"
        "  {:<10} {:>7} {:>8} {:>8} {:>6} {:>7} {:>6} {:>8} {:>7} {:>7} {:>6} {:>6}\n",
        "preset", "ARW", "VRW", "gyro GM", "tau", "acc GM", "tau", "turn-on", "turn-on", "SF", "level", "yaw",
        "", "deg/rth", "m/s/rth", "deg/h", "s", "mg", "s", "deg/h", "mg", "ppm", "deg", "deg");
    for (const std::string& name : kf::noise_presets()) {
        const kf::Noise n = kf::noise_preset(name);
        s += fmt::format("  {:<10} {:>7.4g} {:>8.4g} {:>8.4g} {:>6.4g} {:>7.3g} {:>6.4g} {:>8.4g} {:>7.3g} {:>7.4g} {:>6.3g} {:>6.3g}\n",
                         name, n.gyro_arw_radpss / core::dpsh2radpss(1.0), n.accel_vrw_mpsss / core::mpssh2mpsss(1.0),
                         core::radps2dph(n.gyro_bias_std_radps), n.gyro_bias_corr_s, core::mps22mg(n.accel_bias_std_mps2),
                         n.accel_bias_corr_s,
                         core::radps2dph(n.init_gyro_bias_std_radps), core::mps22mg(n.init_accel_bias_std_mps2),
                         n.init_gyro_scale_std * 1e6, rad2deg(n.init_level_std_rad), rad2deg(n.init_yaw_std_rad));
    }
    return s;
}

int kf_fuse(KfFuseOptions opt, const cli::Common& common, core::Reporter& report) {
    KfFuse run(std::move(opt), common, report);
    return run.run();
}

}  // namespace ohby::app
