// Bounded-memory decimation of point streams for drawing: min/max-preserving buckets.
#pragma once

#include <cstddef>
#include <initializer_list>
#include <vector>

namespace ohby::plot {

/// Keeps at most about `max_points` of a stream of points with `dims` coordinates each, in input
/// order. The stream is cut into buckets of `stride` consecutive points; of each bucket only the
/// first and last point and, in every coordinate, the point with the smallest and the largest
/// value are kept (at most 2 + 2 dims points). When the kept points exceed the limit, the stride
/// doubles and neighbouring buckets merge; since the extremes of a union are among the extremes of
/// its parts, every coordinate's overall minimum and maximum, the first and the last point are
/// always kept, however long the stream. Memory is O(max_points * dims), independent of the
/// stream length. NaN marks an absent coordinate: it is never an extreme, and a bucket's extreme
/// in that coordinate is its first non-NaN value.
class Decimator {
public:
    /// `max_points` is raised to 4 (2 + 2 dims) when smaller, so that a merge can always halve.
    Decimator(std::size_t dims, std::size_t max_points);

    /// Appends one point of dims() coordinates.
    void add(const double* p);
    void add(std::initializer_list<double> p) { add(p.begin()); }

    std::size_t dims() const { return dims_; }
    /// Points kept (closed buckets and the open one).
    std::size_t size() const;
    /// Points added.
    std::size_t seen() const { return seen_; }
    /// Points per bucket now.
    std::size_t stride() const { return stride_; }
    /// The kept points in input order, dims() values each, with their input indices.
    std::vector<double> points() const;
    std::vector<std::size_t> indices() const;

private:
    struct Slot {
        std::size_t index = 0;
        bool set = false;
    };
    void open_bucket(const double* p, std::size_t index);
    void update_open(const double* p, std::size_t index);
    void close_bucket(std::size_t next_index);
    void compact(std::size_t next_index);
    /// Unique indices of the open bucket's slots, ascending, with the coordinates.
    void open_points(std::vector<std::size_t>& idx, std::vector<double>& pts) const;

    std::size_t dims_, max_;
    std::size_t stride_ = 1;
    std::size_t seen_ = 0;
    std::vector<double> kept_;          ///< closed buckets' points, flat
    std::vector<std::size_t> kept_idx_;  ///< their input indices
    bool open_ = false;
    std::size_t open_bucket_ = 0;       ///< bucket number of the open bucket
    /// Open bucket: slot 0 first, 1 last, 2 + 2d min of coordinate d, 3 + 2d max of d.
    std::vector<Slot> slots_;
    std::vector<double> slot_pts_;      ///< coordinates of each slot, flat
};

}  // namespace ohby::plot
