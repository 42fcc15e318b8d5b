#include "harness/bench/instructions.h"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>
#include <valgrind/callgrind.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

extern char** environ;

namespace raybench {

void check_countable() {
#ifdef __AVX512F__
    throw std::runtime_error(
        "bench --instructions: this raybench is compiled with AVX-512 (RAYBENCH_AVX512=ON), which valgrind does not "
        "emulate; count with a build without it (-DRAYBENCH_AVX512=OFF, the default)");
#endif
}

bool under_valgrind() { return RUNNING_ON_VALGRIND != 0; }

void count_instructions_of(const std::string& name, const std::function<void()>& work) {
    // Instrumenting only here keeps the rest of the run (reading the scene,
    // the cache) at valgrind's uninstrumented speed; zeroing first leaves
    // in the dump this work's instructions alone.
    CALLGRIND_START_INSTRUMENTATION;
    CALLGRIND_ZERO_STATS;
    work();
    CALLGRIND_DUMP_STATS_AT(name.c_str());
    CALLGRIND_STOP_INSTRUMENTATION;
}

namespace {

/// A temporary folder, removed with what it holds.
struct TempDir {
    std::filesystem::path path;
    TempDir() {
        std::string templ = (std::filesystem::temp_directory_path() / "raybench-callgrind-XXXXXX").string();
        if (!mkdtemp(templ.data())) throw std::runtime_error(templ + ": " + std::strerror(errno));
        path = templ;
    }
    ~TempDir() {
        std::error_code ignored;
        std::filesystem::remove_all(path, ignored);
    }
};

/// Why valgrind failed, in a line: the first line of its log that says so.
std::string valgrind_reason(const std::filesystem::path& log) {
    std::ifstream in(log);
    for (std::string line; std::getline(in, line);) {
        if (line.find("unhandled instruction bytes") != std::string::npos)
            return "valgrind met an instruction it does not emulate (" + line.substr(line.find("0x")) + ")";
        if (const auto at = line.find("valgrind: "); at != std::string::npos) return line.substr(at);
    }
    return "valgrind failed (its messages are above)";
}

}  // namespace

CountedRun run_counted(const std::vector<std::string>& args) {
    TempDir dir;
    const std::filesystem::path log = dir.path / "valgrind.log";
    std::vector<std::string> command = {"valgrind", "--tool=callgrind", "--instr-atstart=no",
                                        "--callgrind-out-file=" + (dir.path / "callgrind.out").string(),
                                        "--log-file=" + log.string(),
                                        // resolved here: in valgrind's launcher it would name valgrind
                                        std::filesystem::read_symlink("/proc/self/exe").string()};
    command.insert(command.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& a : command) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_t pid = 0;
    if (const int e = posix_spawnp(&pid, "valgrind", nullptr, nullptr, argv.data(), environ); e != 0)
        throw std::runtime_error(std::string("bench --instructions: cannot start valgrind (") + std::strerror(e) +
                                 "); it is Debian's package valgrind");
    int status = 0;
    while (waitpid(pid, &status, 0) < 0)
        if (errno != EINTR) throw std::runtime_error(std::string("waitpid: ") + std::strerror(errno));
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
        throw std::runtime_error("bench --instructions: " + valgrind_reason(log));

    // Each client-request dump is its own file: `desc: Trigger: Client
    // Request: <name>` and, with the default event Ir, `totals: <count>`.
    CountedRun run;
    std::ifstream log_text(log);
    for (std::string line; std::getline(log_text, line) && run.valgrind.empty();)
        if (const auto at = line.find("Using Valgrind-"); at != std::string::npos)
            run.valgrind = line.substr(at + 6, line.find(' ', at + 6) - (at + 6));
    for (const auto& entry : std::filesystem::directory_iterator(dir.path)) {
        std::ifstream in(entry.path());
        std::string name, totals;
        for (std::string line; std::getline(in, line);) {
            if (line.starts_with("desc: Trigger: Client Request: ")) name = line.substr(31);
            else if (line.starts_with("totals: ")) totals = line.substr(8);
        }
        const auto space = name.find(' ');
        if (space == std::string::npos || totals.empty()) continue;  // the dump at exit, the log
        const std::size_t index = std::stoul(name.substr(space + 1));
        const std::uint64_t value = std::stoull(totals);
        if (name.starts_with("build ")) run.counts[index].build = value;
        else if (name.starts_with("trace ")) run.counts[index].trace = value;
    }
    return run;
}

}  // namespace raybench
