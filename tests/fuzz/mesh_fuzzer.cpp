// read_mesh on arbitrary bytes, as a file of the format RAYBENCH_FUZZ_EXTENSION
// names (one target per format: fuzz_obj, fuzz_off, fuzz_ply, fuzz_stl).
#include "datasets_gen/mesh_io.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    return raybench::fuzz::read_as_file<raybench::MeshFileError>(data, size, RAYBENCH_FUZZ_EXTENSION,
                                                                 raybench::read_mesh);
}
