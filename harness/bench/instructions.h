#pragma once
// Instruction counts of a benchmark's build and of one pass over its rays,
// from valgrind's callgrind: deterministic where wall and CPU time are not,
// so that a shared or busy machine can still tell a change in the code
// (rustc-perf's instructions:u, SQLite's cachegrind figures). This VM, like
// many, exposes no hardware counters to perf_event_open.
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace raybench {

struct InstructionCounts {
    std::uint64_t build = 0;  ///< one build, on one thread
    std::uint64_t trace = 0;  ///< one pass over all the rays, on one thread
};

/// Throws when valgrind cannot run this binary: one compiled with AVX-512,
/// which valgrind does not emulate.
void check_countable();

/// True when this process runs under valgrind.
bool under_valgrind();

/// Runs `work`, and under callgrind (started with --instr-atstart=no)
/// counts its instructions alone and dumps them under `name`.
void count_instructions_of(const std::string& name, const std::function<void()>& work);

struct CountedRun {
    std::string valgrind;  ///< its version, `Valgrind-3.19.0`
    std::map<std::size_t, InstructionCounts> counts;  ///< by benchmark index
};

/// Runs this program with `args` under callgrind and returns the counts its
/// dumps named `build <i>` and `trace <i>` hold, by i. Throws a one-line
/// error when valgrind is missing, cannot run this binary, or fails.
CountedRun run_counted(const std::vector<std::string>& args);

}  // namespace raybench
