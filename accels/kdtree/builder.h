#pragma once
// What the kd-tree builders share: writing nodes in depth-first order, and
// the builders' entry points (one .cpp each).
#include <algorithm>
#include <cmath>
#include <span>
#include <stdexcept>
#include <string>

#include "accels/kdtree/kdtree.h"

namespace raybench {

/// Appends nodes in depth-first order. A builder calls `inner`, builds the
/// below subtree (which therefore starts at the next index), calls
/// `start_above` with the inner node's index, then builds the above subtree.
/// An empty leaf that is a child is not written but marked in its parent (see
/// KdNode); only one of a node's two children can be marked so.
class KdTreeWriter {
public:
    std::uint32_t inner(int axis, float split) {
        nodes_.push_back(KdNode::inner(axis, split));
        parent_ = std::uint32_t(nodes_.size() - 1);
        writing_above_ = false;
        return parent_;
    }
    void start_above(std::uint32_t inner_node) {
        nodes_[inner_node].set_above_child(checked(nodes_.size(), "nodes"));
        parent_ = inner_node;
        writing_above_ = true;
    }
    void leaf(std::span<const std::uint32_t> prims) {
        const bool is_child = parent_ != no_parent;
        const std::uint32_t parent = parent_;
        parent_ = no_parent;
        if (prims.empty() && is_child) {
            // A below child: start_above will put the above child at the next
            // index, which marks it. An above child: `none`, unless the below
            // one is already marked.
            if (!writing_above_) return;
            if (nodes_[parent].below_child(parent) != KdNode::none) {
                nodes_[parent].set_above_child(KdNode::none);
                return;
            }
        }
        checked(prims_.size() + prims.size(), "triangle references");
        nodes_.push_back(KdNode::leaf(std::uint32_t(prims_.size()), checked(prims.size(), "triangles in a leaf")));
        prims_.insert(prims_.end(), prims.begin(), prims.end());
    }

    /// Writes the subtree another writer wrote (from its first call on, a
    /// root), as the calls that made it would have written it here.
    void append(KdTreeWriter&& piece) {
        const HugeVector<KdNode>& nodes = piece.nodes_;
        if (nodes.size() == 1 && nodes[0].is_leaf() && nodes[0].count() == 0) return leaf({});  // maybe a mark
        const std::uint32_t node_base = checked(nodes_.size() + nodes.size(), "nodes") - std::uint32_t(nodes.size());
        const std::uint32_t prim_base =
            checked(prims_.size() + piece.prims_.size(), "triangle references") - std::uint32_t(piece.prims_.size());
        for (KdNode n : nodes) {
            if (n.is_leaf())
                n = KdNode::leaf(n.offset() + prim_base, n.count());
            else if (n.above_child() != KdNode::none)  // the piece's root is no child: none stays none
                n.set_above_child(n.above_child() + node_base);
            nodes_.push_back(n);
        }
        prims_.insert(prims_.end(), piece.prims_.begin(), piece.prims_.end());
        parent_ = no_parent;
        piece = {};
    }

    KdTreeData finish(const AABB& bounds) && {
        KdTreeData data;
        data.nodes = std::move(nodes_);
        data.prims = std::move(prims_);
        data.bounds = bounds;
        return data;
    }

private:
    static std::uint32_t checked(std::size_t n, const char* what) {
        if (n > KdNode::max_index)
            throw std::length_error(std::string("kd-tree: too many ") + what + " for the 8-byte node layout");
        return std::uint32_t(n);
    }
    static constexpr std::uint32_t no_parent = ~0u;
    HugeVector<KdNode> nodes_;
    HugeVector<std::uint32_t> prims_;
    std::uint32_t parent_ = no_parent;  ///< of the next node written, if it is a child
    bool writing_above_ = false;        ///< which child of `parent_` that is
};

/// The depth bound: the parameter, or 8 + 1.3 log2(N) (Wald & Havran 2006,
/// section 4.2), never beyond what the traversal stack holds.
inline int max_depth_for(const KdBuildParams& params, std::size_t triangles) {
    const int automatic = int(8 + 1.3 * std::log2(double(std::max<std::size_t>(triangles, 1))));
    return std::min(params.max_depth > 0 ? params.max_depth : automatic, kd_depth_limit);
}

/// The bounds of the hittable triangles: the root cell.
inline AABB hittable_bounds(const Mesh& mesh, std::span<const std::uint32_t> prims) {
    AABB b;
    for (std::uint32_t p : prims) b.extend(mesh.triangle(p).bounds());
    return b;
}

KdTreeData build_spatial_median(const Mesh& mesh, const KdBuildParams& params);
KdTreeData build_sah(const Mesh& mesh, const KdBuildParams& params);
KdTreeData build_binned_sah(const Mesh& mesh, const KdBuildParams& params);

}  // namespace raybench
