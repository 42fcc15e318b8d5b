#include "harness/context.h"

#include <sys/utsname.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <thread>

#include "datasets_gen/mesh_io.h"
#include "harness/build_info.h"
#if RAYBENCH_WITH_CGAL
#include "accels/external/cgal_accel.h"
#endif
#if RAYBENCH_WITH_EMBREE
#include "accels/external/embree_accel.h"
#endif

namespace raybench {
namespace {

std::string first_line_of(const char* command) {
    std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(command, "r"), pclose);
    if (!pipe) return "";
    char buf[256];
    std::string out = fgets(buf, sizeof buf, pipe.get()) ? buf : "";
    while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
    return out;
}

std::string cpuinfo_field(const std::string& field) {
    std::ifstream in("/proc/cpuinfo");
    for (std::string line; std::getline(in, line);)
        if (line.rfind(field, 0) == 0) {
            const std::size_t colon = line.find(':');
            if (colon != std::string::npos) return line.substr(line.find_first_not_of(' ', colon + 1));
        }
    return "unknown";
}

std::string memory_total() {
    std::ifstream in("/proc/meminfo");
    std::string key, value;
    in >> key >> value;
    return key == "MemTotal:" ? value + " kB" : "unknown";
}

std::string os_release() {
    std::ifstream in("/etc/os-release");
    for (std::string line; std::getline(in, line);)
        if (line.rfind("PRETTY_NAME=", 0) == 0) {
            std::string v = line.substr(12);
            if (v.size() >= 2 && v.front() == '"') v = v.substr(1, v.size() - 2);
            return v;
        }
    utsname u{};
    uname(&u);
    return u.sysname;
}

/// The x86-64 psABI level this binary's code was compiled for, from the
/// compiler's predefined macros (every translation unit shares the flags).
constexpr const char* compiled_isa() {
#if defined(__AVX512F__) && defined(__AVX512BW__) && defined(__AVX512CD__) && defined(__AVX512DQ__) && \
    defined(__AVX512VL__)
    return "x86-64-v4";
#elif defined(__AVX2__) && defined(__BMI2__) && defined(__FMA__) && defined(__F16C__)
    return "x86-64-v3";
#elif defined(__SSE4_2__) && defined(__POPCNT__) && defined(__SSSE3__)
    return "x86-64-v2";
#else
    return "x86-64";
#endif
}

std::string hex64(std::uint64_t h) {
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
    return buf;
}

}  // namespace

std::string cpu_model() { return cpuinfo_field("model name"); }

std::string machine_fingerprint() {
    // Memory is rounded to GiB so that the kernel's reserved pages moving a
    // little between boots does not make a new machine.
    std::istringstream mem(memory_total());
    double kb = 0;
    mem >> kb;
    const std::string identity = cpu_model() + "|" + std::to_string(std::thread::hardware_concurrency()) + "|" +
                                 std::to_string(long(kb / 1048576.0 + 0.5)) + "GiB|" + os_release();
    std::uint64_t h = 0xcbf29ce484222325ull;
    for (unsigned char c : identity) h = (h ^ c) * 0x100000001b3ull;
    return hex64(h);
}

std::vector<std::pair<std::string, std::string>> run_context() {
    std::vector<std::pair<std::string, std::string>> context = {
        {"raybench_commit", RAYBENCH_COMMIT},
        {"raybench_build_type", RAYBENCH_BUILD_TYPE},
        {"raybench_compiler", RAYBENCH_COMPILER},
        {"raybench_cxx_flags", RAYBENCH_CXX_FLAGS},
        {"raybench_isa", compiled_isa()},
        {"cpu_model", cpu_model()},
        {"machine_fingerprint", machine_fingerprint()},
        {"memory_total", memory_total()},
        {"os", os_release()},
        {"openmesh_version", openmesh_version()},
    };
    // The engines compiled in (a build may leave either out).
#if RAYBENCH_WITH_EMBREE
    context.emplace_back("embree_version", embree_version());
    context.emplace_back("embree_isa", embree_native_isa());  // what `isa=native` resolves to; a spec may name another
#endif
#if RAYBENCH_WITH_CGAL
    context.emplace_back("cgal_version", cgal_version());
#endif
    // The source tree moved on since the build (or was never a repository:
    // then nothing is said).
    const std::string compiled = RAYBENCH_COMMIT;
    const std::string head = first_line_of("git -C " RAYBENCH_SOURCE_DIR " rev-parse HEAD 2>/dev/null");
    if (!head.empty() && compiled.substr(0, head.size()) != head) context.emplace_back("raybench_head_at_run", head);
    return context;
}

}  // namespace raybench
