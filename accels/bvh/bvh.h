#pragma once
// The binary BVH: the wide BVH of width 2 (wide_bvh.h). Its nodes are the
// builder's sibling pairs in depth-first order, each child 32 bytes of one
// 64-byte line stored structure of arrays, so one 2-lane slab test decides
// both children; the traversal (nearer child first, pruning by the closest
// hit so far, leaves tested from their parent's lane) is the wide one.
#include "accels/bvh/wide_bvh.h"

namespace raybench {

template <class Kernel>
using Bvh = WideBvh<Kernel, 2>;

}  // namespace raybench
