#pragma once
// Selection in linear worst-case time: Blum, Floyd, Pratt, Rivest & Tarjan
// 1973, "Time bounds for selection". A drop-in for std::nth_element: same
// arguments, same postcondition (*nth is the element a sort would put there,
// nothing before it is greater, nothing after it is less).
//
// The pivot is the median of the medians of groups of five, so at least
// 3/10 of the elements lie on each side of it; a three-way partition keeps
// that bound when many elements equal the pivot. Each round therefore drops
// at least 3n/10 - 6 elements: T(n) <= T(n/5) + T(7n/10 + 6) + O(n) = O(n).
#include <algorithm>
#include <iterator>
#include <utility>

namespace raybench {
namespace mom_detail {

template <class It, class Compare>
void insertion_sort(It first, It last, Compare& comp) {
    if (first == last) return;
    for (It i = std::next(first); i != last; ++i)
        for (It j = i; j != first && comp(*j, *std::prev(j)); --j) std::iter_swap(j, std::prev(j));
}

/// Dijkstra's three-way partition: returns [lt, gt) holding the elements
/// equivalent to `pivot`, with the smaller ones before and the larger after.
template <class It, class T, class Compare>
std::pair<It, It> partition3(It first, It last, const T& pivot, Compare& comp) {
    It lt = first, i = first, gt = last;
    while (i != gt) {
        if (comp(*i, pivot))
            std::iter_swap(lt++, i++);
        else if (comp(pivot, *i))
            std::iter_swap(i, --gt);
        else
            ++i;
    }
    return {lt, gt};
}

}  // namespace mom_detail

template <class It, class Compare>
void median_of_medians_select(It first, It nth, It last, Compare comp) {
    using Diff = typename std::iterator_traits<It>::difference_type;
    constexpr Diff group = 5;
    while (last - first > group) {
        if (nth == last) return;
        // Sort each group of five and gather its median at the front.
        const Diff n = last - first;
        It medians_end = first;
        for (Diff g = 0; g < n; g += group) {
            const It begin = first + g, end = first + std::min(g + group, n);
            mom_detail::insertion_sort(begin, end, comp);
            std::iter_swap(medians_end++, begin + (end - begin - 1) / 2);
        }
        const It mid = first + (medians_end - first) / 2;
        median_of_medians_select(first, mid, medians_end, comp);
        const auto pivot = *mid;
        const auto [equal_begin, equal_end] = mom_detail::partition3(first, last, pivot, comp);
        if (nth < equal_begin)
            last = equal_begin;
        else if (nth >= equal_end)
            first = equal_end;
        else
            return;
    }
    mom_detail::insertion_sort(first, last, comp);
}

template <class It>
void median_of_medians_select(It first, It nth, It last) {
    median_of_medians_select(first, nth, last, std::less<>());
}

}  // namespace raybench
