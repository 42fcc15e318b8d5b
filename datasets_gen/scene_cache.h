#pragma once
// An on-disk cache of generated meshes, rays and reference answers, so that
// sweeps do not regenerate them. An entry is keyed by a description string
// that names everything it depends on (generator, parameters, seed, sizes,
// and for rays and reference hits the mesh's own description); changing any
// of them is a different key. Entries are written atomically and store their
// full description, so a hash collision reads as a miss, never as wrong data.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "accels/core/hit.h"
#include "accels/core/mesh.h"
#include "accels/core/ray.h"

namespace raybench {

class SceneCache {
public:
    /// `$RAYBENCH_CACHE`, else `$XDG_CACHE_HOME/raybench`, else `~/.cache/raybench`.
    static std::filesystem::path default_dir();

    explicit SceneCache(std::filesystem::path dir = default_dir());

    Mesh mesh(const std::string& description, const std::function<Mesh()>& make);
    std::vector<Ray> rays(const std::string& description, const std::function<std::vector<Ray>()>& make);
    std::vector<Hit> hits(const std::string& description, const std::function<std::vector<Hit>()>& make);
    std::vector<std::uint8_t> flags(const std::string& description,
                                    const std::function<std::vector<std::uint8_t>()>& make);

    const std::filesystem::path& dir() const { return dir_; }
    /// Entries found and entries made since construction (for tests and logs).
    std::size_t hits_count() const { return found_; }
    std::size_t misses_count() const { return made_; }

private:
    template <class... Arrays>
    bool load(const std::string& description, Arrays&... arrays);
    template <class... Arrays>
    void store(const std::string& description, const Arrays&... arrays);
    template <class T>
    std::vector<T> cached_array(const std::string& description, const std::function<std::vector<T>()>& make);
    std::filesystem::path entry_path(const std::string& description) const;

    std::filesystem::path dir_;
    std::size_t found_ = 0, made_ = 0;
};

}  // namespace raybench
