#pragma once
// The triangle kernels as a closed set, chosen once per structure and passed
// as a template parameter to its traversal (never dispatched per triangle).
#include <string_view>
#include <utility>

#include "kernels/moller_trumbore.h"
#include "kernels/watertight.h"

namespace raybench {

enum class KernelKind { mt, wt, mt64, wt64 };

constexpr std::string_view kernel_name(KernelKind k) {
    switch (k) {
        case KernelKind::mt: return "mt";
        case KernelKind::wt: return "wt";
        case KernelKind::mt64: return "mt64";
        case KernelKind::wt64: return "wt64";
    }
    return "?";
}

/// Calls `f.template operator()<Kernel>()` with the kernel type for `k`.
template <class F>
decltype(auto) with_kernel(KernelKind k, F&& f) {
    switch (k) {
        case KernelKind::wt: return std::forward<F>(f).template operator()<Watertight>();
        case KernelKind::mt64: return std::forward<F>(f).template operator()<MollerTrumboreDouble>();
        case KernelKind::wt64: return std::forward<F>(f).template operator()<WatertightDouble>();
        case KernelKind::mt: break;
    }
    return std::forward<F>(f).template operator()<MollerTrumboreFloat>();
}

}  // namespace raybench
