#include "scene_cache.h"

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <type_traits>

#include "atomic_file.h"

namespace raybench {
namespace {

constexpr char magic[8] = {'R', 'B', 'C', 'A', 'C', 'H', 'E', '1'};

/// FNV-1a, 64 bits: stable across machines and standard libraries (unlike
/// std::hash), which is all a file name needs.
std::uint64_t fnv1a(const std::string& s) {
    std::uint64_t h = 0xcbf29ce484222325ull;
    for (unsigned char c : s) h = (h ^ c) * 0x100000001b3ull;
    return h;
}

template <class T>
void write_array(std::ostream& out, const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const std::uint64_t n = v.size();
    out.write(reinterpret_cast<const char*>(&n), sizeof n);
    out.write(reinterpret_cast<const char*>(v.data()), std::streamsize(n * sizeof(T)));
}

template <class T>
bool read_array(std::istream& in, std::vector<T>& v) {
    std::uint64_t n = 0;
    if (!in.read(reinterpret_cast<char*>(&n), sizeof n) || n > (std::uint64_t(1) << 40) / sizeof(T)) return false;
    v.resize(n);
    return bool(in.read(reinterpret_cast<char*>(v.data()), std::streamsize(n * sizeof(T))));
}

}  // namespace

std::filesystem::path SceneCache::default_dir() {
    if (const char* dir = std::getenv("RAYBENCH_CACHE"); dir && *dir) return dir;
    if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) return std::filesystem::path(xdg) / "raybench";
    if (const char* home = std::getenv("HOME"); home && *home)
        return std::filesystem::path(home) / ".cache" / "raybench";
    return std::filesystem::temp_directory_path() / "raybench-cache";
}

SceneCache::SceneCache(std::filesystem::path dir) : dir_(std::move(dir)) {
    std::filesystem::create_directories(dir_);
}

std::filesystem::path SceneCache::entry_path(const std::string& description) const {
    char name[32];
    std::snprintf(name, sizeof name, "%016llx.bin", static_cast<unsigned long long>(fnv1a(description)));
    return dir_ / name;
}

template <class... Arrays>
bool SceneCache::load(const std::string& description, Arrays&... arrays) {
    std::ifstream in(entry_path(description), std::ios::binary);
    if (!in) return false;
    char m[sizeof magic];
    std::vector<char> stored;
    if (!in.read(m, sizeof m) || std::memcmp(m, magic, sizeof m) != 0 || !read_array(in, stored)) return false;
    if (std::string(stored.begin(), stored.end()) != description) return false;
    return (read_array(in, arrays) && ...);
}

template <class... Arrays>
void SceneCache::store(const std::string& description, const Arrays&... arrays) {
    AtomicFile file(entry_path(description).string(), std::ios::binary);
    file.stream().write(magic, sizeof magic);
    write_array(file.stream(), std::vector<char>(description.begin(), description.end()));
    (write_array(file.stream(), arrays), ...);
    file.commit();
}

template <class T>
std::vector<T> SceneCache::cached_array(const std::string& description, const std::function<std::vector<T>()>& make) {
    std::vector<T> v;
    if (load(description, v)) {
        ++found_;
        return v;
    }
    v = make();
    store(description, v);
    ++made_;
    return v;
}

Mesh SceneCache::mesh(const std::string& description, const std::function<Mesh()>& make) {
    std::vector<Vec3f> vertices;
    std::vector<TriangleIndices> indices;
    if (load(description, vertices, indices)) {
        ++found_;
        return Mesh(std::move(vertices), std::move(indices));
    }
    Mesh m = make();
    store(description, m.vertices(), m.indices());
    ++made_;
    return m;
}

std::vector<Ray> SceneCache::rays(const std::string& d, const std::function<std::vector<Ray>()>& make) {
    return cached_array(d, make);
}
std::vector<Hit> SceneCache::hits(const std::string& d, const std::function<std::vector<Hit>()>& make) {
    return cached_array(d, make);
}
std::vector<std::uint8_t> SceneCache::flags(const std::string& d,
                                            const std::function<std::vector<std::uint8_t>()>& make) {
    return cached_array(d, make);
}

}  // namespace raybench
