#pragma once
// The stability report as a terminal table and as the JSON file the report
// package reads (reports/stability.py).
#include <nlohmann/json.hpp>

#include <ostream>
#include <string>

#include "harness/stability/run.h"

namespace raybench {

/// A case x configuration matrix of errors (leaks + false hits + wrong
/// primitives), configurations numbered to fit 120 columns, then one line per
/// configuration with its totals and speed.
void print_stability_table(const StabilityReport& report, std::ostream& out);

nlohmann::ordered_json stability_json(const StabilityReport& report);

/// Writes stability_json atomically.
void write_stability_json(const StabilityReport& report, const std::string& path);

}  // namespace raybench
