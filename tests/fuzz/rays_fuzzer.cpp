// read_rays on arbitrary bytes (the RAYS file, DESIGN.md "RAYS").
#include "datasets_gen/rays/ray_io.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    return raybench::fuzz::read_as_file<raybench::RayFileError>(data, size, ".csv", raybench::read_rays);
}
