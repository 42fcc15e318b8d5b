#include "accels/core/params.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "accels/core/excerpt.h"
#include "accels/core/text.h"

namespace raybench {
namespace {

bool parse_number(const std::string& text, ParamInfo::Number kind, double& out) {
    const char* end = text.data() + text.size();
    if (kind == ParamInfo::Number::integer) {
        long v = 0;
        auto [p, ec] = std::from_chars(text.data(), end, v);
        out = double(v);
        return ec == std::errc() && p == end;
    }
    auto [p, ec] = std::from_chars(text.data(), end, out);
    return ec == std::errc() && p == end && std::isfinite(out);
}

bool accepts(const ParamInfo& p, const std::string& value) {
    for (const std::string& w : p.words)
        if (w == value) return true;
    double x = 0;
    return p.number != ParamInfo::Number::none && parse_number(value, p.number, x) && x >= p.min && x <= p.max;
}

const ParamInfo* find(const std::vector<ParamInfo>& schema, const std::string& key) {
    for (const ParamInfo& p : schema)
        if (p.key == key) return &p;
    return nullptr;
}

}  // namespace

ParamInfo real_param(std::string key, double default_value, double min, double max, std::string help) {
    char text[32];
    std::snprintf(text, sizeof text, "%.12g", default_value);
    return {std::move(key), text, std::move(help), {}, ParamInfo::Number::real, min, max};
}

std::string describe_values(const ParamInfo& p, const std::string& separator) {
    std::string out;
    for (const std::string& w : p.words) out += (out.empty() ? "" : separator) + w;
    if (p.number != ParamInfo::Number::none) {
        std::ostringstream range;
        range.precision(12);
        range << (p.number == ParamInfo::Number::integer ? "an integer" : "a number") << " in [" << p.min << ", "
              << p.max << "]";
        out += (out.empty() ? "" : separator) + range.str();
    }
    return out;
}

std::optional<ParamProblem> check_params(const std::string& owner, const std::vector<ParamInfo>& schema,
                                         const ParamValues& given) {
    for (std::size_t i = 0; i < given.size(); ++i) {
        const auto& [key, value] = given[i];
        const ParamInfo* p = find(schema, key);
        if (!p) {
            std::vector<std::string> keys;
            for (const ParamInfo& q : schema) keys.push_back(q.key);
            return ParamProblem{key, owner + ": unknown parameter " + excerpt(key) + ", expected " +
                                         (keys.empty() ? "none" : "one of " + join(keys))};
        }
        for (std::size_t j = 0; j < i; ++j)
            if (given[j].first == key) return ParamProblem{key, owner + ": parameter " + excerpt(key) + " given twice"};
        if (!accepts(*p, value))
            return ParamProblem{key, owner + ": bad value " + excerpt(value) + " for " + excerpt(key) + ", expected " +
                                         (p->number == ParamInfo::Number::none ? "one of " : "") + describe_values(*p)};
    }
    return std::nullopt;
}

ParamValues with_defaults(const std::vector<ParamInfo>& schema, const ParamValues& given) {
    ParamValues out;
    for (const ParamInfo& p : schema) {
        std::string value = p.default_value;
        for (const auto& [key, v] : given)
            if (key == p.key) value = v;
        out.emplace_back(p.key, value);
    }
    return out;
}

std::string unknown_name(const std::string& what, const std::string& name, const std::vector<std::string>& known) {
    return "unknown " + what + " " + excerpt(name) + ", expected one of " + join(known);
}

}  // namespace raybench
