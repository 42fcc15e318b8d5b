#pragma once
// Tracing a batch of rays through an accelerator, timed, on T threads, and
// writing the HITS file of DESIGN.md.
#include <tbb/task_arena.h>

#include <cstdint>
#include <iosfwd>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "accels/accelerator.h"

namespace raybench {

/// The answer to one query over a set of rays: `hits` for closest-hit,
/// `occluded` for any-hit (the other stays empty).
struct TraceResult {
    Query query;
    std::vector<Hit> hits;
    std::vector<std::uint8_t> occluded;
    double seconds = 0;      ///< wall time of the tracing alone
    double cpu_seconds = 0;  ///< CPU time of the tracing threads, summed over them
    /// The threads the trace could run on: the Tracer's, or fewer where the
    /// process's TBB thread limit is lower (the machine's cores; the threads
    /// of the Embree device made last, while it lives).
    int threads = 0;
};

/// Traces batches of rays on a fixed number of threads. The thread pool (a
/// TBB arena) and the result buffers are made once and reused, so repeated
/// timed traces measure the structure, not the set-up. Every tracing thread
/// runs with flush-to-zero and denormals-are-zero, whatever the structure.
class Tracer {
public:
    explicit Tracer(int threads = 1);

    /// Answers `query` for every ray into `result` (resized only if needed).
    void trace(const Accelerator& accel, std::span<const Ray> rays, Query query, TraceResult& result);
    TraceResult trace(const Accelerator& accel, std::span<const Ray> rays, Query query) {
        TraceResult r;
        trace(accel, rays, query, r);
        return r;
    }

private:
    int threads_;
    std::unique_ptr<tbb::task_arena> arena_;  ///< null for one thread: trace on the caller's
};

/// Writes `ray,hit,t,prim,u,v`. For any-hit queries only `hit` is known; t,
/// prim, u and v are left empty.
void write_hits(const TraceResult& result, std::ostream& out);

Query parse_query(const std::string& text);

}  // namespace raybench
