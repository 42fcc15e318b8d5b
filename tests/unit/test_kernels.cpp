// The triangle kernels against closed-form answers, and the kernel table.
#include <gtest/gtest.h>

#include <cmath>

#include "accels/kernels/kernel.h"

using namespace raybench;

namespace {

template <class Kernel>
class KernelTest : public ::testing::Test {
protected:
    static bool hit(const Triangle& tri, const Ray& r, TriangleHit& h) {
        return Kernel::intersect(Kernel::prepare(r), tri, r.tmin, r.tmax, h);
    }
    static bool hit(const Triangle& tri, const Ray& r) {
        TriangleHit h;
        return hit(tri, r, h);
    }
};

using Kernels = ::testing::Types<MollerTrumboreFloat, Watertight, MollerTrumboreDouble, WatertightDouble>;
TYPED_TEST_SUITE(KernelTest, Kernels);

const Triangle unit{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};

/// A ray straight down onto the z = 0 plane through (x, y), from height 1.
Ray down_at(float x, float y) { return {{x, y, 1}, {0, 0, -1}}; }

TYPED_TEST(KernelTest, InteriorHitHasClosedFormTAndBarycentrics) {
    TriangleHit h;
    ASSERT_TRUE(this->hit(unit, down_at(0.25f, 0.125f), h));
    EXPECT_FLOAT_EQ(h.t, 1.0f);
    EXPECT_FLOAT_EQ(h.u, 0.25f);   // weight of p1 = (1, 0, 0): the x coordinate
    EXPECT_FLOAT_EQ(h.v, 0.125f);  // weight of p2 = (0, 1, 0): the y coordinate
}

TYPED_TEST(KernelTest, BarycentricsReconstructTheHitPointOnAGeneralTriangle) {
    const Triangle tri{{1, 2, 3}, {4, -1, 2}, {0, 5, -2}};
    const double a = 0.2, b = 0.3;  // weights of p1 and p2
    const Vec3d target = Vec3d(tri.p0) * (1 - a - b) + Vec3d(tri.p1) * a + Vec3d(tri.p2) * b;
    const Vec3d org{-3, 7, 11};
    const Ray r{Vec3f(org), Vec3f((target - org) * 0.5)};
    TriangleHit h;
    ASSERT_TRUE(this->hit(tri, r, h));
    EXPECT_NEAR(h.t, 2.0, 1e-5);
    EXPECT_NEAR(h.u, a, 1e-5);
    EXPECT_NEAR(h.v, b, 1e-5);
}

TYPED_TEST(KernelTest, TwoSided) {
    TriangleHit h;
    ASSERT_TRUE(this->hit(unit, Ray{{0.25f, 0.25f, -2}, {0, 0, 1}}, h));
    EXPECT_FLOAT_EQ(h.t, 2.0f);
}

TYPED_TEST(KernelTest, EdgesAndVerticesCountAsInside) {
    EXPECT_TRUE(this->hit(unit, down_at(0.5f, 0.0f)));   // edge p0-p1
    EXPECT_TRUE(this->hit(unit, down_at(0.0f, 0.5f)));   // edge p0-p2
    EXPECT_TRUE(this->hit(unit, down_at(0.5f, 0.5f)));   // edge p1-p2
    EXPECT_TRUE(this->hit(unit, down_at(0.0f, 0.0f)));   // vertices
    EXPECT_TRUE(this->hit(unit, down_at(1.0f, 0.0f)));
    EXPECT_TRUE(this->hit(unit, down_at(0.0f, 1.0f)));
}

TYPED_TEST(KernelTest, JustOutsideMisses) {
    EXPECT_FALSE(this->hit(unit, down_at(-1e-6f, 0.5f)));
    EXPECT_FALSE(this->hit(unit, down_at(0.5f, -1e-6f)));
    EXPECT_FALSE(this->hit(unit, down_at(0.5f + 1e-6f, 0.5f)));
    EXPECT_FALSE(this->hit(unit, down_at(1.0f + 1e-6f, 0.0f)));
}

TYPED_TEST(KernelTest, ParallelRaysMiss) {
    EXPECT_FALSE(this->hit(unit, Ray{{-1, 0.25f, 1}, {1, 0, 0}}));  // above the plane
    EXPECT_FALSE(this->hit(unit, Ray{{-1, 0.25f, 0}, {1, 0, 0}}));  // in the plane
}

TYPED_TEST(KernelTest, TriangleBehindTheOriginMisses) {
    EXPECT_FALSE(this->hit(unit, Ray{{0.25f, 0.25f, 1}, {0, 0, 1}}));
}

TYPED_TEST(KernelTest, BothEndsOfTheIntervalAreIncluded) {
    Ray r = down_at(0.25f, 0.25f);  // hits at t = 1 exactly
    r.tmax = 1.0f;
    EXPECT_TRUE(this->hit(unit, r));
    r.tmax = std::nextafter(1.0f, 0.0f);
    EXPECT_FALSE(this->hit(unit, r));
    r.tmax = INFINITY;
    r.tmin = 1.0f;
    EXPECT_TRUE(this->hit(unit, r));
    r.tmin = std::nextafter(1.0f, 2.0f);
    EXPECT_FALSE(this->hit(unit, r));
}

TYPED_TEST(KernelTest, ZeroAreaTrianglesAreNeverHit) {
    const Triangle repeated_first{{0, 0, 0}, {0, 0, 0}, {0, 1, 0}};
    const Triangle repeated_last{{0, 0, 0}, {1, 0, 0}, {1, 0, 0}};
    const Triangle collinear{{0, 0, 0}, {1, 1, 0}, {2, 2, 0}};
    for (const Triangle& tri : {repeated_first, repeated_last, collinear})
        for (const Ray& r : {down_at(0, 0), down_at(0, 0.5f), down_at(1, 0), down_at(1, 1), down_at(0.5f, 0.5f)})
            EXPECT_FALSE(this->hit(tri, r)) << "ray at " << r.org.x << ", " << r.org.y;
}

TYPED_TEST(KernelTest, UnnormalisedDirectionsMeasureTInUnitsOfTheDirection) {
    TriangleHit h;
    ASSERT_TRUE(this->hit(unit, Ray{{0.25f, 0.25f, 3}, {0, 0, -4}}, h));
    EXPECT_FLOAT_EQ(h.t, 0.75f);
}

// The shear of the watertight test depends on the dominant axis and its sign;
// check all six so a wrong permutation or winding cannot hide.
TYPED_TEST(KernelTest, EveryDominantAxisAndSign) {
    for (int axis = 0; axis < 3; ++axis)
        for (float sign : {1.0f, -1.0f}) {
            // The unit triangle rotated so its normal lies along `axis`.
            auto rot = [&](Vec3f p) {
                Vec3f q;
                q[std::size_t(axis)] = p.z;
                q[std::size_t((axis + 1) % 3)] = p.x;
                q[std::size_t((axis + 2) % 3)] = p.y;
                return q;
            };
            const Triangle tri{rot(unit.p0), rot(unit.p1), rot(unit.p2)};
            const Vec3f dir = rot({0.1f, 0.05f, -sign});
            const Vec3f org = rot({0.25f, 0.125f, sign});
            TriangleHit h;
            ASSERT_TRUE(this->hit(tri, Ray{org, dir}, h)) << "axis " << axis << " sign " << sign;
            EXPECT_NEAR(h.t, 1.0, 1e-6);
            EXPECT_NEAR(h.u, 0.35, 1e-6);
            EXPECT_NEAR(h.v, 0.175, 1e-6);
        }
}

// Two triangles sharing an edge, rays exactly through points of that edge
// with directions whose components are not exactly representable in the
// shear: the watertight kernel must hit at least one of them every time.
template <class Kernel>
int shared_edge_misses() {
    const Triangle left{{0, 0, 0}, {1, 0.3f, 0}, {0.2f, 1, 0.1f}};
    const Triangle right{{1, 0.3f, 0}, {1.1f, 1.2f, -0.2f}, {0.2f, 1, 0.1f}};
    int misses = 0;
    for (int i = 1; i < 1000; ++i) {
        const float s = float(i) / 1000.0f;
        const Vec3f on_edge = left.p1 * (1 - s) + left.p2 * s;
        const Vec3f org{0.37f, 0.41f, 2.3f};
        const Ray r{org, on_edge - org};
        TriangleHit h;
        const auto rd = Kernel::prepare(r);
        if (!Kernel::intersect(rd, left, 0, INFINITY, h) && !Kernel::intersect(rd, right, 0, INFINITY, h)) ++misses;
    }
    return misses;
}

TEST(WatertightKernel, NoRayFallsThroughASharedEdge) {
    EXPECT_EQ(shared_edge_misses<Watertight>(), 0);
    EXPECT_EQ(shared_edge_misses<WatertightDouble>(), 0);
}

TEST(KernelTable, NamesWatertightnessAndLeafBlocks) {
    EXPECT_STREQ(kernel_name(KernelKind::mt), "mt");
    EXPECT_STREQ(kernel_name(KernelKind::wt), "wt");
    EXPECT_STREQ(kernel_name(KernelKind::mt64), "mt64");
    EXPECT_STREQ(kernel_name(KernelKind::wt64), "wt64");
    EXPECT_FALSE(is_watertight(KernelKind::mt));
    EXPECT_TRUE(is_watertight(KernelKind::wt));
    EXPECT_FALSE(is_watertight(KernelKind::mt64));
    EXPECT_TRUE(is_watertight(KernelKind::wt64));
    for (const KernelInfo& k : kernel_table) EXPECT_EQ(leaf_block(k.kind), 4u) << k.name;  // the SIMD pack
    for (std::size_t i = 0; i < kernel_table.size(); ++i)
        for (std::size_t j = 0; j < i; ++j) EXPECT_STRNE(kernel_table[i].name, kernel_table[j].name);
}

TEST(KernelTable, KindOfATypeInvertsWithKernel) {
    for (const KernelInfo& k : kernel_table)
        EXPECT_EQ(with_kernel(k.kind, []<class Kernel>() { return kernel_kind_v<Kernel>; }), k.kind) << k.name;
}

}  // namespace
