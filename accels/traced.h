#pragma once
// Turns a structure with templated per-ray queries into an Accelerator: the
// batch loop, the traceability check and the counting build live here once.
//
// A Structure provides
//   template <class Count> Hit  closest(const Ray&, Count&) const;
//   template <class Count> bool any(const Ray&, Count&) const;
//   BuildStats stats() const;
// and is only ever handed rays for which is_traceable() holds. It may also
// answer whole batches, with several rays in flight, when its in_flight() is
// above 1:
//   void closest(std::span<const Ray>, std::span<Hit>) const;
//   void any(std::span<const Ray>, std::span<std::uint8_t>) const;
// and those check each ray themselves.
#include <concepts>
#include <utility>

#include "accels/accelerator.h"

namespace raybench {

template <class Structure>
class Traced final : public Accelerator {
public:
    template <class... Args>
    explicit Traced(Args&&... args) : structure_(std::forward<Args>(args)...) {
        stats_ = structure_.stats();
    }

    void intersect(std::span<const Ray> rays, std::span<Hit> hits) const override {
        if constexpr (walks_in_flight)
            if (structure_.in_flight() > 1) return structure_.closest(rays, hits);
        NoCounter none;
        for (std::size_t i = 0; i < rays.size(); ++i)
            hits[i] = is_traceable(rays[i]) ? structure_.closest(rays[i], none) : Hit{};
    }

    void occluded(std::span<const Ray> rays, std::span<std::uint8_t> occluded) const override {
        if constexpr (walks_in_flight)
            if (structure_.in_flight() > 1) return structure_.any(rays, occluded);
        NoCounter none;
        for (std::size_t i = 0; i < rays.size(); ++i)
            occluded[i] = is_traceable(rays[i]) && structure_.any(rays[i], none);
    }

    bool count(std::span<const Ray> rays, Query query, TraversalCounts& counts) const override {
        Counter counter{&counts};
        for (const Ray& r : rays) {
            ++counts.rays;
            if (!is_traceable(r)) continue;
            if (query == Query::closest)
                structure_.closest(r, counter);
            else
                structure_.any(r, counter);
        }
        return true;
    }

    const Structure& structure() const { return structure_; }

private:
    /// Whether the structure also answers a batch with several rays in
    /// flight (core/in_flight.h), which it does when in_flight() > 1.
    static constexpr bool walks_in_flight = requires(const Structure& s, std::span<const Ray> r, std::span<Hit> h,
                                                     std::span<std::uint8_t> o) {
        s.closest(r, h);
        s.any(r, o);
        { s.in_flight() } -> std::convertible_to<int>;
    };

    Structure structure_;
};

}  // namespace raybench
