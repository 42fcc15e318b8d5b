#pragma once
// Four triangles of a leaf (BVH or kd-tree) stored coordinate by coordinate,
// the layout of Embree's Triangle4 leaves, so that a kernel tests a ray
// against all four at once: one pass of SIMD arithmetic and one branch per
// pack instead of a chain of branches per triangle. Every kernel has such a
// test, in float or double (moller_trumbore_pack.h, watertight_pack.h), whose
// lanes are bit-identical to the scalar kernel: x86 SIMD arithmetic rounds as
// the scalar one does, and the build forbids FMA contraction.
#include <cstdint>
#include <limits>

#include "accels/core/mesh.h"
#include "accels/leaves/lanes.h"

namespace raybench {

struct TrianglePack {
    static constexpr int size = 4;
    using L = Lanes<size>;

    L vertex[3][3];  ///< [vertex][axis]: lane i is triangle i
    /// Mesh index of each lane. A lane past the end of its leaf is padding
    /// (`padding()`): a triangle of NaN vertices with `no_prim`.
    std::uint32_t prim[size];

    static constexpr std::uint32_t no_prim = std::numeric_limits<std::uint32_t>::max();

    /// A pack of padding lanes. Every kernel rejects a NaN triangle (its
    /// conditions are each false on a NaN), and unlike a zero-area one it
    /// gives the watertight test no exact zero edge function to decide again.
    static TrianglePack padding() {
        TrianglePack p;
        for (auto& corner : p.vertex)
            for (L& axis : corner) axis = splat<size>(std::numeric_limits<float>::quiet_NaN());
        for (std::uint32_t& id : p.prim) id = no_prim;
        return p;
    }

    Triangle triangle(int lane) const {
        Triangle t;
        Vec3f* corners[3] = {&t.p0, &t.p1, &t.p2};
        for (int k = 0; k < 3; ++k) *corners[k] = {vertex[k][0][lane], vertex[k][1][lane], vertex[k][2][lane]};
        return t;
    }
    void set(int lane, const Triangle& t, std::uint32_t id) {
        const Vec3f corners[3] = {t.p0, t.p1, t.p2};
        for (int k = 0; k < 3; ++k)
            for (int a = 0; a < 3; ++a) vertex[k][a][lane] = corners[k][a];
        prim[lane] = id;
    }
};

/// W lanes' hits: bit i of `mask` says lane i's triangle is hit in [tmin, tmax].
template <int W>
struct LaneHits {
    Lanes<W> t, u, v;
    unsigned mask;
};
using PackHits = LaneHits<TrianglePack::size>;

/// The `count` triangles of a leaf, from its first pack, one by one (as the
/// tests and the kernels' exact decisions see them).
struct PackedTriangles {
    const TrianglePack* packs;
    std::uint32_t count;

    Triangle triangle(std::uint32_t i) const {
        return packs[i / TrianglePack::size].triangle(int(i % TrianglePack::size));
    }
    std::uint32_t prim(std::uint32_t i) const { return packs[i / TrianglePack::size].prim[i % TrianglePack::size]; }
};

/// `Packs` consecutive packs of a leaf as one run of lanes, for the kernels'
/// pack tests: two packs are tested in one pass of eight lanes (eight floats
/// fill an AVX register), with the arithmetic and the branches of one.
template <int Packs>
struct PackRun {
    static_assert(Packs == 1 || Packs == 2);
    static constexpr int lanes = Packs * TrianglePack::size;
    const TrianglePack* first;

    /// Axis `axis` of vertex `k` of every lane.
    Lanes<lanes> vertex(int k, int axis) const {
        if constexpr (Packs == 1)
            return first->vertex[k][axis];
        else
            return __builtin_shufflevector(first[0].vertex[k][axis], first[1].vertex[k][axis], 0, 1, 2, 3, 4, 5, 6, 7);
    }
    Triangle triangle(int lane) const { return triangles().triangle(std::uint32_t(lane)); }
    std::uint32_t prim(int lane) const { return triangles().prim(std::uint32_t(lane)); }

private:
    PackedTriangles triangles() const { return {first, lanes}; }
};

}  // namespace raybench
