#pragma once
// Private: the on-disk cache of computed self-collision skip pairs (sampling thousands of
// configurations at every load is what it saves), and the checksummed cache files it and the
// spheres backend's free tables (pair_tables.cpp) are stored in.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace simpnet::detail {

/// Most cache files kept in the folder (the oldest beyond it are removed at each store).
inline constexpr std::size_t kMaxSkipCacheEntries = 256;

/// 64-bit FNV-1a of `text`: stable across runs, compilers and machines (std::hash is not).
std::uint64_t fnv1a64(const std::string& text);

/// The cache folder: $SIMPNET_CACHE_DIR, else $XDG_CACHE_HOME/simpnet, else ~/.cache/simpnet;
/// empty when none can be named (no HOME).
std::string skip_cache_dir();

/// The skip pairs stored under `key` (a hash of everything they depend on), or nothing when the
/// file is missing or does not check out: wrong header, key or link names, a pair out of range
/// or unsorted, a count or checksum that does not match (a truncated or edited file). Never
/// throws for a bad file: the caller recomputes and stores again.
std::optional<std::vector<std::pair<int, int>>> load_skip_cache(
    const std::string& dir, std::uint64_t key, const std::vector<std::string>& link_names);

/// Writes the pairs under `key` atomically (a temporary file renamed over the target), creating
/// the folder, then keeps at most kMaxSkipCacheEntries cache files there (oldest removed). Returns false (and writes nothing) when the folder cannot be made or written: the
/// cache is an optimisation, a read-only home must not stop a robot from loading.
bool store_skip_cache(const std::string& dir, std::uint64_t key,
                      const std::vector<std::string>& link_names,
                      const std::vector<std::pair<int, int>>& pairs);

/// The cache file for `key` in `dir`.
std::string skip_cache_path(const std::string& dir, std::uint64_t key);

/// Lower-case hex of `v`, 16 digits.
std::string hex64(std::uint64_t v);

/// The cache file of `key` among the files named `prefix`... in `dir`: dir/<prefix><hex64>.txt.
std::string cache_file(const std::string& dir, const std::string& prefix, std::uint64_t key);

/// The body of cache_file(dir, prefix, key) (everything before its last line, "checksum <hex64
/// of the body>"), or nothing when `dir` is empty or the file is missing, over 64 MiB or its
/// checksum does not match.
std::optional<std::string> load_cache_text(const std::string& dir, const std::string& prefix, std::uint64_t key);

/// Writes `body` and its checksum line to cache_file(dir, prefix, key) atomically (a temporary
/// file renamed over the target), creating the folder, then keeps at most kMaxSkipCacheEntries
/// files named `prefix`... there (oldest removed). False (nothing written) on any failure.
bool store_cache_text(const std::string& dir, const std::string& prefix, std::uint64_t key,
                      const std::string& body);

}  // namespace simpnet::detail
