// Occupancy grid (2D 8-connected or 3D 26-connected) with a threat-cost layer, for the planners.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace ohby::plan {

/// A grid cell in grid coordinates: column x, row y, layer z (z = 0 on a 2D grid).
struct Cell {
    int x = 0;  ///< column [cell]
    int y = 0;  ///< row [cell]
    int z = 0;  ///< layer [cell], 0 in 2D
    friend bool operator==(const Cell& a, const Cell& b) { return a.x == b.x && a.y == b.y && a.z == b.z; }
    friend bool operator!=(const Cell& a, const Cell& b) { return !(a == b); }
};

/// One neighbour move of the grid's connectivity.
struct Move {
    int dx = 0, dy = 0, dz = 0;  ///< step [cell]
    std::ptrdiff_t offset = 0;   ///< step as an offset of Grid::Index
    double cost = 0.0;           ///< geometric length of the step [m] (cells when cell size is 1)
    int order = 1;               ///< number of non-zero components: 1 straight, 2 or 3 diagonal
};

/// A 2D (8-neighbour) or 3D (26-neighbour) grid of free and blocked cells, plus a threat layer.
///
/// Moves never cut corners: a move is legal only when every cell of its bounding box is free
/// (2D: a diagonal needs both orthogonal neighbours free; 3D: the 2, 4 or 8 voxels of the move's
/// box, the rule the Moving AI 3D benchmarks assume). Cells outside the grid are blocked.
///
/// Threat layer (thesis 5.2.3): a strict no-fly cell is blocked; any other cell may carry a
/// threat >= 0 that is added to the cost of entering it, so CostTotal = dist + threat.
///
/// Planners address cells by `Index`, a linear index into an array padded by one blocked cell on
/// each side, so that neighbour enumeration needs no bounds checks. The legal-move bit mask of
/// every cell is kept up to date by every mutation, so planning reads it without recomputation.
class Grid {
public:
    using Index = std::uint32_t;

    Grid() = default;
    /// A free 2D grid of width x height cells of size cell_m [m].
    static Grid make_2d(int width, int height, double cell_m = 1.0);
    /// A free 3D grid; horizontal cell size cell_m [m], layer height layer_m [m].
    static Grid make_3d(int width, int height, int depth, double cell_m = 1.0, double layer_m = 1.0);

    int dims() const noexcept { return dims_; }      ///< 2 or 3 (0 for a default-constructed grid)
    int width() const noexcept { return w_; }        ///< cells along x
    int height() const noexcept { return h_; }       ///< cells along y
    int depth() const noexcept { return d_; }        ///< layers along z (1 in 2D)
    double cell_m() const noexcept { return cell_m_; }    ///< horizontal cell size [m]
    double layer_m() const noexcept { return layer_m_; }  ///< layer height [m]
    std::size_t cell_count() const noexcept { return std::size_t(w_) * h_ * d_; }

    bool contains(Cell c) const noexcept {
        return c.x >= 0 && c.y >= 0 && c.z >= 0 && c.x < w_ && c.y < h_ && c.z < d_;
    }
    /// True for a blocked cell or a cell outside the grid.
    bool blocked(Cell c) const noexcept { return !contains(c) || blocked_[index(c)] != 0; }
    /// Block or free one cell (throws core::UsageError outside the grid).
    void set_blocked(Cell c, bool is_blocked);
    /// Replace the whole occupancy: `cells` has cell_count() entries, x fastest, then y, then z;
    /// non-zero means blocked (throws core::UsageError on a size mismatch). Resets nothing else.
    void assign_blocked(const std::vector<std::uint8_t>& cells);
    /// Threat cost of entering cell c [m-equivalent]; 0 where no zone is set.
    double threat(Cell c) const;
    /// Set the threat of a non-strict no-fly cell (>= 0, finite; throws core::UsageError).
    void set_threat(Cell c, double threat);
    /// A no-fly cell (thesis 5.2.3): strict blocks it, otherwise `threat` is added to its cost.
    void set_no_fly(Cell c, double threat, bool strict);
    /// True when some cell carries a threat > 0 (uniform-cost planners then fall back to A*).
    bool has_threat() const noexcept { return threat_cells_ > 0; }
    /// Number of free cells.
    std::size_t free_count() const noexcept { return free_; }
    /// Changes on every mutation and differs between grids built or changed separately (copies
    /// share it): planners key per-grid precomputation on it.
    std::uint64_t revision() const noexcept { return revision_; }
    /// True when every axis has the same cell size (octile heuristics apply).
    bool isotropic() const noexcept { return dims_ == 2 || cell_m_ == layer_m_; }

    // ---- planner interface (padded indices) ----
    Index index(Cell c) const noexcept {
        return Index((c.x + 1) + pw_ * ((c.y + 1) + std::size_t(ph_) * (c.z + pz_)));
    }
    Cell cell(Index i) const noexcept {
        const int x = int(i % pw_);
        const int r = int(i / pw_);
        return Cell{x - 1, r % ph_ - 1, r / ph_ - pz_};
    }
    std::size_t index_count() const noexcept { return blocked_.size(); }  ///< size of Index arrays
    bool blocked_at(Index i) const noexcept { return blocked_[i] != 0; }
    const std::uint8_t* blocked_data() const noexcept { return blocked_.data(); }
    float threat_at(Index i) const noexcept { return threat_.empty() ? 0.0f : threat_[i]; }
    const float* threat_data() const noexcept { return threat_.empty() ? nullptr : threat_.data(); }
    /// Bit d set when Move d is legal from cell i (no corner cutting); 0 for a blocked cell.
    std::uint32_t moves_from(Index i) const noexcept { return masks_[i]; }
    int move_count() const noexcept { return int(moves_.size()); }  ///< 8 or 26
    const Move& move(int d) const noexcept { return moves_[std::size_t(d)]; }
    /// Direction number of a unit step, or -1 when (dx,dy,dz) is not a move of this grid.
    int direction(int dx, int dy, int dz) const noexcept;
    /// Index offsets along x, y, z.
    std::ptrdiff_t stride(int axis) const noexcept { return axis == 0 ? 1 : axis == 1 ? pw_ : std::ptrdiff_t(pw_) * ph_; }
    /// Geometric distance between two cell centres [m].
    double euclidean_m(Cell a, Cell b) const noexcept;
    /// Shortest 8/26-connected distance in free space [m] (octile; Euclidean when anisotropic):
    /// an admissible, consistent A* heuristic.
    double octile_m(Cell a, Cell b) const noexcept;

private:
    void init(int dims, int w, int h, int d, double cell_m, double layer_m);
    void update_masks_around(Cell c);
    std::uint32_t compute_mask(Index i) const noexcept;

    int dims_ = 0, w_ = 0, h_ = 0, d_ = 0;
    int pw_ = 0, ph_ = 0, pd_ = 0, pz_ = 0;
    double cell_m_ = 1.0, layer_m_ = 1.0;
    std::vector<std::uint8_t> blocked_;   ///< padded; border cells blocked
    std::vector<float> threat_;           ///< padded; empty until a threat is set
    std::vector<std::uint32_t> masks_;    ///< padded legal-move masks
    std::vector<Move> moves_;
    /// For move d, the index offsets of its bounding-box cells other than the origin.
    std::vector<std::vector<std::ptrdiff_t>> box_;
    std::size_t threat_cells_ = 0;
    std::size_t free_ = 0;
    std::uint64_t revision_ = 0;
    void touch() noexcept;  ///< new revision_
};

}  // namespace ohby::plan
