// Planner behaviour on small constructed grids: the thesis's cases (Figures 18-21), cycles, limits.
#include <catch2/catch.hpp>

#include <algorithm>

#include "ohby/core/error.hpp"
#include "ohby/plan/path.hpp"
#include "ohby/plan/planner.hpp"

using namespace ohby::plan;

namespace {

const Algorithm kAll[] = {Algorithm::astar, Algorithm::jps, Algorithm::theta, Algorithm::elos,
                          Algorithm::elos_complete};

bool crosses_threat(const Grid& g, const std::vector<Cell>& cells) {
    return std::any_of(cells.begin(), cells.end(), [&](const Cell& c) { return g.threat(c) > 0.0; });
}

// Figure-18-like geometry: a wall across the start-target line whose upper end is on the line
// (x = 10, y = 7..11; start (3,7), target (17,7)).
// With w = 1 (eq. 5.1) E(n) = d(s,n) + d(n,t) equals d(s,t) on the whole segment s-t and is
// larger everywhere else, so at the wall face the step back along the segment keeps E at its
// minimum while the sidestep over the wall's end raises it: the walker steps back, then forward
// again, and revisits a cell (a cycle); the reverse walk meets the same trap on the other face.
// With w = 0.5 (eqs. 6.1, 6.2) stepping back raises E by 0.5 m while the sidestep raises it by
// only about 0.04 m, so the walker steps over the end of the wall and on to the target.
// (A memoryless walker of either weight still cycles at a wall that reaches well past the line
// on both sides: that is what elos-complete is for.)
Grid figure18() {
    Grid g = Grid::make_2d(21, 15);
    for (int y = 7; y <= 11; ++y) g.set_blocked({10, y, 0}, true);
    return g;
}

}  // namespace

TEST_CASE("figure 18: weight 1 cycles at a wall, weight 0.5 goes round", "[plan][elos][thesis]") {
    const Grid g = figure18();
    const Cell s{3, 7, 0}, t{17, 7, 0};
    PlanOptions w1;
    w1.elos_weight = 1.0;
    const PlanResult r1 = plan(g, s, t, Algorithm::elos, w1);
    CHECK(r1.status == PlanStatus::cycle);
    CHECK(r1.cells.empty());

    const PlanResult r05 = plan(g, s, t, Algorithm::elos);  // default weight 0.5
    REQUIRE(r05.ok());
    CHECK(is_valid_grid_path(g, r05.cells, s, t));
    const PlanResult best = plan(g, s, t, Algorithm::astar);
    REQUIRE(best.ok());
    CHECK(r05.length_m <= 1.10 * best.length_m);
    CHECK(r05.turns.size() >= 3);  // inserted way-points are the turns round the wall
    CHECK(r05.path_time == path_time(r05.cells));

    // elos-complete solves the weight-1 case by repair.
    const PlanResult rc = plan(g, s, t, Algorithm::elos_complete, w1);
    REQUIRE(rc.ok());
    CHECK(rc.repaired);
    CHECK(is_valid_grid_path(g, rc.cells, s, t));
}

TEST_CASE("figure 19: 3D start (4,4,1) to target (8,4,8) climbs over a tower", "[plan][elos][thesis]") {
    // A tower 2 x 5 cells wide, 6 layers high (z = 0..5) stands on the straight line between
    // start and target; the target is above its top. Going round is longer than climbing, so
    // the 26-neighbour walker rises through the upper layers, over the tower's top.
    Grid g = Grid::make_3d(13, 9, 10);
    for (int z = 0; z <= 5; ++z)
        for (int y = 2; y <= 6; ++y)
            for (int x = 5; x <= 6; ++x) g.set_blocked({x, y, z}, true);
    REQUIRE_FALSE(line_of_sight(g, {4, 4, 1}, {8, 4, 8}));
    const Cell s{4, 4, 1}, t{8, 4, 8};
    for (Algorithm a : {Algorithm::elos, Algorithm::elos_complete, Algorithm::astar, Algorithm::jps}) {
        const PlanResult r = plan(g, s, t, a);
        INFO(to_string(a));
        REQUIRE(r.ok());
        CHECK(is_valid_grid_path(g, r.cells, s, t));
        // Climbs: the walk never goes down and passes above the tower top.
        for (std::size_t k = 1; k < r.cells.size(); ++k) CHECK(r.cells[k].z >= r.cells[k - 1].z);
        const auto top = std::max_element(r.cells.begin(), r.cells.end(),
                                          [](const Cell& a2, const Cell& b2) { return a2.z < b2.z; });
        CHECK(top->z >= 6);
    }
    const PlanResult j = plan(g, s, t, Algorithm::jps);  // 3D JPS on cubic cells
    CHECK(j.algorithm == Algorithm::jps);
    CHECK(j.length_m == Approx(plan(g, s, t, Algorithm::astar).length_m).epsilon(1e-12));
    Grid tall = Grid::make_3d(13, 9, 10, 1.0, 2.0);  // layers higher than cells: documented fall-back
    CHECK(plan(tall, s, t, Algorithm::jps).algorithm == Algorithm::astar);
    const PlanResult e = plan(g, s, t, Algorithm::elos);
    const PlanResult a = plan(g, s, t, Algorithm::astar);
    CHECK(e.length_m <= 1.10 * a.length_m);
}

TEST_CASE("no-fly zones: avoided with a way round, crossed only as the sole way out", "[plan][nofly][thesis]") {
    // Figures 20-21: a non-strict zone (threat 50) on the direct line, its upper edge on the
    // line; open space round it.
    Grid g = Grid::make_2d(30, 20);
    for (int y = 10; y <= 14; ++y)
        for (int x = 12; x <= 15; ++x) g.set_no_fly({x, y, 0}, 50.0, false);
    const Cell s{3, 10, 0}, t{26, 10, 0};
    for (Algorithm a : kAll) {
        INFO(to_string(a));
        const PlanResult r = plan(g, s, t, a);
        REQUIRE(r.ok());
        CHECK(is_valid_grid_path(g, r.cells, s, t));
        CHECK_FALSE(crosses_threat(g, r.cells));
        CHECK(r.cost == Approx(r.length_m));
    }
    CHECK(plan(g, s, t, Algorithm::jps).algorithm == Algorithm::astar);
    CHECK(plan(g, s, t, Algorithm::theta).algorithm == Algorithm::astar);

    // Walls close the way round: the zone is the only way through.
    Grid c = g;
    for (int x = 0; x < 30; ++x)
        for (int y = 0; y < 20; ++y)
            if ((y < 10 || y > 14) && x >= 12 && x <= 15) c.set_blocked({x, y, 0}, true);
    for (Algorithm a : {Algorithm::astar, Algorithm::elos_complete}) {
        INFO(to_string(a));
        const PlanResult r = plan(c, s, t, a);
        REQUIRE(r.ok());
        CHECK(is_valid_grid_path(c, r.cells, s, t));
        CHECK(crosses_threat(c, r.cells));
        // Crossed straight: 4 zone cells entered, each adding its threat (CostTotal = dist + threat).
        CHECK(r.cost == Approx(r.length_m + 4 * 50.0));
    }
    // A* pays the threat only where it must: a cheap zone is crossed, an expensive one avoided.
    Grid cheap = Grid::make_2d(30, 20);
    for (int y = 10; y <= 14; ++y)
        for (int x = 12; x <= 15; ++x) cheap.set_no_fly({x, y, 0}, 0.01, false);
    CHECK(crosses_threat(cheap, plan(cheap, s, t, Algorithm::astar).cells));

    // Strict: the same zone blocked is never crossed; as the sole way it means no path.
    Grid strict = c;
    for (int y = 10; y <= 14; ++y)
        for (int x = 12; x <= 15; ++x) strict.set_no_fly({x, y, 0}, 0.0, true);
    for (Algorithm a : kAll) {
        INFO(to_string(a));
        const PlanResult r = plan(strict, s, t, a);
        CHECK_FALSE(r.ok());
        CHECK(r.cells.empty());
    }
    CHECK(plan(strict, s, t, Algorithm::astar).status == PlanStatus::no_path);
    CHECK(plan(strict, s, t, Algorithm::elos_complete).status == PlanStatus::no_path);
}

TEST_CASE("elos detects cycles and dead ends, honours the step limit", "[plan][elos]") {
    // A U-shaped pocket opening towards the start: the greedy walk enters it and cannot leave.
    Grid g = Grid::make_2d(30, 21);
    for (int y = 5; y <= 15; ++y) g.set_blocked({18, y, 0}, true);
    for (int x = 12; x <= 18; ++x) {
        g.set_blocked({x, 5, 0}, true);
        g.set_blocked({x, 15, 0}, true);
    }
    const Cell s{4, 10, 0}, t{26, 10, 0};
    PlanOptions one_way;
    one_way.elos_both_directions = false;
    const PlanResult r = plan(g, s, t, Algorithm::elos, one_way);
    CHECK(r.status == PlanStatus::cycle);
    CHECK(r.expanded < g.free_count());
    PlanOptions limited = one_way;
    limited.max_steps = 3;
    CHECK(plan(g, s, t, Algorithm::elos, limited).status == PlanStatus::step_limit);
    const PlanResult rc = plan(g, s, t, Algorithm::elos_complete, one_way);
    REQUIRE(rc.ok());
    CHECK(is_valid_grid_path(g, rc.cells, s, t));
    const PlanResult best = plan(g, s, t, Algorithm::astar);
    CHECK(rc.length_m <= 1.10 * best.length_m);

    // A start walled in on every side is a dead end; a complete planner reports no path.
    Grid d = Grid::make_2d(9, 9);
    for (int y = 3; y <= 5; ++y)
        for (int x = 3; x <= 5; ++x)
            if (x != 4 || y != 4) d.set_blocked({x, y, 0}, true);
    CHECK(plan(d, {4, 4, 0}, {8, 8, 0}, Algorithm::elos, one_way).status == PlanStatus::dead_end);
    CHECK(plan(d, {4, 4, 0}, {8, 8, 0}, Algorithm::elos_complete).status == PlanStatus::no_path);
    CHECK(plan(d, {4, 4, 0}, {8, 8, 0}, Algorithm::jps).status == PlanStatus::no_path);
    CHECK(plan(d, {4, 4, 0}, {8, 8, 0}, Algorithm::theta).status == PlanStatus::no_path);
    CHECK(plan(d, {3, 3, 0}, {8, 8, 0}, Algorithm::astar).status == PlanStatus::invalid_endpoint);
    for (Algorithm a : kAll) {  // start == goal: a one-cell path of length 0
        const PlanResult r = plan(d, {8, 8, 0}, {8, 8, 0}, a);
        INFO(to_string(a));
        REQUIRE(r.ok());
        CHECK(r.cells.size() == 1);
        CHECK(r.length_m == 0.0);
    }
    CHECK(plan(d, {0, 0, 0}, {9, 8, 0}, Algorithm::astar).status == PlanStatus::invalid_endpoint);
}

TEST_CASE("planners agree on an open grid and reuse their memory", "[plan]") {
    Grid g = Grid::make_2d(40, 30, 2.0);  // 2 m cells
    for (int y = 0; y < 25; ++y) g.set_blocked({20, y, 0}, true);
    auto astar = make_planner(Algorithm::astar);
    auto jps = make_planner(Algorithm::jps);
    auto theta = make_planner(Algorithm::theta);
    for (int k = 0; k < 5; ++k) {
        const Cell s{1 + k, 2, 0}, t{38, 3 + k, 0};
        const PlanResult a = astar->plan(g, s, t);
        const PlanResult j = jps->plan(g, s, t);
        const PlanResult th = theta->plan(g, s, t);
        REQUIRE(a.ok());
        REQUIRE(j.ok());
        REQUIRE(th.ok());
        CHECK(j.length_m == Approx(a.length_m).epsilon(1e-12));
        CHECK(is_valid_grid_path(g, j.cells, s, t));
        CHECK(th.length_m <= a.length_m + 1e-9);
        for (std::size_t i = 1; i < th.cells.size(); ++i) CHECK(line_of_sight(g, th.cells[i - 1], th.cells[i]));
    }
    PlanOptions smooth;
    smooth.smooth = true;
    const PlanResult sm = astar->plan(g, {1, 2, 0}, {38, 3, 0}, smooth);
    for (std::size_t i = 1; i < sm.turns.size(); ++i) CHECK(line_of_sight(g, sm.turns[i - 1], sm.turns[i]));
    CHECK(polyline_length_m(g, sm.turns) <= sm.length_m + 1e-9);
    const auto legs = plan_legs(*jps, g, {{1, 2, 0}, {38, 3, 0}, {30, 28, 0}, {21, 0, 0}});
    REQUIRE(legs.size() == 3);
    for (const PlanResult& leg : legs) CHECK(leg.ok());
    CHECK(legs[1].cells.front() == Cell{38, 3, 0});
    CHECK(legs[2].cells.back() == Cell{21, 0, 0});
    CHECK(parse_algorithm("elos-complete") == Algorithm::elos_complete);
    CHECK_THROWS_AS(parse_algorithm("dijkstra"), ohby::core::UsageError);
}
