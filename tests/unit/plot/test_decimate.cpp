// Unit tests for ohby::plot::Decimator: bounded size, order, first/last and extremes kept.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "ohby/plot/decimate.hpp"

using ohby::plot::Decimator;

TEST_CASE("decimation keeps everything while the stream fits", "[plot][decimate]") {
    Decimator d(2, 100);
    for (int i = 0; i < 50; ++i) d.add({double(i), double(i % 7)});
    REQUIRE(d.size() == 50);
    const auto idx = d.indices();
    for (std::size_t i = 0; i < idx.size(); ++i) CHECK(idx[i] == i);
}

TEST_CASE("decimation of a long random walk keeps first, last and every extreme", "[plot][decimate]") {
    std::mt19937_64 rng(42);
    std::normal_distribution<double> step(0.0, 1.0);
    const std::size_t n = 2'000'000, max_points = 1000;
    Decimator d(3, max_points);
    double x = 0, y = 0;
    double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
    std::size_t ixmin = 0, ixmax = 0, iymin = 0, iymax = 0;
    std::size_t peak_size = 0;
    double first[3] = {0, 0, 0}, last[3] = {0, 0, 0};
    for (std::size_t i = 0; i < n; ++i) {
        x += step(rng);
        y += step(rng);
        // A single spike far off the walk, in the middle of a bucket: it must survive.
        const double yy = i == 1'234'567 ? 1e6 : y;
        const double p[3] = {double(i), x, yy};
        if (i == 0) std::copy(p, p + 3, first);
        std::copy(p, p + 3, last);
        if (x < xmin) xmin = x, ixmin = i;
        if (x > xmax) xmax = x, ixmax = i;
        if (yy < ymin) ymin = yy, iymin = i;
        if (yy > ymax) ymax = yy, iymax = i;
        d.add(p);
        if (i % 1000 == 0) peak_size = std::max(peak_size, d.size());
    }
    CHECK(d.seen() == n);
    CHECK(d.size() <= max_points + 8);
    CHECK(peak_size <= max_points + 8);
    CHECK(d.size() > max_points / 4);  // not decimated to nothing
    const auto idx = d.indices();
    const auto pts = d.points();
    REQUIRE(pts.size() == idx.size() * 3);
    CHECK(std::is_sorted(idx.begin(), idx.end()));
    CHECK(std::adjacent_find(idx.begin(), idx.end()) == idx.end());
    for (std::size_t i = 0; i < idx.size(); ++i) CHECK(pts[3 * i] == double(idx[i]));  // the real points
    auto kept = [&](std::size_t i) { return std::binary_search(idx.begin(), idx.end(), i); };
    CHECK(kept(0));
    CHECK(kept(n - 1));
    CHECK(kept(ixmin));
    CHECK(kept(ixmax));
    CHECK(kept(iymin));
    CHECK(kept(iymax));
    CHECK(iymax == 1'234'567);
    CHECK(pts[0] == first[0]);
    CHECK(pts[pts.size() - 1] == last[2]);
    CHECK(*std::min_element(pts.begin() + 1, pts.end()) <= xmin);
}

TEST_CASE("decimation keeps the extremes of every bucket, not only the global ones", "[plot][decimate]") {
    // 1000 teeth of 1000 samples, each with a one-sample spike of a different height. With room
    // for buckets shorter than a tooth (at most 6 points per bucket, stride a power of two,
    // halved fill after a merge: 20000 allows stride 512), every tooth keeps its spike.
    Decimator d(2, 20000);
    for (int k = 0; k < 1000; ++k) {
        for (int j = 0; j < 1000; ++j) d.add({double(k * 1000 + j), j == 500 ? 100.0 + k : 0.0});
    }
    const auto pts = d.points();
    int peaks = 0;
    for (std::size_t i = 0; i < pts.size(); i += 2) peaks += pts[i + 1] >= 100.0;
    CHECK(peaks == 1000);
    CHECK(d.stride() <= 1000);
    CHECK(d.size() <= 20000 + 6);
}

TEST_CASE("decimation ignores absent coordinates (NaN) as extremes", "[plot][decimate]") {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    Decimator d(2, 16);
    for (int i = 0; i < 1000; ++i) d.add({double(i), i == 700 ? 5.0 : (i % 3 ? nan : 1.0)});
    const auto pts = d.points();
    bool has5 = false;
    for (std::size_t i = 0; i < pts.size(); i += 2) has5 = has5 || pts[i + 1] == 5.0;
    CHECK(has5);
    CHECK(d.size() <= 16 + 6);
}
