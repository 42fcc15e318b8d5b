#include "datasets_gen/scene_cache.h"

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string_view>
#include <type_traits>

#include "datasets_gen/atomic_file.h"

namespace raybench {
namespace {

// An entry is the magic, the body (the description and the arrays, each
// length-prefixed) and the FNV-1a hash of the body, so that a damaged body
// (a flipped byte, a cut or extended file) reads as a miss, never as data.
constexpr char magic[8] = {'R', 'B', 'C', 'A', 'C', 'H', 'E', '2'};

/// FNV-1a, 64 bits: stable across machines and standard libraries (unlike
/// std::hash), which is all a file name and a damage check need.
std::uint64_t fnv1a(std::string_view s) {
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
    std::ifstream file(entry_path(description), std::ios::binary);
    if (!file) return false;
    const std::string text((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
    std::uint64_t hash = 0;
    if (text.size() < sizeof magic + sizeof hash || std::memcmp(text.data(), magic, sizeof magic) != 0) return false;
    const std::string_view body(text.data() + sizeof magic, text.size() - sizeof magic - sizeof hash);
    std::memcpy(&hash, body.data() + body.size(), sizeof hash);
    if (hash != fnv1a(body)) return false;
    std::istringstream in{std::string(body)};
    std::vector<char> stored;
    if (!read_array(in, stored) || std::string(stored.begin(), stored.end()) != description) return false;
    return (read_array(in, arrays) && ...) && in.peek() == std::char_traits<char>::eof();
}

template <class... Arrays>
void SceneCache::store(const std::string& description, const Arrays&... arrays) {
    std::ostringstream body;
    write_array(body, std::vector<char>(description.begin(), description.end()));
    (write_array(body, arrays), ...);
    const std::string text = body.str();
    const std::uint64_t hash = fnv1a(text);
    AtomicFile file(entry_path(description).string(), std::ios::binary);
    file.stream().write(magic, sizeof magic);
    file.stream().write(text.data(), std::streamsize(text.size()));
    file.stream().write(reinterpret_cast<const char*>(&hash), sizeof hash);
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
