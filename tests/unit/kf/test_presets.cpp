// The filter's noise presets are built from nav-sim's IMU grades (sim::imu_grades()): the mapping.
#include <catch2/catch.hpp>

#include <cmath>

#include "ohby/core/error.hpp"
#include "ohby/kf/filter.hpp"
#include "ohby/sim/sensors.hpp"

using namespace ohby;

TEST_CASE("every nav-sim IMU grade has a filter preset with its noise parameters", "[kf][presets]") {
    std::size_t found = 0;
    for (const sim::ImuGrade& g : sim::imu_grades()) {
        CAPTURE(g.name);
        const kf::Noise n = kf::noise_preset(g.name);
        ++found;
        CHECK(n.gyro_arw_radpss == Approx(g.gyro_arw_radpss).margin(1e-15));
        CHECK(n.accel_vrw_mpsss == Approx(g.accel_vrw_mpsss).margin(1e-15));
        CHECK(n.gyro_bias_std_radps == Approx(g.gyro_bias_instability_radps).margin(1e-15));
        CHECK(n.accel_bias_std_mps2 == Approx(g.accel_bias_instability_mps2).margin(1e-15));
        CHECK(n.gyro_bias_corr_s == g.gyro_corr_time_s);
        CHECK(n.accel_bias_corr_s == g.accel_corr_time_s);
        // Turn-on std: the constant bias and the Gauss-Markov part (which nav-sim starts in steady state);
        // for the accelerometers also the axes' misalignment under gravity, which no state models.
        CHECK(n.init_gyro_bias_std_radps == Approx(std::hypot(g.gyro_bias_std_radps, g.gyro_bias_instability_radps)).margin(1e-15));
        const double b = std::hypot(g.accel_bias_std_mps2, g.accel_bias_instability_mps2);
        CHECK(n.init_accel_bias_std_mps2 == Approx(std::hypot(b, g.accel_misalign_std_rad * core::g0_mps2)).margin(1e-15));
        CHECK(n.init_gyro_scale_std == Approx(g.gyro_scale_std).margin(1e-15));
        CHECK(n.init_accel_scale_std == Approx(g.accel_scale_std).margin(1e-15));
        // Levelling leaves b_a / g of tilt.
        CHECK(n.init_level_std_rad >= std::atan(n.init_accel_bias_std_mps2 / core::g0_mps2) - 1e-15);
        CHECK(n.init_level_std_rad > 0.0);
        CHECK(n.init_yaw_std_rad > 0.0);
        CHECK_NOTHROW(kf::make_filter({}, n));
    }
    CHECK(found == sim::imu_grades().size());
    CHECK(kf::noise_presets().size() == sim::imu_grades().size() + 1);
    CHECK(kf::noise_presets().front() == "default");
}

TEST_CASE("the default preset is the declared Noise, an unknown name is a usage error naming the presets", "[kf][presets]") {
    const kf::Noise d = kf::noise_preset("default"), n;
    CHECK(d.gyro_arw_radpss == n.gyro_arw_radpss);
    CHECK(d.init_gyro_bias_std_radps == n.init_gyro_bias_std_radps);
    try {
        kf::noise_preset("hg1700");
        FAIL("no error");
    } catch (const core::UsageError& e) {
        const std::string m = e.what();
        CHECK(m.find("\"hg1700\"") != std::string::npos);
        CHECK(m.find("tactical") != std::string::npos);
    }
}
