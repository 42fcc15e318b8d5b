#pragma once
// What a result needs next to its numbers: the machine, the build and the
// versions of everything timed (Google Benchmark adds caches and clocks).
#include <string>
#include <utility>
#include <vector>

namespace raybench {

/// e.g. "Intel(R) Xeon(R) Processor" from /proc/cpuinfo.
std::string cpu_model();

/// A stable identity for "the same machine": CPU model, logical cores,
/// memory and OS, hashed. Not the host name, which containers change.
std::string machine_fingerprint();

/// Key/value pairs for a result file's context block.
std::vector<std::pair<std::string, std::string>> run_context();

}  // namespace raybench
