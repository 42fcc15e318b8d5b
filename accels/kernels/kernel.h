#pragma once
// The triangle kernels as a closed set, chosen once per structure and passed
// as a template parameter to its traversal (never dispatched per triangle).
// `kernel_table` is the one place each kernel's facts are written down; the
// spec's `kernel=` parameter, the SAH's leaf pricing and the leaf loops'
// choice of test all read them from there.
#include <array>
#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <utility>

#include "accels/kernels/moller_trumbore.h"
#include "accels/kernels/watertight.h"

namespace raybench {

enum class KernelKind { mt, wt, mt64, wt64 };

struct KernelInfo {
    KernelKind kind;
    const char* name;  ///< its value of `kernel=`
    const char* help;  ///< one line, for `raybench list`
    /// Triangles the leaf test handles at once: a pack of four
    /// (leaves/triangle_pack.h), or one.
    /// The SAH builders price a leaf in such blocks (Embree's blocked SAH).
    std::uint32_t leaf_block;
    /// No leaks through shared edges and vertices by construction.
    bool watertight;
};

/// Every kernel, in the order of KernelKind.
inline constexpr std::array<KernelInfo, 4> kernel_table{{
    {KernelKind::mt, "mt", "Moller-Trumbore (float)", 4, false},
    {KernelKind::wt, "wt", "watertight (Woop et al. 2013, float)", 4, true},
    {KernelKind::mt64, "mt64", "Moller-Trumbore (double)", 4, false},
    {KernelKind::wt64, "wt64", "watertight (double; the accuracy reference)", 4, true},
}};

constexpr bool kernel_table_in_enum_order() {
    for (std::size_t i = 0; i < kernel_table.size(); ++i)
        if (kernel_table[i].kind != KernelKind(i)) return false;
    return true;
}
static_assert(kernel_table_in_enum_order(), "kernel_info indexes the table by kind");

constexpr const KernelInfo& kernel_info(KernelKind k) { return kernel_table[std::size_t(k)]; }
constexpr const char* kernel_name(KernelKind k) { return kernel_info(k).name; }
constexpr bool is_watertight(KernelKind k) { return kernel_info(k).watertight; }
constexpr std::uint32_t leaf_block(KernelKind k) { return kernel_info(k).leaf_block; }

/// Calls `f.template operator()<Kernel>()` with the kernel type for `k`: the
/// one map from a kind to its type.
template <class F>
constexpr decltype(auto) with_kernel(KernelKind k, F&& f) {
    switch (k) {
        case KernelKind::wt: return std::forward<F>(f).template operator()<Watertight>();
        case KernelKind::mt64: return std::forward<F>(f).template operator()<MollerTrumboreDouble>();
        case KernelKind::wt64: return std::forward<F>(f).template operator()<WatertightDouble>();
        case KernelKind::mt: break;
    }
    return std::forward<F>(f).template operator()<MollerTrumboreFloat>();
}

namespace kernel_detail {
template <class Kernel>
consteval KernelKind kind_of() {
    for (const KernelInfo& info : kernel_table)
        if (with_kernel(info.kind, []<class K>() { return std::is_same_v<K, Kernel>; })) return info.kind;
    throw "not a kernel of kernel_table";  // not a constant expression: a compile error
}
}  // namespace kernel_detail

/// The kind of a kernel type (the inverse of with_kernel), for code
/// templated on the type that needs the table's facts.
template <class Kernel>
inline constexpr KernelKind kernel_kind_v = kernel_detail::kind_of<Kernel>();

}  // namespace raybench
