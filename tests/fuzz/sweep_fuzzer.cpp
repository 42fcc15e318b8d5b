// load_sweep on arbitrary bytes (DESIGN.md "Sweep files").
#include "harness/bench/sweep.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    return raybench::fuzz::read_as_file<raybench::SweepError>(data, size, ".toml", raybench::load_sweep);
}
