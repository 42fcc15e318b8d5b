#pragma once
// How busy the machine was while a benchmark ran, from Linux's /proc: the
// load average, and the CPU time the hypervisor gave to other guests (steal).
// Both are recorded beside every repetition so that a slow one can be told
// from a busy machine; neither is used to correct a time.
#include <fstream>
#include <string>

namespace raybench {

/// The machine's CPU time so far (all CPUs, in clock ticks), and how much of
/// it was stolen: the first line of /proc/stat. Zero where it cannot be read.
struct CpuTimes {
    double total = 0, steal = 0;

    static CpuTimes now() {
        std::ifstream in("/proc/stat");
        std::string cpu;
        // user nice system idle iowait irq softirq steal (guest time is
        // already inside user and nice, so it is not added again).
        double fields[8] = {};
        in >> cpu;
        for (double& f : fields) in >> f;
        CpuTimes t;
        if (!in || cpu != "cpu") return t;
        for (double f : fields) t.total += f;
        t.steal = fields[7];
        return t;
    }

    /// The stolen share of the CPU time between `start` and this sample.
    double steal_fraction_since(const CpuTimes& start) const {
        const double total_delta = total - start.total;
        return total_delta > 0 ? (steal - start.steal) / total_delta : 0.0;
    }
};

/// The 1-minute load average (/proc/loadavg); -1 where it cannot be read.
inline double load_average() {
    std::ifstream in("/proc/loadavg");
    double one_minute = -1;
    in >> one_minute;
    return in ? one_minute : -1.0;
}

}  // namespace raybench
