#pragma once
// What the grid builder produces, independent of the triangle kernel: the
// cell layout and the cell contents in the compact form of Lagae & Dutré 2008,
// "Compact, fast and robust grids for ray tracing": one offset per cell (plus
// one) into a single array of references, filled in two passes (count, prefix
// sum, fill), never a container per cell.
//
// Storage choice: the triangles are duplicated in cell order next to their
// mesh indices, so each cell is one contiguous TriangleRange and the grid uses
// the same leaf loop as every other structure. A reference then costs
// 4 + 36 bytes instead of 4 (plus 36 per triangle once), but a cell's
// triangles are read sequentially instead of gathered from all over memory.
#include <array>
#include <cstdint>
#include <vector>

#include "accels/core/aabb.h"
#include "accels/core/mesh.h"
#include "accels/kernels/triangle_range.h"
#include "accels/spec.h"

namespace raybench {

enum class GridInsert {
    sat,   ///< a triangle goes into the cells it overlaps (exact separating-axis test)
    bbox,  ///< ... into every cell its bounding box overlaps (cheaper, more references)
};

struct GridParams {
    long res = 0;  ///< cells along the longest axis; 0 = Cleary's density rule
    double lambda = 4;
    GridInsert insert = GridInsert::sat;
};

/// `res`, `lambda`, `insert` and `kernel`, for the registry.
std::vector<ParamInfo> grid_param_info();
GridParams grid_params(const Spec& spec);

/// The most cells a grid may have: 2^28 offsets are 1 GiB already.
inline constexpr std::uint64_t max_grid_cells = std::uint64_t(1) << 28;

/// The most triangle references a grid may hold: 2^27 of them take 5 GiB (an
/// index and a copy of the triangle each). A grid that would need more (many
/// large or coincident triangles in fine cells) is refused as soon as its
/// count passes this, instead of exhausting memory.
inline constexpr std::uint64_t max_grid_references = std::uint64_t(1) << 27;

/// Axis-aligned cells of equal size tiling `bounds`: cell (x, y, z) spans
/// `bounds.lo + (x, y, z) * cell_size` to the next multiple. An axis of zero
/// extent has one cell of zero size (and `inv_cell_size` 0 there, so every
/// point maps to that cell).
struct GridLayout {
    AABB bounds;
    std::array<std::uint32_t, 3> cells{1, 1, 1};
    Vec3f cell_size, inv_cell_size;

    std::uint64_t cell_count() const { return std::uint64_t(cells[0]) * cells[1] * cells[2]; }
    std::uint32_t index(std::uint32_t x, std::uint32_t y, std::uint32_t z) const {
        return (z * cells[1] + y) * cells[0] + x;
    }
};

/// Chooses the cell counts for `triangles` triangles in `bounds`. Throws
/// SpecError when the grid would exceed `max_grid_cells`.
GridLayout grid_layout(const AABB& bounds, std::size_t triangles, const GridParams& params);

/// With res=auto, the most references a triangle may make on average: where
/// more would, the grid has fewer cells (see build_grid_cells).
inline constexpr double max_auto_references_per_triangle = 16;

/// The references triangles `ids` make in `layout`, found without visiting a
/// cell: with insert=bbox exactly (each triangle's cell range), with sat a
/// lower bound (a triangle meets at least its projected area over a cell
/// face's area of cells). So coincident or large triangles in fine cells,
/// which would take minutes to count, are refused or coarsened at once.
double least_grid_references(const Mesh& mesh, const std::vector<std::uint32_t>& ids, const GridLayout& layout,
                             GridInsert insert);

struct GridCells {
    GridLayout layout;
    std::vector<std::uint32_t> offsets;  ///< cell c holds references [offsets[c], offsets[c + 1])
    std::vector<std::uint32_t> prims;    ///< mesh index of each reference, in cell order
    std::vector<Triangle> tris;          ///< the triangle of each reference
    std::size_t hittable = 0, degenerate = 0;

    TriangleRange cell(std::uint32_t c) const {
        return {tris.data() + offsets[c], prims.data() + offsets[c], offsets[c + 1] - offsets[c]};
    }
};

/// Builds the cells over the hittable triangles of `mesh` (degenerate ones
/// are counted and left out). With res=auto, halves lambda until the
/// triangles make at most max_auto_references_per_triangle references each
/// on average. Throws SpecError for a grid that exceeds the cell or the
/// reference limit, or whose references the memory available cannot hold.
GridCells build_grid_cells(const Mesh& mesh, const GridParams& params);

}  // namespace raybench
