// Magnetometer and barometer aids of the fusion engine (engine.hpp's Aid): queues of their samples,
// filled by the caller, applied after the IMU sample that reaches their time. The measurement
// models are kf/mag.hpp and kf/baro.hpp.
#pragma once

#include <cstddef>
#include <deque>
#include <memory>
#include <optional>

#include <Eigen/Core>

#include "ohby/core/units.hpp"
#include "ohby/kf/baro.hpp"
#include "ohby/kf/engine.hpp"
#include "ohby/kf/mag.hpp"

namespace ohby::kf {

/// Magnetometer heading aid options (docs/kf-fuse.md, MAGNETOMETER).
struct MagAidOptions {
    std::optional<double> declination_rad;      ///< given declination, east positive; else the WMM's [rad]
    double year = 2025.0;                       ///< date for the WMM [decimal year]
    double heading_std_rad = core::deg2rad(3.0);  ///< std of one fused heading [rad]
    double rate_hz = 10.0;                      ///< fuse at most this often [Hz]
    std::optional<Eigen::Vector3d> hard_iron_t; ///< given hard iron [T, b]; else estimated in flight
    double hard_iron_std_t = 10e-6;             ///< prior std of the estimated hard iron per axis [T]
    /// Random walk of the estimated hard iron [T/sqrt(s)]: 0.0001 gauss/sqrt(s), 0.001 gauss in
    /// 100 s (temperature, currents).
    double hard_iron_walk_tpss = 1e-8;
    double noise_std_t = 0.5e-6;                ///< field noise per axis, in the strength component's noise [T]
    /// Error of the model's field strength, a share of it, in the noise of the strength component
    /// (which observes the hard iron along the field): the WMM's strength is good to about 0.3 %
    /// away from anomalies [1].
    double strength_std = 0.01;
    MagGate gate;                               ///< disturbance test against the field model
    double yaw_reset_above_rad = core::deg2rad(20.0);  ///< the first heading resets (once) a yaw less certain than this [rad]
};

/// What the magnetometer aid did.
struct MagAidStats {
    std::size_t samples = 0, fused = 0, gated = 0, disturbed = 0, skipped_rate = 0, before_start = 0;
    std::size_t strength_fused = 0;  ///< of the fused: with the strength component (hard iron estimated)
    std::size_t yaw_resets = 0;
    Eigen::Vector3d hard_iron_t = Eigen::Vector3d::Zero();      ///< in use at the end [T, b]
    Eigen::Vector3d hard_iron_std_t = Eigen::Vector3d::Zero();  ///< its std (0 when given) [T]
    double declination_rad = 0.0;   ///< in use at the last sample [rad]
    double strength_t = 0.0;        ///< model (or estimated) field strength at the last sample [T]
};

class MagAid final : public Aid {
public:
    explicit MagAid(const MagAidOptions& o);
    const char* name() const override { return "mag"; }
    /// The hard iron as three extra filter states (random walk), unless it is given.
    std::vector<ExtraState> extra_states() const override;
    /// A sample [T, b] at t_s; samples must come in time order (at most 10000 wait for the filter
    /// to start; older ones are dropped and counted as before_start).
    void push(double t_s, const Eigen::Vector3d& m_b_t);
    void after_sample(AidContext& ctx, std::vector<UpdateInfo>& updates) override;
    /// What the aid did; the hard iron from `filter` when it is estimated (may be null before the start).
    MagAidStats stats(const Filter* filter) const;

private:
    void apply(AidContext& ctx, double t_s, const Eigen::Vector3d& m_b, std::vector<UpdateInfo>& updates);
    MagAidOptions o_;
    std::deque<std::pair<double, Eigen::Vector3d>> queue_;
    MagAidStats st_;
    double last_fused_t_ = -1e300;
    double field_t_ = -1e300;          // time of the cached field model
    Eigen::Vector3d field_llh_ = Eigen::Vector3d::Zero();
    double model_F_ = 0.0, model_I_ = 0.0, model_D_ = 0.0;
};

/// Barometer aid options (docs/kf-fuse.md, BAROMETER).
struct BaroAidOptions {
    BaroModel model;
    double rate_hz = 10.0;            ///< fuse at most this often [Hz]
};

struct BaroAidStats {
    std::size_t samples = 0, fused = 0, gated = 0, skipped_rate = 0, before_bias = 0;
    std::size_t bias_observations = 0, bias_rejected = 0;
    double bias_m = 0.0, bias_std_m = 0.0;  ///< at the end [m]
};

class BaroAid final : public Aid {
public:
    explicit BaroAid(const BaroAidOptions& o);
    const char* name() const override { return "baro"; }
    /// A barometric altitude [m] at t_s; in time order.
    void push(double t_s, double alt_m);
    /// A GNSS height of the vehicle [m] with its std [m] at its time of validity t_s.
    void gnss_height(double t_s, double h_m, double std_m);
    /// The engine's fixes give the heights (with the std the filter uses: --gps-std-scale etc.).
    void on_gnss(const GpsFix& fix) override { gnss_height(fix.t_s, fix.llh.h_m, fix.pos_std_n.z()); }
    void after_sample(AidContext& ctx, std::vector<UpdateInfo>& updates) override;
    BaroAidStats stats() const;

private:
    BaroAidOptions o_;
    BaroBias bias_;
    std::deque<std::pair<double, double>> queue_;                 // baro samples
    std::deque<std::pair<double, std::pair<double, double>>> heights_;  // gnss (t, (h, std))
    std::optional<std::pair<double, double>> prev_;               // last baro sample applied
    BaroAidStats st_;
    double last_fused_t_ = -1e300;
};

}  // namespace ohby::kf
