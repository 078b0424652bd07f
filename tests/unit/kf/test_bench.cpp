// Throughput of the 15-state filter with 1 Hz GPS and 10 Hz output (run with "[.bench]").
#include <catch2/catch.hpp>

#include <chrono>

#include "kf_sim.hpp"

using namespace ohby;

TEST_CASE("bench: 15-state filter, 200 Hz IMU, 1 Hz GPS, 10 Hz output epochs", "[.bench]") {
    const sim::Motion m = kftest::load_motion(OHBY_TEST_DATA "/kf/uav-450s.jsonl");
    kftest::SensorModel sm;
    sm.gps_h_std_m = 1.0;
    sm.gps_v_std_m = 2.0;
    sm.gps_vel_std_mps = 0.1;
    sm.arw_radpss = core::dpsh2radpss(0.25);
    sm.vrw_mpsss = core::mpssh2mpsss(0.03);
    const kftest::Data d = kftest::simulate(m, 200.0, sm);
    for (int every : {1, 10}) {
        kf::Options o;
        o.propagate_every = every;
        auto f = kf::make_filter(o, kf::noise_preset("default"));
        const auto t0 = std::chrono::steady_clock::now();
        ins::NavState s0;
        s0.llh = d.truth[0].llh;
        s0.q_b_n = d.truth[0].q_b_n;
        f->init(s0, {});
        std::size_t g = 0;
        double next_out = 0;
        double sink = 0;
        for (const ins::ImuSample& s : d.imu) {
            f->predict(s);
            if (g < d.gps.size() && std::abs(d.gps[g].t_s - s.t_s) < 1e-9) f->update_gps(d.gps[g++]);
            if (s.t_s + 1e-9 >= next_out) {
                next_out += 0.1;
                f->mark_epoch(true);
                sink += f->solution().nav.llh.h_m;
            }
        }
        const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        WARN("propagate every " << every << " samples: " << d.imu.size() / secs << " IMU samples/s (" << d.imu.size()
                                << " samples in " << secs << " s)");
        CHECK(std::isfinite(sink));
    }
}
