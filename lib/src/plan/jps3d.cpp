// Jump point search on the 3D 26-connected grid without corner cutting (bounding-box rule).
//
// Canonical-ordering JPS (Harabor & Grastien 2011 generalised as in Sturtevant & Rabin 2016,
// "Canonical orderings on grids", and Mukherjee et al. 2022, "3D JPS"): a node reached by the
// unit move d (every component -1, 0 or +1) has as natural successors the sub-moves of d (the
// moves whose non-zero components are a subset of d's, with d's signs: 7 for a 3D diagonal, 3 for
// a planar diagonal, 1 for a straight move). Any other legal move e from n is a forced successor
// unless the cell m = n + e is reached from the previous cell p = n - d, inside the 3x3x3 cube
// around n and without visiting n, by a path that is
//   - strictly shorter than p -> n -> m, or
//   - of equal length and canonically preferred: its sequence of move orders (3 for a cube
//     diagonal, 2 planar, 1 straight) is lexicographically greater than (order d, order e),
//     i.e. it takes its diagonals earlier.
// Every move of that path obeys the bounding-box rule. In 2D this rule reproduces the forced
// neighbours of jps.cpp; in 3D the forced set depends only on the occupancy of the 26 cells
// around n, so it is computed once per (d, occupancy) and cached by the search (across queries
// and grids). A jump along d stops at the goal, at a cell with a forced successor, or at a cell
// from which a jump along a proper sub-move of d stops (recursively, at most three levels).
// Straight and planar diagonal jumps read per-grid tables (JPS+ style, rebuilt when
// Grid::revision changes; 36 bytes per cell in 3D, 16 in 2D, used up to 256 MiB: about 7 M
// cells in 3D), so only a cube-diagonal jump scans, with O(1) checks per step.
//
// Uniform cost and isotropic cells only (the tie rule assumes the costs 1, sqrt 2, sqrt 3);
// jps.cpp runs A* otherwise. Optimality is checked against A* on the Moving AI Simple.3dmap
// scenarios and on random cluttered grids (tests/unit/plan/test_jps3d.cpp).
#include <array>
#include <cmath>
#include <cstdlib>
#include <unordered_map>

#include "search_space.hpp"

namespace ohby::plan::detail {

namespace {

constexpr Grid::Index kNone = 0xffffffffu;
constexpr std::uint32_t kAll26 = (std::uint32_t(1) << 26) - 1;
constexpr std::size_t kMaxTableBytes = std::size_t(256) << 20;  ///< jump tables per planner

/// Cube cell id of a relative offset in {-1,0,1}^3; the centre is 13.
constexpr int cube_id(int x, int y, int z) { return (x + 1) + 3 * (y + 1) + 9 * (z + 1); }

int sgn(int v) { return (v > 0) - (v < 0); }

}  // namespace

struct Jps3dSearch::Impl {
    // ---- per-grid tables (rebuilt when the grid's strides change) ----
    const Grid* grid = nullptr;
    const std::uint8_t* blk = nullptr;
    std::ptrdiff_t sx = 0, sy = 0, sz = 0;
    std::array<std::ptrdiff_t, 27> cube_off{};  ///< index offset of each cube cell from the centre

    // ---- direction tables (grid independent except the offsets) ----
    std::array<int, 26> order{};
    std::array<int, 26> ddx{}, ddy{}, ddz{};
    std::array<std::ptrdiff_t, 26> off{};
    std::array<double, 26> cost{};
    std::array<std::uint32_t, 26> natural{};       ///< sub-moves of d, including d
    std::array<std::array<int, 6>, 26> sub{};      ///< proper sub-moves of d
    std::array<int, 26> nsub{};
    std::array<int, 27> dir_of_cube{};             ///< direction number of a cube offset (-1 centre)
    std::array<std::uint32_t, 26> forced_free{};   ///< forced set with every cube cell free

    int nm = 26;                                   ///< moves of the grid: 8 (2D) or 26 (3D)
    std::uint32_t all_moves = kAll26;              ///< mask with every move legal
    std::unordered_map<std::uint32_t, std::uint32_t> forced_cache;  ///< key (d << 27) | occupancy

    std::array<int, 26> slot{};                   ///< jump table of a straight or planar move, else -1
    std::array<std::vector<std::uint16_t>, 18> runs;
    std::uint64_t runs_revision = 0;
    bool use_runs = false;

    Grid::Index goal = 0;
    SearchSpace* ss = nullptr;
    Cell goal_cell;

    void bind(const Grid& g) {
        const bool same = grid == &g && blk == g.blocked_data() && sx == g.stride(0) && sy == g.stride(1) &&
                          sz == g.stride(2) && nm == g.move_count();
        grid = &g;
        if (same) {
            if (runs_revision != g.revision()) build_runs(g);
            return;
        }
        blk = g.blocked_data();
        sx = g.stride(0);
        sy = g.stride(1);
        sz = g.stride(2);
        nm = g.move_count();
        all_moves = (std::uint32_t(1) << nm) - 1;
        cube_off.fill(0);
        const int zr = g.dims() == 3 ? 1 : 0;  // a 2D grid uses the z = 0 square of the cube
        for (int z = -zr; z <= zr; ++z)
            for (int y = -1; y <= 1; ++y)
                for (int x = -1; x <= 1; ++x) cube_off[std::size_t(cube_id(x, y, z))] = x * sx + y * sy + z * sz;
        dir_of_cube.fill(-1);
        for (int d = 0; d < nm; ++d) {
            const Move& mv = g.move(d);
            ddx[std::size_t(d)] = mv.dx;
            ddy[std::size_t(d)] = mv.dy;
            ddz[std::size_t(d)] = mv.dz;
            order[std::size_t(d)] = mv.order;
            off[std::size_t(d)] = mv.offset;
            cost[std::size_t(d)] = mv.cost;
            dir_of_cube[std::size_t(cube_id(mv.dx, mv.dy, mv.dz))] = d;
        }
        for (int d = 0; d < nm; ++d) {
            natural[std::size_t(d)] = 0;
            nsub[std::size_t(d)] = 0;
            for (int e = 0; e < nm; ++e) {
                const auto is_sub = [](int ec, int dc) { return ec == 0 || ec == dc; };
                if (is_sub(ddx[std::size_t(e)], ddx[std::size_t(d)]) && is_sub(ddy[std::size_t(e)], ddy[std::size_t(d)]) &&
                    is_sub(ddz[std::size_t(e)], ddz[std::size_t(d)])) {
                    natural[std::size_t(d)] |= std::uint32_t(1) << e;
                    if (e != d) sub[std::size_t(d)][std::size_t(nsub[std::size_t(d)]++)] = e;
                }
            }
        }
        forced_cache.clear();
        for (int d = 0; d < nm; ++d) forced_free[std::size_t(d)] = compute_forced(d, 0);
        build_runs(g);
    }

    // ---- forced successors from the local occupancy (see the file comment) ----

    /// True when the move a -> b between cube cells (offsets in {-1,0,1}^3, adjacent) is legal:
    /// every cell of its bounding box is free. occ bit c is set for a blocked cube cell c.
    static bool legal(std::uint32_t occ, int ax, int ay, int az, int bx, int by, int bz) {
        for (int z = std::min(az, bz); z <= std::max(az, bz); ++z)
            for (int y = std::min(ay, by); y <= std::max(ay, by); ++y)
                for (int x = std::min(ax, bx); x <= std::max(ax, bx); ++x)
                    if (occ >> cube_id(x, y, z) & 1u) return false;
        return true;
    }

    struct Best {
        double len = 1e300;
        int orders[3] = {0, 0, 0};
        int count = 0;
    };

    static bool better(double len, const int* ord, int cnt, const Best& b) {
        if (len < b.len - 1e-9) return true;
        if (len > b.len + 1e-9) return false;
        for (int k = 0; k < 3; ++k) {
            const int x = k < cnt ? ord[k] : 0, y = k < b.count ? b.orders[k] : 0;
            if (x != y) return x > y;
        }
        return false;
    }

    /// Every path of at most three moves from the cube cell (x,y,z) inside the cube, not visiting
    /// the centre, bounded by max_len: the best (length, canonical preference) to each cell.
    void dfs(std::uint32_t occ, int x, int y, int z, double len, int* ord, int cnt, double max_len,
             std::array<Best, 27>& best, std::uint32_t visited) const {
        if (cnt == 3) return;
        for (int e = 0; e < nm; ++e) {
            const int nx = x + ddx[std::size_t(e)], ny = y + ddy[std::size_t(e)], nz = z + ddz[std::size_t(e)];
            if (nx < -1 || nx > 1 || ny < -1 || ny > 1 || nz < -1 || nz > 1) continue;
            const int id = cube_id(nx, ny, nz);
            if (id == 13 || (visited >> id & 1u) || (occ >> id & 1u)) continue;
            const double nl = len + std::sqrt(double(order[std::size_t(e)]));
            if (nl > max_len + 1e-9) continue;
            if (!legal(occ, x, y, z, nx, ny, nz)) continue;
            ord[cnt] = order[std::size_t(e)];
            if (better(nl, ord, cnt + 1, best[std::size_t(id)])) {
                Best& b = best[std::size_t(id)];
                b.len = nl;
                b.count = cnt + 1;
                for (int k = 0; k < 3; ++k) b.orders[k] = k <= cnt ? ord[k] : 0;
            }
            dfs(occ, nx, ny, nz, nl, ord, cnt + 1, max_len, best, visited | (std::uint32_t(1) << id));
        }
    }

    /// Forced successors of a cell reached by move d, given the occupancy of its cube (bit c set
    /// when cube cell c is blocked; the centre is free). Only legal moves are returned.
    std::uint32_t compute_forced(int d, std::uint32_t occ) const {
        const int px = -ddx[std::size_t(d)], py = -ddy[std::size_t(d)], pz = -ddz[std::size_t(d)];
        std::array<Best, 27> best{};
        int ord[3] = {0, 0, 0};
        dfs(occ, px, py, pz, 0.0, ord, 0, 2.0 * std::sqrt(3.0), best,
            std::uint32_t(1) << cube_id(px, py, pz));
        std::uint32_t forced = 0;
        for (int e = 0; e < nm; ++e) {
            if (natural[std::size_t(d)] >> e & 1u) continue;
            const int ex = ddx[std::size_t(e)], ey = ddy[std::size_t(e)], ez = ddz[std::size_t(e)];
            if ((occ >> cube_id(ex, ey, ez) & 1u) || !legal(occ, 0, 0, 0, ex, ey, ez)) continue;
            if (ex == px && ey == py && ez == pz) continue;  // back to the previous cell
            const int via[2] = {order[std::size_t(d)], order[std::size_t(e)]};
            const double via_len = std::sqrt(double(via[0])) + std::sqrt(double(via[1]));
            const Best& b = best[std::size_t(cube_id(ex, ey, ez))];
            // Pruned when the alternative beats (or, at equal length, is preferred to) p->n->m.
            Best v;
            v.len = via_len;
            v.count = 2;
            v.orders[0] = via[0];
            v.orders[1] = via[1];
            const bool pruned = b.count > 0 && better(b.len, b.orders, b.count, v);
            if (!pruned) forced |= std::uint32_t(1) << e;
        }
        return forced;
    }

    /// Forced successors of cell i reached by move d.
    std::uint32_t forced_at(Grid::Index i, int d) {
        const std::uint32_t mask = grid->moves_from(i);
        if (mask == all_moves) return forced_free[std::size_t(d)];
        std::uint32_t occ = 0;
        const int c0 = nm == 26 ? 0 : 9, c1 = nm == 26 ? 27 : 18;  // 2D: the z = 0 square only
        for (int c = c0; c < c1; ++c)
            if (c != 13 && blk[std::ptrdiff_t(i) + cube_off[std::size_t(c)]]) occ |= std::uint32_t(1) << c;
        const std::uint32_t key = (std::uint32_t(d) << 27) | occ;
        const auto it = forced_cache.find(key);
        if (it != forced_cache.end()) return it->second;
        const std::uint32_t f = compute_forced(d, occ);
        forced_cache.emplace(key, f);
        return f;
    }

    // ---- jumping ----

    /// Jump from n = (x,y,z) along d; returns the jump point or kNone.
    Grid::Index jump(Grid::Index n, int x, int y, int z, int d) {
        const int dx = ddx[std::size_t(d)], dy = ddy[std::size_t(d)], dz = ddz[std::size_t(d)];
        const std::ptrdiff_t o = off[std::size_t(d)];
        if (order[std::size_t(d)] == 1 && use_runs) {
            // Straight: the run table gives the free steps and whether a forced cell ends them.
            const std::uint16_t v = runs[std::size_t(slot[std::size_t(d)])][n];
            const int k = v >> 1;
            int t = -1;  // steps to the goal when it lies on the ray
            if (dx != 0) {
                if (y == goal_cell.y && z == goal_cell.z) t = (goal_cell.x - x) * dx;
            } else if (dy != 0) {
                if (x == goal_cell.x && z == goal_cell.z) t = (goal_cell.y - y) * dy;
            } else if (x == goal_cell.x && y == goal_cell.y) {
                t = (goal_cell.z - z) * dz;
            }
            if (t >= 1 && t <= k) return goal;
            return (v & 1u) ? Grid::Index(std::ptrdiff_t(n) + k * o) : kNone;
        }
        if (order[std::size_t(d)] == 2 && use_runs) {
            // Planar diagonal: the table ends the run where a forced cell or a straight jump point
            // is met; the goal stops it (conservatively) at the first step from which a straight
            // sub-jump could reach it: the step where it shares a coordinate with the goal.
            const std::uint16_t v = runs[std::size_t(slot[std::size_t(d)])][n];
            const int k = v >> 1;
            int t1 = -1, t2 = -1;  // steps to the goal's coordinate on the two moving axes
            bool plane;
            if (dz == 0) {
                plane = z == goal_cell.z;
                t1 = (goal_cell.x - x) * dx;
                t2 = (goal_cell.y - y) * dy;
            } else if (dy == 0) {
                plane = y == goal_cell.y;
                t1 = (goal_cell.x - x) * dx;
                t2 = (goal_cell.z - z) * dz;
            } else {
                plane = x == goal_cell.x;
                t1 = (goal_cell.y - y) * dy;
                t2 = (goal_cell.z - z) * dz;
            }
            int t = -1;
            if (plane) {
                if (t1 >= 1 && t2 >= t1) t = t1;
                if (t2 >= 1 && t1 >= t2) t = t2;
            }
            if (t >= 1 && t <= k) return Grid::Index(std::ptrdiff_t(n) + t * o);
            return (v & 1u) ? Grid::Index(std::ptrdiff_t(n) + k * o) : kNone;
        }
        const std::uint32_t bit = std::uint32_t(1) << d;
        const int ns = nsub[std::size_t(d)];
        for (;;) {
            if (!(grid->moves_from(n) & bit)) return kNone;
            const Grid::Index m = Grid::Index(std::ptrdiff_t(n) + o);
            x += dx;
            y += dy;
            z += dz;
            if (m == goal) return m;
            if (forced_at(m, d) & grid->moves_from(m)) return m;
            for (int k = 0; k < ns; ++k)
                if (jump(m, x, y, z, sub[std::size_t(d)][std::size_t(k)]) != kNone) return m;
            n = m;
        }
    }

    /// Jump tables of the straight and planar diagonal moves (JPS+, Harabor & Grastien 2012,
    /// without the goal): entry = 2 k + f, k free steps from the cell, f = 1 when the k-th cell
    /// is a jump point (a forced successor; for a diagonal, also a straight sub-jump that finds
    /// one), 0 when the run ends at an obstacle. Straight tables are built first.
    void build_runs(const Grid& g) {
        runs_revision = g.revision();
        const std::size_t n = g.index_count();
        int slots = 0;
        for (int d = 0; d < nm; ++d) slot[std::size_t(d)] = order[std::size_t(d)] <= 2 ? slots++ : -1;
        // Tables only while they fit in kMaxTableBytes (a larger grid scans every jump instead).
        use_runs = std::max({g.width(), g.height(), g.depth()}) < 32000 &&
                   n * std::size_t(slots) * sizeof(std::uint16_t) <= kMaxTableBytes;
        if (!use_runs) {
            for (auto& r : runs) std::vector<std::uint16_t>().swap(r);
            return;
        }
        for (int ord = 1; ord <= 2; ++ord)
            for (int d = 0; d < nm; ++d) {
                if (order[std::size_t(d)] != ord) continue;
                std::vector<std::uint16_t>& r = runs[std::size_t(slot[std::size_t(d)])];
                r.assign(n, 0);
                const std::uint32_t bit = std::uint32_t(1) << d;
                const std::ptrdiff_t o = off[std::size_t(d)];
                const std::vector<std::uint16_t>* s0 = ord == 2 ? &runs[std::size_t(slot[std::size_t(sub[std::size_t(d)][0])])] : nullptr;
                const std::vector<std::uint16_t>* s1 = ord == 2 ? &runs[std::size_t(slot[std::size_t(sub[std::size_t(d)][1])])] : nullptr;
                auto one = [&](std::size_t i) {
                    if (!(g.moves_from(Grid::Index(i)) & bit)) return;
                    const Grid::Index m = Grid::Index(std::ptrdiff_t(i) + o);
                    bool stop = (forced_at(m, d) & g.moves_from(m)) != 0;
                    if (s0 && (((*s0)[m] & 1u) || ((*s1)[m] & 1u))) stop = true;
                    r[i] = stop ? std::uint16_t(3) : std::uint16_t(r[m] + 2);
                };
                if (o > 0)
                    for (std::size_t i = n; i-- > 0;) one(i);
                else
                    for (std::size_t i = 0; i < n; ++i) one(i);
            }
    }

    void push_successor(Grid::Index from, double g, int d, Grid::Index to) {
        if (to == kNone || ss->closed(to)) return;
        const Cell a = grid->cell(from), c = grid->cell(to);
        const int steps = std::max({std::abs(c.x - a.x), std::abs(c.y - a.y), std::abs(c.z - a.z)});
        const double ng = g + steps * cost[std::size_t(d)];
        if (ng < ss->g(to)) {
            ss->set(to, ng, from);
            ss->push(ng + grid->octile_m(c, goal_cell), ng, to);
        }
    }

    bool search(const Grid& g, SearchSpace& space, Grid::Index goal_index, std::size_t& expanded) {
        bind(g);
        goal = goal_index;
        goal_cell = g.cell(goal_index);
        ss = &space;
        while (!space.empty()) {
            const HeapItem it = space.pop();
            if (space.closed(it.i)) continue;
            const double gi = space.g(it.i);
            space.close(it.i);
            ++expanded;
            if (it.i == goal) return true;
            const Grid::Index n = it.i;
            const Grid::Index p = space.parent(n);
            const Cell cn = g.cell(n);
            std::uint32_t succ;
            int d = -1;
            if (p == n) {
                succ = g.moves_from(n);
            } else {
                const Cell cp = g.cell(p);
                d = dir_of_cube[std::size_t(cube_id(sgn(cn.x - cp.x), sgn(cn.y - cp.y), sgn(cn.z - cp.z)))];
                succ = (natural[std::size_t(d)] | forced_at(n, d)) & g.moves_from(n);
            }
            while (succ) {
                const int e = __builtin_ctz(succ);
                succ &= succ - 1;
                push_successor(n, gi, e, jump(n, cn.x, cn.y, cn.z, e));
            }
        }
        return false;
    }
};

struct JumpGenerator::Impl {
    Jps3dSearch::Impl jps;
};

JumpGenerator::JumpGenerator() : impl_(std::make_unique<Impl>()) {}
JumpGenerator::~JumpGenerator() = default;

void JumpGenerator::bind(const Grid& grid, Grid::Index goal) {
    impl_->jps.bind(grid);
    impl_->jps.goal = goal;
    impl_->jps.goal_cell = grid.cell(goal);
}

void JumpGenerator::successors(Grid::Index n, int dir, std::vector<JumpSuccessor>& out) {
    Jps3dSearch::Impl& j = impl_->jps;
    out.clear();
    std::uint32_t succ = j.grid->moves_from(n);
    if (dir >= 0) succ &= j.natural[std::size_t(dir)] | j.forced_at(n, dir);
    const Cell c = j.grid->cell(n);
    while (succ) {
        const int e = __builtin_ctz(succ);
        succ &= succ - 1;
        const Grid::Index m = j.jump(n, c.x, c.y, c.z, e);
        if (m != kNone) out.push_back(JumpSuccessor{m, e});
    }
}

Jps3dSearch::Jps3dSearch() : impl_(std::make_unique<Impl>()) {}
Jps3dSearch::~Jps3dSearch() = default;

bool Jps3dSearch::search(const Grid& grid, SearchSpace& ss, Grid::Index goal, std::size_t& expanded) {
    return impl_->search(grid, ss, goal, expanded);
}

}  // namespace ohby::plan::detail
