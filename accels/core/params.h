#pragma once
// Parameter schemas: the `key=value` pairs an accelerator spec, a generator's
// `--set` or a ray kind's `--set` accepts, and the one check all three go
// through, so that a bad parameter reads the same wherever it is given.
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace raybench {

/// One `key=value` a structure, generator or ray kind accepts. A value is one
/// of `words`, or (when `number` is set) a number in [min, max].
struct ParamInfo {
    enum class Number { none, integer, real };
    std::string key;
    std::string default_value;
    std::string help;
    std::vector<std::string> words = {};
    Number number = Number::none;
    double min = 0, max = 0;
};

/// A real-valued parameter in [min, max] (every generator parameter).
ParamInfo real_param(std::string key, double default_value, double min, double max, std::string help);

/// The values a parameter accepts, e.g. "mt, wt, mt64" or "auto, an integer
/// in [1, 4096]", joined by `separator`.
std::string describe_values(const ParamInfo& param, const std::string& separator = ", ");

/// Given or resolved parameters, in the order given or in schema order.
using ParamValues = std::vector<std::pair<std::string, std::string>>;

/// What is wrong with `given` against `schema`: the offending key (empty when
/// the problem is not one key's) and the message, worded for `owner` (e.g.
/// "generator 'sphere'").
struct ParamProblem {
    std::string key;
    std::string message;
};
std::optional<ParamProblem> check_params(const std::string& owner, const std::vector<ParamInfo>& schema,
                                         const ParamValues& given);

/// `given` (already checked) with every default filled in, in schema order.
ParamValues with_defaults(const std::vector<ParamInfo>& schema, const ParamValues& given);

/// check_params, throwing Error with its message, then with_defaults.
template <class Error>
ParamValues resolve_params(const std::string& owner, const std::vector<ParamInfo>& schema, const ParamValues& given) {
    if (const std::optional<ParamProblem> problem = check_params(owner, schema, given)) throw Error(problem->message);
    return with_defaults(schema, given);
}

/// "unknown generator 'x', expected one of a, b": the same words for every registry.
std::string unknown_name(const std::string& what, const std::string& name, const std::vector<std::string>& known);

/// The entry of `registry` called `name`; throws Error(unknown_name(what, ...)).
template <class Error, class Info>
const Info& find_named(const std::vector<Info>& registry, const std::string& what, const std::string& name) {
    std::vector<std::string> known;
    for (const Info& info : registry) {
        if (info.name == name) return info;
        known.push_back(info.name);
    }
    throw Error(unknown_name(what, name, known));
}

}  // namespace raybench
