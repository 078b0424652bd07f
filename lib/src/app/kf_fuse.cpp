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
#include "ohby/geo/atmosphere.hpp"
#include "ohby/ins/align.hpp"
#include "ohby/kf/engine.hpp"
#include "ohby/kf/sensor_aids.hpp"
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
        else if (k == "accel_misalign_mrad") n.accel_misalign_std_rad = num() * 1e-3;
        else if (k == "accel_scale_noise_ppm") n.accel_scale_noise_std = num() * 1e-6;
        else if (k == "accel_force_noise_corr_time_s") {
            n.accel_force_noise_corr_s = num();
            if (!(n.accel_force_noise_corr_s > 0.0)) throw core::ConfigError(path, "key \"accel_force_noise_corr_time_s\": must be > 0");
        }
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

/// An input record waiting for its turn (held while the gps delay window lasts).
struct Pending {
    rec::Record r;
    std::string line;
    io::Format format;
    bool gnss_deferred = false;  ///< a gps record read while the aids were undecided: fed to the engine here
    const io::LineReader* lines = nullptr;  ///< ... and where it was read, for its messages
    std::size_t line_no = 0;
};

/// The engine's options from the tool's.
kf::EngineOptions engine_options(KfFuseOptions& opt, core::Reporter& report) {
    kf::EngineOptions eo;
    kf::Noise& noise = eo.noise;
    noise = kf::noise_preset(opt.preset);
    if (!opt.config.empty()) apply_config(opt.config, noise, opt);
    if (opt.gyro_arw_dpsh) noise.gyro_arw_radpss = core::dpsh2radpss(*opt.gyro_arw_dpsh);
    if (opt.accel_vrw_mpsh) noise.accel_vrw_mpsss = core::mpssh2mpsss(*opt.accel_vrw_mpsh);
    if (opt.gyro_bias_instability_dph) noise.gyro_bias_std_radps = core::dph2radps(*opt.gyro_bias_instability_dph);
    if (opt.accel_bias_instability_mg) noise.accel_bias_std_mps2 = core::mg2mps2(*opt.accel_bias_instability_mg);
    if (opt.gyro_bias_dph) noise.init_gyro_bias_std_radps = core::dph2radps(*opt.gyro_bias_dph);
    if (opt.accel_bias_mg) noise.init_accel_bias_std_mps2 = core::mg2mps2(*opt.accel_bias_mg);
    if (opt.corr_time_s) noise.gyro_bias_corr_s = noise.accel_bias_corr_s = *opt.corr_time_s;
    report.info(fmt::format(
        "noise: preset {}{}, gyro ARW {:.6g} deg/sqrt(h), VRW {:.6g} m/s/sqrt(h), bias instability {:.6g} deg/h "
        "(tau {:.6g} s) and {:.6g} mg (tau {:.6g} s), turn-on bias std {:.6g} deg/h and {:.6g} mg, unmodelled gyro "
        "misalignment {:.6g} mrad and scale factor {:.6g} ppm (tau {:.6g} s), unmodelled accelerometer misalignment "
        "{:.6g} mrad and scale factor {:.6g} ppm (tau {:.6g} s)",
        opt.preset, opt.config.empty() ? "" : " with " + opt.config, noise.gyro_arw_radpss / core::dpsh2radpss(1.0),
        noise.accel_vrw_mpsss / core::mpssh2mpsss(1.0), core::radps2dph(noise.gyro_bias_std_radps),
        noise.gyro_bias_corr_s, core::mps22mg(noise.accel_bias_std_mps2), noise.accel_bias_corr_s,
        core::radps2dph(noise.init_gyro_bias_std_radps), core::mps22mg(noise.init_accel_bias_std_mps2),
        noise.gyro_misalign_std_rad * 1e3, noise.gyro_scale_noise_std * 1e6, noise.gyro_rate_noise_corr_s,
        noise.accel_misalign_std_rad * 1e3, noise.accel_scale_noise_std * 1e6, noise.accel_force_noise_corr_s));
    kf::Options& f = eo.filter;
    if (opt.states != 9 && opt.states != 15 && opt.states != 21) {
        throw core::UsageError(fmt::format("--states {}: expected 9, 15 or 21", opt.states));
    }
    f.variant = opt.states == 9 ? kf::Variant::nav9 : opt.states == 21 ? kf::Variant::scale21 : kf::Variant::bias15;
    f.closed_loop = !opt.open_loop;
    f.propagate_every = opt.propagate_every;
    f.gate_prob = opt.gate_prob;
    f.smoother = opt.smooth;
    if (!opt.lever_arm_m.empty()) {
        if (opt.lever_arm_m.size() != 3) throw core::UsageError("--lever-arm-m: expected 3 values (x y z)");
        f.lever_arm_b = Eigen::Vector3d(opt.lever_arm_m[0], opt.lever_arm_m[1], opt.lever_arm_m[2]);
    }
    kf::InitOptions& i = eo.init;
    const int npos = opt.lat_deg.has_value() + opt.lon_deg.has_value() + opt.h_m.has_value();
    if (npos != 0 && npos != 3) throw core::UsageError("give all of --lat-deg --lon-deg --h-m, or none");
    if (npos == 3) i.llh = geo::Llh{deg2rad(*opt.lat_deg), deg2rad(*opt.lon_deg), *opt.h_m};
    const bool attitude_given = opt.roll_deg && opt.pitch_deg && opt.yaw_deg;
    if (!attitude_given && (opt.roll_deg || opt.pitch_deg)) {
        throw core::UsageError("give --roll-deg, --pitch-deg and --yaw-deg together, or only --yaw-deg with alignment");
    }
    if (opt.roll_deg) i.roll_rad = deg2rad(*opt.roll_deg);
    if (opt.pitch_deg) i.pitch_rad = deg2rad(*opt.pitch_deg);
    if (opt.yaw_deg) i.yaw_rad = deg2rad(*opt.yaw_deg);
    i.align_s = opt.align_s;
    i.align_min_s = opt.align_min_s;
    if (opt.init_source != "auto" && opt.init_source != "nav" && opt.init_source != "align") {
        throw core::UsageError(fmt::format("--init-source {}: expected auto, nav or align", opt.init_source));
    }
    if (opt.init_source == "nav" && attitude_given) {
        throw core::UsageError("--init-source nav starts from the stream's nav record: not with --roll-deg --pitch-deg "
                               "--yaw-deg");
    }
    using NavStart = kf::InitOptions::NavStart;
    i.nav_start = opt.init_source == "nav" ? NavStart::required
                  : opt.init_source == "align" || attitude_given ? NavStart::never
                                                                 : NavStart::if_first;
    i.align_accel_tol_mps2 = opt.align_accel_tol_mps2;
    i.align_gyro_tol_radps = deg2rad(opt.align_gyro_tol_dps);
    i.max_yaw_std_rad = deg2rad(opt.max_yaw_std_deg);
    i.yaw_speed_mps = opt.yaw_speed_mps;
    i.yaw_course_std_rad = deg2rad(opt.yaw_course_std_deg);
    // Unknown yaw: by default (not with the smoother) no fixes while moving until the course gives
    // the yaw, then a restart there: a linear filter fusing through a yaw 60 deg off corrupts the rest.
    if (opt.restart_at_yaw && opt.no_restart_at_yaw) throw core::UsageError("--restart-at-yaw or --no-restart-at-yaw, not both");
    i.restart_at_yaw = opt.restart_at_yaw || (!opt.no_restart_at_yaw && !opt.smooth);
    i.align_gyro_bias = opt.align_gyro_bias;
    if (!(opt.rate_hz > 0)) throw core::UsageError("--rate-hz must be > 0");
    if (!(std::abs(opt.gps_delay_s) <= 2.0)) throw core::UsageError("--gps-delay-s must be in [-2, 2] s");
    if (!(opt.gps_std_scale > 0)) throw core::UsageError("--gps-std-scale must be > 0");
    if (!(opt.gps_float_factor >= 1)) throw core::UsageError("--gps-float-factor must be >= 1");
    if (!opt.vel_ned_mps.empty()) {
        if (opt.vel_ned_mps.size() != 3) throw core::UsageError("--vel-ned-mps: expected 3 values (north east down)");
        if (!attitude_given) throw core::UsageError("--vel-ned-mps goes with the attitude options (alignment is at rest)");
        i.v_eb_n = Eigen::Vector3d(opt.vel_ned_mps[0], opt.vel_ned_mps[1], opt.vel_ned_mps[2]);
    }
    if (!opt.axes.empty()) eo.mount.set_axes(opt.axes);
    if (!opt.mount_rpy_deg.empty()) {
        if (opt.mount_rpy_deg.size() != 3) throw core::UsageError("--mount-rpy-deg: expected 3 angles (roll pitch yaw)");
        eo.mount.set_rotation({deg2rad(opt.mount_rpy_deg[0]), deg2rad(opt.mount_rpy_deg[1]), deg2rad(opt.mount_rpy_deg[2])});
    }
    eo.aids.estimate_mount = opt.estimate_mount;
    eo.aids.mount_std_rad = deg2rad(opt.mount_std_deg);
    if (opt.level_start) eo.aids.level_start_std_rad = deg2rad(opt.level_start_std_deg);
    if (opt.level_stops) eo.aids.level_stops_std_rad = deg2rad(opt.level_stops_std_deg);
    eo.gnss.std_scale = opt.gps_std_scale;
    eo.gnss.std_floor_m = opt.gps_std_floor_m;
    eo.gnss.float_factor = opt.gps_float_factor;
    if (!(opt.zupt_gps_age_s > 0)) throw core::UsageError("--zupt-gps-age-s must be > 0");
    if (opt.restart_at_yaw && opt.smooth) throw core::UsageError("--restart-at-yaw cannot be combined with --smooth");
    eo.gnss.delay_s = opt.gps_delay_s;
    eo.gnss.pos_std_m = opt.gps_pos_std_m;
    eo.gnss.vel_std_mps = opt.gps_vel_std_mps;
    eo.gnss.use_velocity = !opt.no_gps_vel;
    eo.aids.zupt = opt.zupt;
    eo.aids.zupt_speed_mps = opt.zupt_speed_mps;
    eo.aids.zupt_gps_age_s = opt.zupt_gps_age_s;
    eo.aids.nhc = opt.nhc;
    if (opt.health != "recover" && opt.health != "warn") {
        throw core::UsageError(fmt::format("--health {}: expected recover or warn", opt.health));
    }
    eo.health.recover = opt.health == "recover";
    eo.rate_hz = opt.rate_hz;
    eo.max_gap_s = opt.max_gap_s;
    return eo;
}

/// The magnetometer aid's options from the tool's (checked before any input is read).
kf::MagAidOptions mag_options(const KfFuseOptions& o) {
    kf::MagAidOptions m;
    if (o.declination_deg) {
        if (!(std::abs(*o.declination_deg) <= 180.0)) throw core::UsageError("--declination-deg must be within [-180, 180]");
        m.declination_rad = deg2rad(*o.declination_deg);
    }
    m.year = o.wmm_year;
    m.heading_std_rad = deg2rad(o.mag_heading_std_deg);
    m.rate_hz = o.mag_rate_hz;
    constexpr double t_per_gauss = 1e-4;
    if (!o.mag_hard_iron_gauss.empty()) {
        if (o.mag_hard_iron_gauss.size() != 3) throw core::UsageError("--mag-hard-iron-gauss: expected 3 values (x y z)");
        m.hard_iron_t = Eigen::Vector3d(o.mag_hard_iron_gauss[0], o.mag_hard_iron_gauss[1], o.mag_hard_iron_gauss[2]) * t_per_gauss;
    }
    // The 9-state filter takes no extra states: its hard iron is the one given, else none.
    if (o.states == 9 && !m.hard_iron_t) m.hard_iron_t = Eigen::Vector3d::Zero();
    if (!(o.mag_hard_iron_std_gauss > 0.0)) throw core::UsageError("--mag-hard-iron-std-gauss must be > 0");
    m.hard_iron_std_t = o.mag_hard_iron_std_gauss * t_per_gauss;
    m.gate.strength_tol = o.mag_strength_tol;
    m.gate.inclination_tol_rad = deg2rad(o.mag_inclination_tol_deg);
    kf::MagAid check(m);  // throws for bad values
    (void)check;
    return m;
}

kf::BaroAidOptions baro_options(const KfFuseOptions& o) {
    kf::BaroAidOptions b;
    b.model.noise_std_m = o.baro_noise_std_m;
    b.model.bias_std_m = o.baro_bias_std_m;
    b.model.bias_corr_s = o.baro_bias_corr_s;
    b.rate_hz = o.baro_rate_hz;
    kf::BaroAid check(b);  // throws for bad values
    (void)check;
    return b;
}

class KfFuse {
public:
    KfFuse(KfFuseOptions o, const cli::Common& c, core::Reporter& rep)
        : opt_(std::move(o)), common_(c), report_(rep), engine_(engine_options(opt_, rep), rep),
          mag_opt_(mag_options(opt_)), baro_opt_(baro_options(opt_)) {
        for (const std::string& w : opt_.gps_outages) outages_.push_back(parse_interval(w, "--gps-outage"));
        engine_.on_nav = [this](const kf::Solution& s) {
            flush_held(s.nav.t_s);
            write_nav(s, "kf");
        };
        engine_.on_update = [this](const kf::UpdateInfo& i) { log(i); };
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
                if (s->in.reader->has_header()) {
                    out_.writer->header().time = s->in.reader->header().time;
                    // ins-run's stream: its first nav record (after its alignment window) is the
                    // initial state, with what its user gave it (--init-source align: align again).
                    if (s->in.reader->header().producer.rfind("ins-run", 0) == 0) {
                        engine_.expect_nav_state();
                        try {
                            upstream_mount_ = mount_meta(s->in.reader->header());
                        } catch (const core::DataError& e) {
                            throw core::DataError(s->in.lines->name() + ": header", e.message());
                        }
                    }
                }
            }
            // Only the position: formatting where() for every record cost 7 % of the run time.
            where_lines_ = s->in.lines.get();
            where_line_ = s->in.lines->line_no();
            if (!outages_written_) write_outages();
            fed([&] { on_record(std::move(s->r), std::move(s->line), s->in.reader->format()); });
            s->have = false;
        }
        fed([&] {
            if (!aids_decided_) decide_aids();
            drain(true);
            engine_.finish();
        });
        flush_held();
        if (opt_.smooth) {
            report_.info(fmt::format("smoothing {} epochs ({:.1f} MiB)", engine_.smoother_epochs(),
                                     engine_.smoother_epochs() * engine_.smoother_bytes_per_epoch() / 1048576.0));
            // The other records were held back: merge them with the smoothed nav records by time.
            std::size_t i = 0;
            engine_.on_nav = [&](const kf::Solution& s) {
                while (i < held_.size() && rec::time_of(held_[i].r).value_or(-1e300) <= s.nav.t_s) write_held(held_[i++]);
                write_nav(s, "smoother");
            };
            engine_.smooth();
            while (i < held_.size()) write_held(held_[i++]);
            held_.clear();
        }
        out_.writer->finish();
        out_.out->close();
        if (innov_.writer) {
            innov_.writer->finish();
            innov_.out->close();
        }
        if (const auto m = engine_.mount_estimate()) {
            const Eigen::Vector3d r = m->first * core::rad2deg(1.0), sd = m->second * core::rad2deg(1.0);
            report_.warn(fmt::format(
                "mounting: residual misalignment of the IMU axes relative to the body (rotation vector, x y z ~ roll pitch "
                "yaw) {:.3f} {:.3f} {:.3f} deg, std {:.3f} {:.3f} {:.3f} deg{}", r.x(), r.y(), r.z(), sd.x(), sd.y(), sd.z(),
                mount_total()));
        }
        const kf::Counts c = engine_.counts();
        if (c.rejected > 0 || c.forced > 0) {
            report_.warn(fmt::format("{} gps update(s) rejected by the chi-square gate, {} accepted after {} rejections in a row",
                                     c.rejected, c.forced, kf::Options{}.max_consecutive_rejects));
        }
        report_.info(fmt::format("{} imu samples, {} covariance propagations, {} gps updates accepted, {} rejected, "
                                 "{} zupt, {} nhc", c.samples, c.propagations, c.accepted, c.rejected, c.zupts, c.nhcs));
        if (!outages_.empty()) report_.info(fmt::format("{} gps record(s) left out in the --gps-outage windows", outage_dropped_));
        report_aids();
        std::size_t skipped = 0;
        for (auto& s : sources_) skipped += s.in.reader->skipped();
        if (skipped > 0) report_.warn(fmt::format("{} record(s) skipped", skipped));
        return finish_status(skipped);
    }

private:
    /// Runs `f`; a data error of the engine (which knows no file) is given the place of the record last read.
    template <typename F>
    void fed(F&& f) {
        try {
            f();
        } catch (const core::DataError& e) {
            if (!e.where().empty()) throw;
            throw core::DataError(where(), e.message());
        }
    }

    /// The whole mounting, coarse and residual, as --mount-rpy-deg angles (without an axis map).
    std::string mount_total() const {
        const auto m = engine_.mount_estimate();
        if (!m || !opt_.axes.empty()) return {};
        auto C = [](const std::vector<double>& rpy) {
            return rpy.size() == 3 ? math::euler_to_dcm({deg2rad(rpy[0]), deg2rad(rpy[1]), deg2rad(rpy[2])})
                                   : Eigen::Matrix3d(Eigen::Matrix3d::Identity());
        };
        // w_b = C_s'_b w_s' with w_s' = C_coarse w_in and, on ins-run's stream, w_in = C_up (A w_s):
        // from the raw sensor axes the orientation is C_s'_b C_coarse C_up after the axis map A.
        const math::Euler e = math::dcm_to_euler(math::rotvec_to_dcm(m->first) * C(opt_.mount_rpy_deg) *
                                                 C(upstream_mount_.rpy_deg));
        const bool upstream = !upstream_mount_.rpy_deg.empty() || !upstream_mount_.axes.empty();
        return fmt::format("; as {}--mount-rpy-deg {:.3f} {:.3f} {:.3f}{}",
                           upstream_mount_.axes.empty() ? "" : "--axes " + upstream_mount_.axes + " ",
                           rad2deg(e.roll_rad), rad2deg(e.pitch_rad), rad2deg(e.yaw_rad),
                           upstream ? " on the raw sensor axes (ins-run's mounting included)" : "");
    }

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
            // While the aids are undecided the fixes wait in stream order with the imu samples, so
            // that the engine sees the records in the order it would have.
            if (aids_decided_) on_gps(*g);
        }
        const bool deferred_gnss = !aids_decided_ && std::holds_alternative<rec::Gps>(r);
        if (!aids_decided_) {
            // The aids join the engine before its first imu sample, so the first seconds of the
            // input are held to see which sensors it has (mag records bring hard-iron states).
            if (const auto t = rec::time_of(r)) {
                if (!first_t_) first_t_ = *t;
                if (*t > *first_t_ + aid_lookahead_s) decide_aids();
            }
            if (std::holds_alternative<rec::Mag>(r)) have_mag_ = true;
            if (std::holds_alternative<rec::Baro>(r)) have_baro_ = true;
        }
        if (auto* n = std::get_if<rec::Nav>(&r)) {
            if (n->source == "ins") {  // ins-run's solution: its first record is our initial state
                on_ins_nav(*n);
                return;  // replaced by the filter's nav records
            }
        }
        pending_.push_back({std::move(r), std::move(line), fmt, deferred_gnss, where_lines_, where_line_});
        if (aids_decided_) drain(false);
    }

    /// Adds the magnetometer and barometer aids the input needs (its first aid_lookahead_s).
    void decide_aids() {
        aids_decided_ = true;
        if (have_mag_ && !opt_.no_mag) {
            auto a = std::make_unique<kf::MagAid>(mag_opt_);
            mag_ = a.get();
            engine_.add_aid(std::move(a));
        }
        if (have_baro_ && !opt_.no_baro) {
            auto a = std::make_unique<kf::BaroAid>(baro_opt_);
            baro_ = a.get();
            engine_.add_aid(std::move(a));
        }
    }

    /// Whether a sensor's record reaches its aid: false without one (switched off, or its records
    /// began after the look-ahead: one warning), and says once what the aid does (`what` is
    /// called that once: not formatted per record).
    template <class What>
    bool to_aid(bool have_aid, bool off, bool& seen, bool& warned, const char* type, double t_s, const What& what) {
        if (!have_aid) {
            if (!off && !warned) {
                warned = true;
                report_.warn(fmt::format("{} records from t = {} s only, more than {} s after the input's start: not fused",
                                         type, t_s, aid_lookahead_s));
            }
            return false;
        }
        if (!seen) {
            seen = true;
            report_.info(what());
        }
        return true;
    }

    /// Magnetometer and barometer records feed their aids, and pass through like any record.
    void on_mag(const rec::Mag& m) {
        if (!to_aid(mag_ != nullptr, opt_.no_mag, mag_seen_, mag_late_warned_, "mag", m.t_s,
                    [&] {
                        return fmt::format(
                            "magnetometer: heading fused (std {} deg, at most {} Hz), declination {}, hard iron {}",
                            opt_.mag_heading_std_deg, opt_.mag_rate_hz,
                            opt_.declination_deg ? fmt::format("{} deg given", *opt_.declination_deg)
                                                 : fmt::format("from the WMM at {}", opt_.wmm_year),
                            !mag_opt_.hard_iron_t                ? "estimated in flight"
                            : !opt_.mag_hard_iron_gauss.empty() ? "given"
                                                                 : "taken as 0 (--states 9 has no hard-iron states)");
                    }))
            return;
        mag_->push(m.t_s, Eigen::Vector3d(m.mx_t, m.my_t, m.mz_t));
    }

    void on_baro(const rec::Baro& b) {
        if (!to_aid(baro_ != nullptr, opt_.no_baro, baro_seen_, baro_late_warned_, "baro", b.t_s,
                    [&] {
                        return fmt::format("barometer: height fused (noise {} m, at most {} Hz) with its bias estimated "
                                           "on the gps heights", opt_.baro_noise_std_m, opt_.baro_rate_hz);
                    }))
            return;
        // The altitude the sensor reports, else the standard-atmosphere altitude of its pressure:
        // the bias takes up whatever it is above.
        baro_->push(b.t_s, b.alt_m ? *b.alt_m : geo::isa::pressure_altitude_m(b.pressure_pa));
    }

    void report_aids() {
        if (mag_seen_) {
            const kf::MagAidStats m = mag_->stats(engine_.started() ? &engine_.filter() : nullptr);
            report_.info(fmt::format("magnetometer: {} samples, {} headings fused, {} rejected by the gate, {} as disturbed "
                                     "(field strength or inclination off the model), {} yaw reset(s); hard iron {:.4f} "
                                     "{:.4f} {:.4f} gauss (std {:.4f} {:.4f} {:.4f}), declination {:.3f} deg",
                                     m.samples, m.fused, m.gated, m.disturbed, m.yaw_resets, m.hard_iron_t.x() * 1e4,
                                     m.hard_iron_t.y() * 1e4, m.hard_iron_t.z() * 1e4, m.hard_iron_std_t.x() * 1e4,
                                     m.hard_iron_std_t.y() * 1e4, m.hard_iron_std_t.z() * 1e4, rad2deg(m.declination_rad)));
            if (m.samples > 0 && m.fused + m.yaw_resets == 0)
                report_.warn(fmt::format("magnetometer: no heading fused ({} disturbed, {} gated): the field does not match "
                                         "the model (see --mag-strength-tol, --mag-inclination-tol-deg)", m.disturbed, m.gated));
        }
        if (baro_seen_) {
            const kf::BaroAidStats b = baro_->stats();
            report_.info(fmt::format("barometer: {} samples, {} heights fused, {} rejected by the gate; bias {:.3f} m (std "
                                     "{:.3f} m) from {} gps heights ({} rejected)", b.samples, b.fused, b.gated, b.bias_m,
                                     b.bias_std_m, b.bias_observations, b.bias_rejected));
            if (b.samples > 0 && b.bias_observations == 0)
                report_.warn("barometer: no gps height to estimate its bias: no barometric height fused");
        }
    }

    void on_gps(const rec::Gps& g) {
        kf::GnssInput in;
        in.t_s = g.t_s;
        in.llh = {g.lat_rad, g.lon_rad, g.h_m};
        if (g.pos_n_std_m && g.pos_e_std_m && g.pos_d_std_m) in.pos_std_n = Eigen::Vector3d(*g.pos_n_std_m, *g.pos_e_std_m, *g.pos_d_std_m);
        if (g.vn_mps && g.ve_mps) in.v_ne = Eigen::Vector2d(*g.vn_mps, *g.ve_mps);
        in.vd_mps = g.vd_mps;
        in.vel_std_mps = g.vel_std_mps;
        in.fix = g.fix;
        engine_.gnss(in);
    }

    void on_ins_nav(const rec::Nav& n) {
        kf::InitialState s;
        s.nav.t_s = n.t_s;
        s.nav.llh = {n.lat_rad, n.lon_rad, n.h_m};
        s.nav.v_eb_n = Eigen::Vector3d(n.vn_mps, n.ve_mps, n.vd_mps);
        s.nav.q_b_n = math::euler_to_quat({n.roll_rad, n.pitch_rad, n.yaw_rad});
        if (n.bg_x_radps && n.bg_y_radps && n.bg_z_radps) s.imu.bg_b = Eigen::Vector3d(*n.bg_x_radps, *n.bg_y_radps, *n.bg_z_radps);
        if (n.ba_x_mps2 && n.ba_y_mps2 && n.ba_z_mps2) s.imu.ba_b = Eigen::Vector3d(*n.ba_x_mps2, *n.ba_y_mps2, *n.ba_z_mps2);
        s.source = n.source;
        engine_.nav_state(s);
    }

    /// Feeds a fix held while the aids were undecided; its errors name its own line.
    void feed_deferred(Pending& p) {
        if (!p.gnss_deferred) return;
        p.gnss_deferred = false;
        try {
            on_gps(std::get<rec::Gps>(p.r));
        } catch (const core::DataError& e) {
            if (!e.where().empty() || !p.lines) throw;
            throw core::DataError(fmt::format("{}:{}", p.lines->name(), p.line_no), e.message());
        }
    }

    /// Processes held records whose turn has come (imu samples wait gps_delay_s for late fixes).
    void drain(bool all) {
        while (!pending_.empty()) {
            Pending& p = pending_.front();
            feed_deferred(p);
            if (auto* imu = std::get_if<rec::Imu>(&p.r)) {
                // With a positive delay a fix comes after the imu samples of its time of validity:
                // they wait (a negative one, a fix ahead of its time, waits in the engine).
                if (!all && imu->t_s > latest_t_ - opt_.gps_delay_s + 1e-12 && opt_.gps_delay_s > 0) {
                    // Waiting: the fixes read meanwhile reach the engine now, as they would have.
                    for (Pending& q : pending_) feed_deferred(q);
                    return;
                }
                ins::ImuSample s;
                s.t_s = imu->t_s;
                s.dt_s = imu->dt_s;
                s.w_ib_b = Eigen::Vector3d(imu->wx_radps, imu->wy_radps, imu->wz_radps);
                s.f_ib_b = Eigen::Vector3d(imu->fx_mps2, imu->fy_mps2, imu->fz_mps2);
                engine_.imu(s);
                if (!opt_.drop_imu) emit(p);
            } else {
                if (const auto* m = std::get_if<rec::Mag>(&p.r)) on_mag(*m);
                if (const auto* b = std::get_if<rec::Baro>(&p.r)) on_baro(*b);
                emit(p);
            }
            pending_.pop_front();
        }
    }

    void write_held(const Pending& p) { out_.writer->pass_line(p.line, p.format, p.r); }

    /// Writes a record, or holds it while the engine aligns (the window's records come before the
    /// first nav record, those after its end after it) or until the smoother has run.
    void emit(const Pending& p) {
        if (engine_.aligning() || opt_.smooth) {
            held_.push_back(p);
            return;
        }
        flush_held();
        out_.writer->pass_line(p.line, p.format, p.r);
    }

    /// Writes the held records up to time `until_s` (untimed ones with them), in order.
    void flush_held(double until_s = INFINITY) {
        if (opt_.smooth) return;  // kept until the smoother has run
        std::size_t i = 0;
        for (; i < held_.size(); ++i) {
            if (rec::time_of(held_[i].r).value_or(-INFINITY) > until_s + 1e-9) break;
            write_held(held_[i]);
        }
        held_.erase(held_.begin(), held_.begin() + static_cast<std::ptrdiff_t>(i));
    }

    void log(const kf::UpdateInfo& i) {
        if (!innov_.writer || i.dim == 0) return;
        static const char* ned[] = {"n", "e", "d"};
        static const char* xyz[] = {"x", "y", "z"};
        static const char* yz[] = {"y", "z"};
        const char* const* axes = ned;
        const char* unit = "mps";
        switch (i.kind) {
            case kf::Measurement::gps_pos: unit = "m"; break;
            case kf::Measurement::zaru: axes = xyz; unit = "radps"; break;
            case kf::Measurement::nhc: axes = yz; break;
            case kf::Measurement::other: axes = i.axes.data(); break;
            default: break;
        }
        auto unit_of = [&](int k) { return i.kind == kf::Measurement::other ? i.units[static_cast<std::size_t>(k)] : unit; };
        rec::Other o;
        o.type = "innovation";
        o.fields.emplace_back("t_s", fmt::format("{}", i.t_s));
        o.fields.emplace_back("kind", fmt::format("\"{}\"", kf::update_name(i)));
        for (int k = 0; k < i.dim; ++k) o.fields.emplace_back(fmt::format("{}_{}", axes[k], unit_of(k)), fmt::format("{}", i.innovation[k]));
        for (int k = 0; k < i.dim; ++k) {
            o.fields.emplace_back(fmt::format("{}_std_{}", axes[k], unit_of(k)), fmt::format("{}", i.innovation_std[k]));
        }
        o.fields.emplace_back("nis", fmt::format("{}", i.nis));
        if (i.gate > 0) o.fields.emplace_back("gate", fmt::format("{}", i.gate));
        o.fields.emplace_back("accepted", i.accepted ? "true" : "false");
        if (i.forced) o.fields.emplace_back("forced", "true");
        innov_.writer->write(rec::Record(o));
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
    kf::Engine engine_;
    UpstreamMount upstream_mount_;  ///< the mounting ins-run applied upstream (its header)
    kf::MagAidOptions mag_opt_;
    kf::BaroAidOptions baro_opt_;
    kf::MagAid* mag_ = nullptr;    // owned by engine_; null with --no-mag
    kf::BaroAid* baro_ = nullptr;  // owned by engine_; null with --no-baro
    bool mag_seen_ = false, baro_seen_ = false;  // the aid has had a record
    bool aids_decided_ = false, have_mag_ = false, have_baro_ = false;
    bool mag_late_warned_ = false, baro_late_warned_ = false;
    std::optional<double> first_t_;  // time of the input's first timed record [s]
    /// Input time looked ahead for mag and baro records before the aids join the engine [s].
    static constexpr double aid_lookahead_s = 2.0;
    std::vector<Source> sources_;
    Output out_, innov_;
    const io::LineReader* where_lines_ = nullptr;  ///< source of the record last read (messages)
    std::size_t where_line_ = 0;                   ///< ... and its line
    std::deque<Pending> pending_;
    std::vector<Pending> held_;
    double latest_t_ = -1e300;
    std::vector<std::pair<double, double>> outages_;
    std::size_t outage_dropped_ = 0;
    bool outages_written_ = false;
};

}  // namespace

std::string kf_fuse_presets_help() {
    std::string s = fmt::format(
        "Noise presets (--preset; the grades are nav-sim's --imu-grade of the same name; then --config, then\n"
        "the noise options override single values). GM: Gauss-Markov bias std with its correlation time;\n"
        "turn-on: initial bias std (for the accelerometers with the axes' misalignment x g, which reads as a\n"
        "bias under gravity); SF: scale-factor std (21 states); level, yaw: initial attitude std.\n"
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
