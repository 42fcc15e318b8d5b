#pragma once
// Turns a structure with templated per-ray queries into an Accelerator: the
// batch loop, the traceability check and the counting build live here once.
//
// A Structure provides
//   template <class Count> Hit  closest(const Ray&, Count&) const;
//   template <class Count> bool any(const Ray&, Count&) const;
//   BuildStats stats() const;
// and is only ever handed rays for which is_traceable() holds.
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
        NoCounter none;
        for (std::size_t i = 0; i < rays.size(); ++i)
            hits[i] = is_traceable(rays[i]) ? structure_.closest(rays[i], none) : Hit{};
    }

    void occluded(std::span<const Ray> rays, std::span<std::uint8_t> occluded) const override {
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
    Structure structure_;
};

}  // namespace raybench
