#pragma once
// Flush-to-zero and denormals-are-zero for the calling thread, for as long as
// the guard lives. Embree recommends both on its tracing threads; raybench
// sets them on every tracing thread of every structure, so no structure is
// timed with denormal stalls another is spared.
#include <xmmintrin.h>
#include <pmmintrin.h>

namespace raybench {

class ScopedFlushDenormals {
public:
    ScopedFlushDenormals() : saved_(_mm_getcsr()) {
        _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
        _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
    }
    ~ScopedFlushDenormals() { _mm_setcsr(saved_); }
    ScopedFlushDenormals(const ScopedFlushDenormals&) = delete;
    ScopedFlushDenormals& operator=(const ScopedFlushDenormals&) = delete;

private:
    unsigned saved_;
};

}  // namespace raybench
