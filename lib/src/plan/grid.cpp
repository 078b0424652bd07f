// Occupancy grid with threat layer: padded storage, move tables and legal-move masks.
#include "ohby/plan/grid.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <string>

#include "ohby/core/error.hpp"

namespace ohby::plan {

namespace {

std::string cell_str(Cell c) {
    return "(" + std::to_string(c.x) + "," + std::to_string(c.y) + "," + std::to_string(c.z) + ")";
}

std::atomic<std::uint64_t> g_revision{0};

}  // namespace

void Grid::touch() noexcept { revision_ = ++g_revision; }

Grid Grid::make_2d(int width, int height, double cell_m) {
    Grid g;
    g.init(2, width, height, 1, cell_m, cell_m);
    return g;
}

Grid Grid::make_3d(int width, int height, int depth, double cell_m, double layer_m) {
    Grid g;
    g.init(3, width, height, depth, cell_m, layer_m);
    return g;
}

void Grid::init(int dims, int w, int h, int d, double cell_m, double layer_m) {
    if (w <= 0 || h <= 0 || d <= 0)
        throw core::UsageError("grid size " + std::to_string(w) + "x" + std::to_string(h) + "x" +
                               std::to_string(d) + ": every side must be at least one cell");
    if (!(cell_m > 0.0) || !std::isfinite(cell_m) || !(layer_m > 0.0) || !std::isfinite(layer_m))
        throw core::UsageError("grid cell size " + std::to_string(cell_m) + " m, layer " +
                               std::to_string(layer_m) + " m: must be positive");
    pz_ = dims == 3 ? 1 : 0;
    const double padded = double(w + 2) * double(h + 2) * double(d + 2 * pz_);
    if (padded > 4.0e9)
        throw core::UsageError("grid of " + std::to_string(padded) + " cells is too large");
    dims_ = dims;
    w_ = w;
    h_ = h;
    d_ = d;
    pw_ = w + 2;
    ph_ = h + 2;
    pd_ = d + 2 * pz_;
    cell_m_ = cell_m;
    layer_m_ = layer_m;
    const std::size_t n = std::size_t(pw_) * ph_ * pd_;
    touch();
    blocked_.assign(n, 1);
    threat_.clear();
    threat_cells_ = 0;
    masks_.assign(n, 0);
    moves_.clear();
    box_.clear();
    // Straight moves first, then diagonals of increasing order (the planners rely on no order).
    for (int order = 1; order <= dims; ++order)
        for (int dz = dims == 3 ? -1 : 0; dz <= (dims == 3 ? 1 : 0); ++dz)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    if (std::abs(dx) + std::abs(dy) + std::abs(dz) != order) continue;
                    Move m;
                    m.dx = dx;
                    m.dy = dy;
                    m.dz = dz;
                    m.order = order;
                    m.offset = dx + std::ptrdiff_t(pw_) * (dy + std::ptrdiff_t(ph_) * dz);
                    const double ex = dx * cell_m, ey = dy * cell_m, ez = dz * layer_m;
                    m.cost = std::sqrt(ex * ex + ey * ey + ez * ez);
                    moves_.push_back(m);
                    // Bounding box of the move: every combination of the non-zero components.
                    std::vector<std::ptrdiff_t> box;
                    for (int bz = std::min(0, dz); bz <= std::max(0, dz); ++bz)
                        for (int by = std::min(0, dy); by <= std::max(0, dy); ++by)
                            for (int bx = std::min(0, dx); bx <= std::max(0, dx); ++bx)
                                if (bx != 0 || by != 0 || bz != 0)
                                    box.push_back(bx + std::ptrdiff_t(pw_) * (by + std::ptrdiff_t(ph_) * bz));
                    box_.push_back(std::move(box));
                }
    for (int z = 0; z < d; ++z)
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) blocked_[index(Cell{x, y, z})] = 0;
    free_ = cell_count();
    for (int z = 0; z < d; ++z)
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const Index i = index(Cell{x, y, z});
                masks_[i] = compute_mask(i);
            }
}

std::uint32_t Grid::compute_mask(Index i) const noexcept {
    if (blocked_[i]) return 0;
    std::uint32_t mask = 0;
    for (std::size_t d = 0; d < moves_.size(); ++d) {
        bool ok = true;
        for (std::ptrdiff_t off : box_[d])
            if (blocked_[std::size_t(std::ptrdiff_t(i) + off)]) {
                ok = false;
                break;
            }
        if (ok) mask |= std::uint32_t(1) << d;
    }
    return mask;
}

void Grid::update_masks_around(Cell c) {
    const int r = 1;
    for (int dz = dims_ == 3 ? -r : 0; dz <= (dims_ == 3 ? r : 0); ++dz)
        for (int dy = -r; dy <= r; ++dy)
            for (int dx = -r; dx <= r; ++dx) {
                const Cell n{c.x + dx, c.y + dy, c.z + dz};
                if (contains(n)) masks_[index(n)] = compute_mask(index(n));
            }
}

void Grid::set_blocked(Cell c, bool is_blocked) {
    if (!contains(c)) throw core::UsageError("cell " + cell_str(c) + " is outside the grid");
    auto& b = blocked_[index(c)];
    if ((b != 0) == is_blocked) return;
    b = is_blocked ? 1 : 0;
    touch();
    free_ = is_blocked ? free_ - 1 : free_ + 1;
    update_masks_around(c);
}

void Grid::assign_blocked(const std::vector<std::uint8_t>& cells) {
    if (cells.size() != cell_count())
        throw core::UsageError("occupancy of " + std::to_string(cells.size()) + " cells for a grid of " +
                               std::to_string(cell_count()));
    std::size_t k = 0;
    touch();
    free_ = 0;
    for (int z = 0; z < d_; ++z)
        for (int y = 0; y < h_; ++y)
            for (int x = 0; x < w_; ++x, ++k) {
                blocked_[index(Cell{x, y, z})] = cells[k] ? 1 : 0;
                if (!cells[k]) ++free_;
            }
    for (int z = 0; z < d_; ++z)
        for (int y = 0; y < h_; ++y)
            for (int x = 0; x < w_; ++x) {
                const Index i = index(Cell{x, y, z});
                masks_[i] = compute_mask(i);
            }
}

double Grid::threat(Cell c) const {
    if (!contains(c)) throw core::UsageError("cell " + cell_str(c) + " is outside the grid");
    return threat_at(index(c));
}

void Grid::set_threat(Cell c, double threat) {
    if (!contains(c)) throw core::UsageError("cell " + cell_str(c) + " is outside the grid");
    if (!(threat >= 0.0) || !std::isfinite(threat))
        throw core::UsageError("threat " + std::to_string(threat) + " at cell " + cell_str(c) +
                               ": must be finite and >= 0");
    if (threat_.empty()) {
        if (threat == 0.0) return;
        threat_.assign(blocked_.size(), 0.0f);
    }
    float& t = threat_[index(c)];
    touch();
    if (t > 0.0f) --threat_cells_;
    t = float(threat);
    if (t > 0.0f) ++threat_cells_;
}

void Grid::set_no_fly(Cell c, double threat, bool strict) {
    if (strict)
        set_blocked(c, true);
    else
        set_threat(c, threat);
}

int Grid::direction(int dx, int dy, int dz) const noexcept {
    for (std::size_t d = 0; d < moves_.size(); ++d)
        if (moves_[d].dx == dx && moves_[d].dy == dy && moves_[d].dz == dz) return int(d);
    return -1;
}

double Grid::euclidean_m(Cell a, Cell b) const noexcept {
    const double ex = (a.x - b.x) * cell_m_, ey = (a.y - b.y) * cell_m_, ez = (a.z - b.z) * layer_m_;
    return std::sqrt(ex * ex + ey * ey + ez * ez);
}

double Grid::octile_m(Cell a, Cell b) const noexcept {
    if (!isotropic()) return euclidean_m(a, b);
    int d[3] = {std::abs(a.x - b.x), std::abs(a.y - b.y), std::abs(a.z - b.z)};
    if (d[0] < d[1]) std::swap(d[0], d[1]);
    if (d[1] < d[2]) std::swap(d[1], d[2]);
    if (d[0] < d[1]) std::swap(d[0], d[1]);
    constexpr double s2 = 1.41421356237309504880, s3 = 1.73205080756887729353;
    return cell_m_ * (d[0] + (s2 - 1.0) * d[1] + (s3 - s2) * d[2]);
}

}  // namespace ohby::plan
