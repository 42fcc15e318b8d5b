#pragma once
// `bench --resume`: a run that finishes an earlier, partial one. The earlier
// results file must come from the same run (sweep, shard, machine, build);
// its benchmarks that were measured are kept and only the others (missing,
// or failed) are run again, and the file written holds them all.
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace raybench {

/// What must be the same in the earlier file's context: key, and this run's
/// value (absent from the list: a key this run does not write, which the
/// earlier file must not have either; see resume_identity_keys).
using RunIdentity = std::vector<std::pair<std::string, std::string>>;

/// The context keys that make two runs one: every raybench key but those
/// that describe the moment rather than the run (raybench_head_at_run,
/// memory_total, sweep_file), and raybench_instructions, compared only as
/// present or absent (its value, valgrind's version, is known only later).
const std::vector<std::string>& resume_identity_keys();

/// The benchmarks an earlier file measured, each with its entries (its
/// repetitions and aggregates) as the file has them.
using MeasuredEntries = std::map<std::string, std::vector<nlohmann::ordered_json>>;

/// Reads the earlier results at `path` for a run of `identity` selecting the
/// benchmarks `names`. Throws (naming the file) when it is not a results
/// file, when a key of the identity differs, or when it holds a benchmark
/// the run does not select (another filter, thread count, --only-needed).
/// A benchmark with an entry that failed (error_occurred) is not measured.
/// A null `identity` is not compared: the run under valgrind that counts a
/// resumed run's instructions (its Embree ISA differs) was checked by it.
MeasuredEntries read_earlier_run(const std::string& path, const RunIdentity* identity,
                                 const std::vector<std::string>& names);

/// Puts the earlier benchmarks back into this run's results: every benchmark
/// of `names`, in that order, from `earlier` where it was measured there,
/// else from `results` itself.
void put_back(nlohmann::ordered_json& results, const MeasuredEntries& earlier, const std::vector<std::string>& names);

}  // namespace raybench
