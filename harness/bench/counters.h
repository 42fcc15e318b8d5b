#pragma once
// Every counter `raybench bench` writes, with its unit and meaning: the one
// C++ table of them. run.cpp writes counters through it, `trace --stats`
// names its shared figures by it, and test_design_doc checks DESIGN.md's
// Counters table against it (reports/model.py is Python's one table).
#include <benchmark/benchmark.h>

#include <string>
#include <string_view>

namespace raybench {

struct CounterInfo {
    std::string_view name;
    std::string_view unit;
    std::string_view meaning;
};

namespace counter {
inline constexpr CounterInfo rays_per_second{"rays_per_second", "rays/s", "rays x iterations / wall time of the traces"};
inline constexpr CounterInfo trace_cpu_seconds{"trace_cpu_seconds", "s", "CPU time of the tracing threads per pass, summed over them"};
inline constexpr CounterInfo baseline_ratio{"baseline_ratio", "×", "the baseline's wall time / this one's, passes interleaved on the same rays"};
inline constexpr CounterInfo load_average{"load_average", "—", "the machine's 1-minute load average after the repetition"};
inline constexpr CounterInfo steal_fraction{"steal_fraction", "—", "share of the machine's CPU time stolen by the hypervisor during the repetition"};
inline constexpr CounterInfo rays{"rays", "rays", "rays in the scene's ray set"};
inline constexpr CounterInfo triangles{"triangles", "triangles", "triangles of the mesh traced"};
inline constexpr CounterInfo threads{"threads", "threads", "tracing and build threads"};
inline constexpr CounterInfo trace_threads{"trace_threads", "threads",
                                           "threads the traces could run on, the fewest of any pass"};
inline constexpr CounterInfo build_seconds{"build_seconds", "s", "median build time"};
inline constexpr CounterInfo memory_bytes{"memory_bytes", "bytes", "structure_bytes + geometry_bytes"};
inline constexpr CounterInfo structure_bytes{"structure_bytes", "bytes", "the structure alone"};
inline constexpr CounterInfo geometry_bytes{"geometry_bytes", "bytes", "the triangle data the structure keeps"};
inline constexpr CounterInfo bytes_per_triangle{"bytes_per_triangle", "bytes", "memory_bytes / triangles"};
inline constexpr CounterInfo nodes_per_ray{"nodes_per_ray", "nodes", "nodes visited per ray (counting build)"};
inline constexpr CounterInfo tris_per_ray{"tris_per_ray", "tests", "triangle tests per ray (counting build)"};
inline constexpr CounterInfo sah_cost{"sah_cost", "—", "the tree's normalised SAH cost"};
inline constexpr CounterInfo misses{"misses", "rays", "the reference hit, the structure missed"};
inline constexpr CounterInfo false_hits{"false_hits", "rays", "the reference missed, the structure hit"};
inline constexpr CounterInfo wrong_prim{"wrong_prim", "rays", "both hit, another triangle"};
inline constexpr CounterInfo max_rel_t_error{"max_rel_t_error", "—", "largest relative t error"};
inline constexpr CounterInfo p99_rel_t_error{"p99_rel_t_error", "—", "its 99th percentile"};
inline constexpr CounterInfo trace_instructions_per_ray{"trace_instructions_per_ray", "instructions", "instructions of one single-threaded pass over the rays / rays (--instructions)"};
inline constexpr CounterInfo build_instructions_per_triangle{"build_instructions_per_triangle", "instructions", "instructions of one single-threaded build / triangles (--instructions)"};
inline constexpr CounterInfo simplify{"simplify", "ratio", "the simplification ratio"};
inline constexpr CounterInfo max_hit_distance{"max_hit_distance", "diagonals", "largest hit-point distance to the full mesh's"};
inline constexpr CounterInfo p99_hit_distance{"p99_hit_distance", "diagonals", "its 99th percentile"};
}  // namespace counter

/// In DESIGN.md's order.
inline constexpr CounterInfo counter_table[] = {
    counter::rays_per_second, counter::trace_cpu_seconds, counter::baseline_ratio, counter::load_average,
    counter::steal_fraction, counter::rays, counter::triangles, counter::threads, counter::trace_threads,
    counter::build_seconds, counter::memory_bytes, counter::structure_bytes, counter::geometry_bytes,
    counter::bytes_per_triangle, counter::nodes_per_ray, counter::tris_per_ray, counter::sah_cost,
    counter::misses, counter::false_hits, counter::wrong_prim, counter::max_rel_t_error,
    counter::p99_rel_t_error, counter::trace_instructions_per_ray, counter::build_instructions_per_triangle,
    counter::simplify, counter::max_hit_distance, counter::p99_hit_distance,
};

/// Sets counter `c` of a benchmark.
inline void set_counter(benchmark::State& state, const CounterInfo& c, double value) {
    state.counters[std::string(c.name)] = value;
}

}  // namespace raybench
