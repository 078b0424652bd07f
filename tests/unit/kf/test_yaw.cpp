// Yaw accuracy on the issue-5 flight (bar: yaw RMS after 100 s <= 0.15 deg): where the error is,
// and what the filter's modelling choices change. Diagnostic, run with "[.yaw]".
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "kf_sim.hpp"

using namespace ohby;

TEST_CASE("yaw error on the issue-5 flight by time window and filter variant", "[.yaw]") {
    const sim::Motion m = kftest::load_motion(OHBY_TEST_DATA "/kf/uav-450s.jsonl");
    struct Variant {
        std::string name;
        std::function<void(kftest::RunSpec&)> set;
    };
    const std::vector<Variant> variants{
        {"default", [](kftest::RunSpec&) {}},
        {"gyro GM tau 3600 s (the simulation's is 1000 s)", [](kftest::RunSpec& s) { s.noise.gyro_bias_corr_s = 3600.0; }},
        {"covariance every sample", [](kftest::RunSpec& s) { s.options.propagate_every = 1; }},
        {"no GPS velocity", [](kftest::RunSpec& s) { s.no_gps_vel = true; }},
    };
    const double windows[][2] = {{100, 200}, {200, 230}, {230, 330}, {330, 360}, {360, 450}};
    for (std::uint64_t seed : {1u, 2u, 3u}) {
        const kftest::Data d = kftest::simulate(m, 200.0, kftest::issue5_sensors(seed));
        for (const Variant& v : variants) {
            kftest::RunSpec spec;
            spec.att_err_deg = Eigen::Vector3d(0.1, -0.1, 1.0);
            spec.outages = {{200.0, 230.0}, {330.0, 360.0}};
            spec.noise = kf::noise_preset("default");
            v.set(spec);
            const kftest::Score sc = kftest::run(d, spec);
            std::string line = "seed " + std::to_string(seed) + ", " + v.name + ": yaw RMS after 100 s " +
                               std::to_string(sc.yaw_rms_after100_deg) + " deg; by window (RMS / mean std):";
            for (const auto& w : windows) {
                double s2 = 0, sd = 0;
                int n = 0;
                for (const auto& e : sc.yaw_err) {
                    if (e[0] > w[0] && e[0] <= w[1]) {
                        s2 += e[1] * e[1];
                        sd += e[2];
                        ++n;
                    }
                }
                char b[96];
                std::snprintf(b, sizeof b, " %g-%g s %.3f / %.3f", w[0], w[1], std::sqrt(s2 / std::max(n, 1)), sd / std::max(n, 1));
                line += b;
            }
            WARN(line);
            CHECK(sc.finite);
        }
    }
}
