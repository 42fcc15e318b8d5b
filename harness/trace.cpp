#include "harness/trace.h"

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <time.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <stdexcept>

#include "accels/core/fp_mode.h"

namespace raybench {
namespace {

// Large enough that the per-batch virtual call and task overhead vanish,
// small enough that threads balance on incoherent rays.
constexpr std::size_t batch_size = 1024;

/// CPU time of the calling thread, in nanoseconds.
std::int64_t thread_cpu_ns() {
    timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return std::int64_t(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

/// Traces rays [begin, end) and adds the CPU time it took this thread to
/// `cpu_ns`: unlike wall time, it does not grow when other processes take
/// the core (a busy machine), only when the work does.
void trace_range(const Accelerator& accel, std::span<const Ray> rays, TraceResult& r, std::size_t begin,
                 std::size_t end, std::atomic<std::int64_t>& cpu_ns) {
    const std::int64_t cpu_start = thread_cpu_ns();
    const ScopedFlushDenormals ftz;
    for (std::size_t b = begin; b < end; b += batch_size) {
        const std::size_t n = std::min(batch_size, end - b);
        if (r.query == Query::closest)
            accel.intersect(rays.subspan(b, n), std::span(r.hits).subspan(b, n));
        else
            accel.occluded(rays.subspan(b, n), std::span(r.occluded).subspan(b, n));
    }
    cpu_ns.fetch_add(thread_cpu_ns() - cpu_start, std::memory_order_relaxed);
}

}  // namespace

Query parse_query(const std::string& text) {
    if (text == "closest") return Query::closest;
    if (text == "any") return Query::any;
    throw std::invalid_argument("unknown query '" + text + "', expected closest or any");
}

Tracer::Tracer(int threads)
    : threads_(std::max(threads, 1)), arena_(threads_ > 1 ? std::make_unique<tbb::task_arena>(threads_) : nullptr) {}

void Tracer::trace(const Accelerator& accel, std::span<const Ray> rays, Query query, TraceResult& r) {
    r.query = query;
    if (query == Query::closest) {
        r.hits.resize(rays.size());
        r.occluded.clear();
    } else {
        r.occluded.resize(rays.size());
        r.hits.clear();
    }

    std::atomic<std::int64_t> cpu_ns = 0;
    const auto start = std::chrono::steady_clock::now();
    if (!arena_) {
        trace_range(accel, rays, r, 0, rays.size(), cpu_ns);
    } else {
        arena_->execute([&] {
            tbb::parallel_for(tbb::blocked_range<std::size_t>(0, rays.size(), batch_size),
                              [&](const tbb::blocked_range<std::size_t>& range) {
                                  trace_range(accel, rays, r, range.begin(), range.end(), cpu_ns);
                              });
        });
    }
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    r.cpu_seconds = double(cpu_ns.load()) * 1e-9;
    r.threads = int(std::min<std::size_t>(
        std::size_t(threads_), tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism)));
}

void write_hits(const TraceResult& result, std::ostream& out) {
    out << "ray,hit,t,prim,u,v\n";
    const std::size_t n = result.query == Query::closest ? result.hits.size() : result.occluded.size();
    std::string line;
    for (std::size_t i = 0; i < n; ++i) {
        line.clear();
        if (result.query == Query::any) {
            fmt::format_to(std::back_inserter(line), "{},{},,{},,\n", i, int(result.occluded[i]),
                           result.occluded[i] ? "" : "-1");
        } else if (const Hit& h = result.hits[i]; h.found()) {
            // + 0.0f writes a negative zero as 0: the value is the same,
            // and a "-0" in a CSV reads as a difference to text tools.
            fmt::format_to(std::back_inserter(line), "{},1,{:.9g},{},{:.9g},{:.9g}\n", i, h.t + 0.0f, h.prim, h.u + 0.0f,
                           h.v + 0.0f);
        } else {
            fmt::format_to(std::back_inserter(line), "{},0,,-1,,\n", i);
        }
        out << line;
    }
}

}  // namespace raybench
