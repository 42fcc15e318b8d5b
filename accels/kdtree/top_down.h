#pragma once
// The top-down recursion every kd-tree builder shares: it walks the cells
// depth first, stops at the depth bound, writes the nodes (builder.h's
// KdTreeWriter), and asks a Splitter only how to cut a cell.
//
// A Splitter provides
//   using Cell;     a cell's triangle references (events, boxes, indices)
//   using Scratch;  what a serial build reuses from node to node
//   Scratch scratch() const;
//   std::size_t size(const Cell&) const;  the triangle references in it
//   bool split(const Cell&, const AABB& box, KdChildren<Cell>&, Scratch&);
//     the plane and the children's cells, or false: the cell is a leaf;
//   void leaf(const Cell&, Scratch&, KdTreeWriter&);
// `split` and `leaf` run at once on different cells (the subtrees are built
// in parallel), each with a Scratch no other call uses meanwhile; neither may
// leave anything in its Scratch across a call into TBB (a thread that waits
// in one may run another cell's split, with the same Scratch).
//
// Parallel build (as the BVH's, bvh/top_down.h): the two subtrees of a cell
// of at least `KdBuildParams::task_size` references are built as two TBB
// tasks, each smaller subtree by one task into a writer of its own; when all
// are done the pieces are appended to one writer in the depth-first order.
// Which cells are tasks depends on their size only, and the pieces are the
// nodes the one writer would have written, so the tree is the serial build's
// node for node whatever the number of threads.
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_invoke.h>

#include <array>
#include <memory>
#include <vector>

#include "accels/kdtree/builder.h"

namespace raybench {

/// How a Splitter cut a cell: the plane, and the references of each side.
template <class Cell>
struct KdChildren {
    int axis = 0;
    float pos = 0;
    Cell below, above;
};

template <class Splitter>
class KdTopDown {
public:
    using Cell = typename Splitter::Cell;
    using Children = KdChildren<Cell>;

    KdTopDown(Splitter& splitter, const KdBuildParams& params, int max_depth)
        : splitter_(splitter),
          task_size_(params.task_size),
          max_depth_(max_depth),
          scratch_([this] { return ThreadScratch{splitter_.scratch(), std::vector<Children>(max_depth_ + 1)}; }) {}

    KdTreeData run(Cell root, const AABB& bounds) {
        Subtree tree = build(std::move(root), bounds, 0);
        KdTreeWriter out;
        lay_out(tree, out);
        return std::move(out).finish(bounds);
    }

private:
    struct ThreadScratch {
        typename Splitter::Scratch splitter;
        std::vector<Children> levels;  ///< by depth: the children of the cell on the current path
    };

    /// A subtree as its task left it: all its nodes in `piece`, or, where it
    /// was split by tasks, its root's plane and two children.
    struct Subtree {
        KdTreeWriter piece;
        int axis = 0;
        float pos = 0;
        std::unique_ptr<std::array<Subtree, 2>> children;
    };

    static std::array<AABB, 2> sides(const AABB& box, int axis, float pos) {
        std::array<AABB, 2> s = {box, box};
        s[0].hi[axis] = s[1].lo[axis] = pos;
        return s;
    }

    Subtree build(Cell cell, const AABB& box, int depth) {
        Subtree s;
        if (splitter_.size(cell) < task_size_) {
            build_serial(cell, box, depth, scratch_.local(), s.piece);
            return s;
        }
        Children c;
        {
            ThreadScratch& t = scratch_.local();
            if (!(depth < max_depth_ && splitter_.split(cell, box, c, t.splitter))) {
                splitter_.leaf(cell, t.splitter, s.piece);
                return s;
            }
        }
        cell = {};  // its references live on in the children's
        s.axis = c.axis;
        s.pos = c.pos;
        s.children = std::make_unique<std::array<Subtree, 2>>();
        const std::array<AABB, 2> boxes = sides(box, c.axis, c.pos);
        Subtree &below = (*s.children)[0], &above = (*s.children)[1];  // not bindings: clang 14 cannot capture those
        tbb::parallel_invoke([&] { below = build(std::move(c.below), boxes[0], depth + 1); },
                             [&] { above = build(std::move(c.above), boxes[1], depth + 1); });
        return s;
    }

    void build_serial(const Cell& cell, const AABB& box, int depth, ThreadScratch& t, KdTreeWriter& out) {
        Children& c = t.levels[std::size_t(depth)];
        if (!(depth < max_depth_ && splitter_.split(cell, box, c, t.splitter))) return splitter_.leaf(cell, t.splitter, out);
        const std::uint32_t node = out.inner(c.axis, c.pos);
        const std::array<AABB, 2> boxes = sides(box, c.axis, c.pos);
        build_serial(c.below, boxes[0], depth + 1, t, out);
        out.start_above(node);
        build_serial(c.above, boxes[1], depth + 1, t, out);
    }

    static void lay_out(Subtree& s, KdTreeWriter& out) {
        if (!s.children) return out.append(std::move(s.piece));
        const std::uint32_t node = out.inner(s.axis, s.pos);
        lay_out((*s.children)[0], out);
        out.start_above(node);
        lay_out((*s.children)[1], out);
        s.children.reset();
    }

    Splitter& splitter_;
    const std::size_t task_size_;
    const int max_depth_;
    tbb::enumerable_thread_specific<ThreadScratch> scratch_;
};

/// The tree `splitter` cuts, from the cell `root` of the box `bounds`.
template <class Splitter>
KdTreeData build_kd_top_down(Splitter& splitter, const KdBuildParams& params, typename Splitter::Cell root,
                             const AABB& bounds) {
    const int max_depth = max_depth_for(params, splitter.size(root));
    return KdTopDown<Splitter>(splitter, params, max_depth).run(std::move(root), bounds);
}

}  // namespace raybench
