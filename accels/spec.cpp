#include "spec.h"

#include "core/text.h"

#include <charconv>
#include <cmath>
#include <sstream>

namespace raybench {
namespace {

const AcceleratorInfo& find_info(const std::string& name) {
    std::vector<std::string> known;
    for (const AcceleratorInfo& info : accelerator_registry()) {
        if (info.name == name) return info;
        known.push_back(info.name);
    }
    throw SpecError("unknown accelerator '" + name + "', expected one of " + join(known));
}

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


void check_value(const ParamInfo& p, const std::string& value) {
    for (const std::string& w : p.words)
        if (w == value) return;
    double x = 0;
    if (p.number != ParamInfo::Number::none && parse_number(value, p.number, x) && x >= p.min && x <= p.max)
        return;
    throw SpecError("unknown value '" + value + "' for '" + p.key + "', expected " +
                    (p.number == ParamInfo::Number::none ? "one of " : "") + describe_values(p));
}

}  // namespace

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

ParamInfo kernel_param() {
    return {"kernel", "mt",
            "triangle test: mt = Moller-Trumbore (float), wt = watertight (Woop et al. 2013, float), "
            "mt64 = Moller-Trumbore (double), wt64 = watertight (double; the accuracy reference)",
            {"mt", "wt", "mt64", "wt64"}};
}

const std::string& Spec::get(const std::string& key) const {
    for (const auto& [k, v] : values_)
        if (k == key) return v;
    throw SpecError("'" + name_ + "' has no parameter '" + key + "'");
}

long Spec::get_int(const std::string& key) const { return std::stol(get(key)); }
double Spec::get_real(const std::string& key) const { return std::stod(get(key)); }

KernelKind Spec::kernel() const {
    const std::string& k = get("kernel");
    for (KernelKind kind : {KernelKind::mt, KernelKind::wt, KernelKind::mt64, KernelKind::wt64})
        if (k == kernel_name(kind)) return kind;
    throw SpecError("unknown kernel '" + k + "'");
}

std::string Spec::canonical() const {
    std::string out = name_;
    for (std::size_t i = 0; i < values_.size(); ++i)
        out += (i == 0 ? ":" : ",") + values_[i].first + "=" + values_[i].second;
    return out;
}

Spec parse_spec(const std::string& text) {
    const std::size_t colon = text.find(':');
    Spec spec;
    spec.name_ = text.substr(0, colon);
    const AcceleratorInfo& info = find_info(spec.name_);

    std::map<std::string, std::string> given;
    if (colon != std::string::npos) {
        std::stringstream items(text.substr(colon + 1));
        std::string item;
        while (std::getline(items, item, ',')) {
            const std::size_t eq = item.find('=');
            if (eq == std::string::npos || eq == 0)
                throw SpecError("malformed parameter '" + item + "' in '" + text + "', expected key=value");
            const std::string key = item.substr(0, eq), value = item.substr(eq + 1);
            const ParamInfo* param = nullptr;
            for (const ParamInfo& p : info.params)
                if (p.key == key) param = &p;
            if (!param) {
                std::vector<std::string> keys;
                for (const ParamInfo& p : info.params) keys.push_back(p.key);
                throw SpecError("unknown parameter '" + key + "' for '" + info.name + "', expected " +
                                (keys.empty() ? "none" : "one of " + join(keys)));
            }
            if (given.count(key)) throw SpecError("parameter '" + key + "' given twice in '" + text + "'");
            check_value(*param, value);
            given[key] = value;
        }
        if (!text.empty() && text.back() == ',') throw SpecError("trailing ',' in '" + text + "'");
    }
    for (const ParamInfo& p : info.params)
        spec.values_.emplace_back(p.key, given.count(p.key) ? given[p.key] : p.default_value);
    return spec;
}

}  // namespace raybench
