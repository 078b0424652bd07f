// Any-angle planner: fast line of sight equals the reference rule; Lazy Theta* paths are valid
// and never longer than the optimal grid path.
#include <catch2/catch.hpp>

#include <filesystem>
#include <random>
#include <string>

#include "ohby/plan/movingai.hpp"
#include "ohby/plan/path.hpp"
#include "ohby/plan/planner.hpp"
#include "../../../lib/src/plan/search_space.hpp"

using namespace ohby::plan;

namespace {

Grid random_grid(std::mt19937& rng, int dims, int w, int h, int d, double density) {
    Grid g = dims == 2 ? Grid::make_2d(w, h) : Grid::make_3d(w, h, d);
    std::bernoulli_distribution block(density);
    for (int z = 0; z < g.depth(); ++z)
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                if (block(rng)) g.set_blocked(Cell{x, y, z}, true);
    return g;
}

struct Tally {
    std::size_t queries = 0, invalid = 0, longer = 0, repaired = 0, shorter = 0;
};

void check_theta(const Grid& g, Cell s, Cell t, Planner& theta, Planner& optimal, Tally& tally) {
    const PlanResult o = optimal.plan(g, s, t);
    const PlanResult r = theta.plan(g, s, t);
    ++tally.queries;
    if (o.ok() != r.ok()) {
        ++tally.invalid;
        return;
    }
    if (!r.ok()) return;
    if (r.cells.front() != s || r.cells.back() != t) ++tally.invalid;
    for (std::size_t i = 1; i < r.cells.size(); ++i)
        if (!line_of_sight(g, r.cells[i - 1], r.cells[i])) ++tally.invalid;
    if (std::fabs(polyline_length_m(g, r.cells) - r.length_m) > 1e-9) ++tally.invalid;
    if (r.length_m > o.length_m * (1.0 + 1e-9)) ++tally.longer;
    if (r.length_m < o.length_m * (1.0 - 1e-9)) ++tally.shorter;
    if (r.repaired) ++tally.repaired;
}

}  // namespace

TEST_CASE("fast line of sight equals line_of_sight on random grids and segments", "[plan][theta][los]") {
    std::mt19937 rng(3);
    std::size_t seen = 0, checked = 0;
    for (int dims : {2, 3}) {
        for (double density : {0.02, 0.1, 0.3}) {
            const Grid g = random_grid(rng, dims, 23, 17, dims == 3 ? 11 : 1, density);
            std::uniform_int_distribution<int> ux(0, g.width() - 1), uy(0, g.height() - 1), uz(0, g.depth() - 1);
            for (int k = 0; k < 20000; ++k) {
                const Cell a{ux(rng), uy(rng), uz(rng)}, b{ux(rng), uy(rng), uz(rng)};
                const bool ref = line_of_sight(g, a, b);
                const bool fast = ohby::plan::detail::fast_line_of_sight(g, a, b);
                if (ref) ++seen;
                ++checked;
                INFO("dims " << dims << " (" << a.x << "," << a.y << "," << a.z << ") -> (" << b.x << "," << b.y << ","
                             << b.z << ")");
                REQUIRE(ref == fast);
            }
        }
    }
    CHECK(seen > checked / 20);  // enough clear sight lines to mean something
}

TEST_CASE("Lazy Theta*: valid segments, never longer than the optimal grid path", "[plan][theta]") {
    std::mt19937 rng(5);
    auto theta = make_planner(Algorithm::theta);
    auto astar = make_planner(Algorithm::astar);
    for (int dims : {2, 3}) {
        Tally tally;
        for (double density : {0.05, 0.2, 0.35}) {
            for (int trial = 0; trial < 5; ++trial) {
                const Grid g = random_grid(rng, dims, 30 + trial, 25, dims == 3 ? 9 : 1, density);
                std::uniform_int_distribution<int> ux(0, g.width() - 1), uy(0, g.height() - 1), uz(0, g.depth() - 1);
                for (int k = 0; k < 40; ++k) {
                    const Cell s{ux(rng), uy(rng), uz(rng)}, t{ux(rng), uy(rng), uz(rng)};
                    if (g.blocked(s) || g.blocked(t)) continue;
                    check_theta(g, s, t, *theta, *astar, tally);
                }
            }
        }
        INFO("dims " << dims << ": " << tally.queries << " queries, " << tally.shorter << " shorter than optimal, "
                     << tally.repaired << " repaired");
        CHECK(tally.invalid == 0);
        CHECK(tally.longer == 0);
        CHECK(tally.shorter > tally.queries / 4);  // any-angle: most paths beat the grid
        WARN("theta dims " << dims << ": " << tally.repaired << " of " << tally.queries
                           << " queries returned the string-pulled optimal grid path");
    }
}

TEST_CASE("Lazy Theta* on the shared maze: valid, never longer than optimal", "[plan][theta][movingai][shared]") {
    const std::string dir = std::string(OHBY_SHARED_DATA) + "/movingai/";
    if (!std::filesystem::exists(dir + "maze512-32-9.map.scen")) {
        WARN("shared Moving AI data not found in " << dir << ": skipped");
        return;
    }
    const Grid g = load_movingai_map(dir + "maze512-32-9.map");
    const ScenarioSet set = load_movingai_scen(dir + "maze512-32-9.map.scen");
    auto theta = make_planner(Algorithm::theta);
    auto jps = make_planner(Algorithm::jps);
    Tally tally;
    for (std::size_t k = 0; k < set.scenarios.size(); k += 10)
        check_theta(g, set.scenarios[k].start, set.scenarios[k].goal, *theta, *jps, tally);
    INFO(tally.queries << " queries, " << tally.repaired << " repaired");
    CHECK(tally.invalid == 0);
    CHECK(tally.longer == 0);
    WARN("theta maze: " << tally.repaired << " of " << tally.queries << " queries returned the string-pulled optimal path");
}
