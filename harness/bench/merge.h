#pragma once
#include <string>
#include <vector>

namespace raybench {

/// `raybench merge A.json B.json ... --out ALL.json`: joins the result files
/// of a sweep's shards. Refuses files from different machines or sweeps, and
/// a benchmark that appears in two files.
void merge_results(const std::vector<std::string>& inputs, const std::string& out);

}  // namespace raybench
