#pragma once
// Small helpers several test files share.
#include <gtest/gtest.h>

#include <string>

#include "accels/core/mesh.h"

namespace raybench::testing {

inline bool same_mesh(const Mesh& a, const Mesh& b) {
    return a.vertices() == b.vertices() && a.indices() == b.indices();
}

/// The message of the `Error` that `f` must throw (a test failure if it does not).
template <class Error, class F>
std::string error_of(F&& f) {
    try {
        f();
    } catch (const Error& e) {
        return e.what();
    }
    ADD_FAILURE() << "expected an exception";
    return {};
}

}  // namespace raybench::testing
