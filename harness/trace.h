#pragma once
// Tracing a batch of rays through an accelerator, timed, on T threads, and
// writing the HITS file of DESIGN.md.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "accelerator.h"

namespace raybench {

/// The answer to one query over a set of rays: `hits` for closest-hit,
/// `occluded` for any-hit (the other stays empty).
struct TraceResult {
    Query query;
    std::vector<Hit> hits;
    std::vector<std::uint8_t> occluded;
    double seconds = 0;  ///< wall time of the tracing alone
};

/// Traces `rays` in batches. With threads > 1, batches go to a TBB arena of
/// that many threads; every tracing thread runs with flush-to-zero and
/// denormals-are-zero, whatever the structure.
TraceResult trace(const Accelerator& accel, std::span<const Ray> rays, Query query, int threads = 1);

/// Writes `ray,hit,t,prim,u,v` atomically. For any-hit queries only `hit` is
/// known; t, prim, u and v are left empty.
void write_hits(const TraceResult& result, const std::string& path);

Query parse_query(const std::string& text);

}  // namespace raybench
