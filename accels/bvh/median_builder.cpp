// Object-median BVH: the baseline the SAH builders must beat.
#include "accels/bvh/top_down.h"

namespace raybench {
namespace {

class MedianSplitter {
public:
    explicit MedianSplitter(std::vector<PrimRef>& refs) : refs_(refs) {}

    std::optional<bvh_build::Cut> split(std::uint32_t begin, std::uint32_t end, const bvh_build::NodeBounds& b,
                                        bool may_stop) {
        if (may_stop) return std::nullopt;
        return bvh_build::Cut{median(begin, end, b)};
    }
    std::uint32_t median(std::uint32_t begin, std::uint32_t end, const bvh_build::NodeBounds& b) {
        return bvh_build::median_partition(refs_, begin, end, b);
    }

private:
    std::vector<PrimRef>& refs_;
};

}  // namespace

BuiltTree build_median_bvh(std::vector<PrimRef> refs, const BuildParams& params) {
    MedianSplitter splitter(refs);
    return bvh_build::build_top_down(refs, params, splitter);
}

}  // namespace raybench
