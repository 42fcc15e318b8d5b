#include "accels/spec.h"

#include "accels/core/excerpt.h"
#include "accels/core/in_flight.h"
#include "accels/core/text.h"

#include <sstream>

namespace raybench {
namespace {

const AcceleratorInfo& find_info(const std::string& name) {
    return find_named<SpecError>(accelerator_registry(), "accelerator", name);
}

}  // namespace

ParamInfo kernel_param() {
    ParamInfo param{"kernel", kernel_name(KernelKind::mt), "triangle test: "};
    std::vector<std::string> described;
    for (const KernelInfo& k : kernel_table) {
        param.words.push_back(k.name);
        described.push_back(std::string(k.name) + " = " + k.help);
    }
    param.help += join(described);
    return param;
}

ParamInfo in_flight_param() {
    return {"inflight",
            std::to_string(default_in_flight),
            "rays each thread walks at once, a step each in turn, so that their cache misses overlap: pays for "
            "incoherent rays through a tree larger than the caches, costs for coherent ones; 1 = one ray after "
            "another (the answers are the same)",
            {},
            ParamInfo::Number::integer,
            1,
            max_in_flight};
}

int spec_in_flight(const Spec& spec) { return int(spec.get_int("inflight")); }

const std::string& Spec::get(const std::string& key) const {
    for (const auto& [k, v] : values_)
        if (k == key) return v;
    throw SpecError("'" + name_ + "' has no parameter '" + key + "'");
}

long Spec::get_int(const std::string& key) const { return std::stol(get(key)); }
double Spec::get_real(const std::string& key) const { return std::stod(get(key)); }

KernelKind Spec::kernel() const {
    const std::string& k = get("kernel");
    for (const KernelInfo& info : kernel_table)
        if (k == info.name) return info.kind;
    throw SpecError("unknown kernel " + excerpt(k));
}

std::string Spec::canonical() const {
    std::string out = name_;
    for (std::size_t i = 0; i < values_.size(); ++i)
        out += (i == 0 ? ":" : ",") + values_[i].first + "=" + values_[i].second;
    return out;
}

const AcceleratorInfo& info_of(const Spec& spec) { return find_info(spec.name()); }

std::optional<KernelKind> spec_kernel(const Spec& spec) {
    if (info_of(spec).traits.kernel_key.empty()) return std::nullopt;
    return spec.kernel();
}

std::optional<bool> spec_robust(const Spec& spec) {
    const AcceleratorTraits& t = info_of(spec).traits;
    switch (t.robustness) {
        case AcceleratorTraits::Robustness::none: return std::nullopt;
        case AcceleratorTraits::Robustness::always: return true;
        case AcceleratorTraits::Robustness::switchable: return spec.get(t.robust_key) == "1";
    }
    return std::nullopt;
}

bool spec_watertight(const Spec& spec) {
    if (info_of(spec).traits.exact_predicates) return true;
    const std::optional<KernelKind> k = spec_kernel(spec);
    return k && is_watertight(*k);
}

Spec parse_spec(const std::string& text) {
    const std::size_t colon = text.find(':');
    Spec spec;
    spec.name_ = text.substr(0, colon);
    const AcceleratorInfo& info = find_info(spec.name_);

    ParamValues given;
    if (colon != std::string::npos) {
        std::stringstream items(text.substr(colon + 1));
        std::string item;
        while (std::getline(items, item, ',')) {
            const std::size_t eq = item.find('=');
            if (eq == std::string::npos || eq == 0)
                throw SpecError("malformed parameter " + excerpt(item) + " in " + excerpt(text) + ", expected key=value");
            given.emplace_back(item.substr(0, eq), item.substr(eq + 1));
        }
        if (!text.empty() && text.back() == ',') throw SpecError("trailing ',' in " + excerpt(text));
    }
    spec.values_ = resolve_params<SpecError>("accelerator '" + info.name + "'", info.params, given);
    return spec;
}

}  // namespace raybench
