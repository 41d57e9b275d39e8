#include "skip_cache.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>
#include <thread>

namespace simpnet::detail {
namespace {

constexpr const char* kHeader = "simpnet-self-collision-skip 1";

constexpr const char* kPrefix = "self_collision_";

/// The file body (everything the checksum covers): header, key, link names, pairs.
std::string body(std::uint64_t key, const std::vector<std::string>& link_names,
                 const std::vector<std::pair<int, int>>& pairs) {
  std::ostringstream out;
  out << kHeader << "\nkey " << hex64(key) << "\nlinks " << link_names.size() << '\n';
  for (const auto& name : link_names) out << name << '\n';
  out << "pairs " << pairs.size() << '\n';
  for (const auto& [a, b] : pairs) out << a << ' ' << b << '\n';
  return out.str();
}

/// Keeps the folder at kMaxSkipCacheEntries files named `prefix`..., dropping the oldest: every
/// distinct URDF text is an entry (a fuzzer or a script writing variants must not fill the disk).
void prune_cache(const std::string& dir, const std::string& prefix) {
  std::error_code ec;
  std::vector<std::pair<std::filesystem::file_time_type, std::filesystem::path>> entries;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) == 0 && name.size() > 4 && name.substr(name.size() - 4) == ".txt")
      entries.emplace_back(e.last_write_time(ec), e.path());
  }
  if (entries.size() <= kMaxSkipCacheEntries) return;
  std::sort(entries.begin(), entries.end());
  for (std::size_t i = 0; i + kMaxSkipCacheEntries < entries.size(); ++i)
    std::filesystem::remove(entries[i].second, ec);
}

}  // namespace

std::uint64_t fnv1a64(const std::string& text) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

std::string skip_cache_dir() {
  if (const char* dir = std::getenv("SIMPNET_CACHE_DIR"); dir && *dir) return dir;
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) return std::string(xdg) + "/simpnet";
  if (const char* home = std::getenv("HOME"); home && *home) return std::string(home) + "/.cache/simpnet";
  return "";
}

std::string hex64(std::uint64_t v) {
  char buffer[17];
  std::snprintf(buffer, sizeof buffer, "%016llx", static_cast<unsigned long long>(v));
  return buffer;
}

std::string cache_file(const std::string& dir, const std::string& prefix, std::uint64_t key) {
  return dir + "/" + prefix + hex64(key) + ".txt";
}

std::string skip_cache_path(const std::string& dir, std::uint64_t key) { return cache_file(dir, kPrefix, key); }

std::optional<std::string> load_cache_text(const std::string& dir, const std::string& prefix, std::uint64_t key) {
  if (dir.empty()) return std::nullopt;
  std::ifstream in(cache_file(dir, prefix, key), std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  if (text.size() > (std::size_t{64} << 20)) return std::nullopt;
  // The last line is "checksum <hex of the body before it>".
  const auto tail = text.rfind("checksum ");
  if (tail == std::string::npos || text != text.substr(0, tail) + "checksum " +
                                               hex64(fnv1a64(text.substr(0, tail))) + "\n")
    return std::nullopt;
  return text.substr(0, tail);
}

bool store_cache_text(const std::string& dir, const std::string& prefix, std::uint64_t key,
                      const std::string& body) {
  if (dir.empty()) return false;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return false;
  const std::string target = cache_file(dir, prefix, key);
  // Unique per process and thread, so concurrent loaders never write the same temporary file.
  const std::string temporary =
      target + ".tmp" + std::to_string(::getpid()) + "-" +
      hex64(std::hash<std::thread::id>{}(std::this_thread::get_id()));
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    out << body << "checksum " << hex64(fnv1a64(body)) << '\n';
    out.flush();
    if (!out) {
      std::filesystem::remove(temporary, ec);
      return false;
    }
  }
  std::filesystem::rename(temporary, target, ec);
  if (ec) {
    std::filesystem::remove(temporary, ec);
    return false;
  }
  prune_cache(dir, prefix);
  return true;
}

std::optional<std::vector<std::pair<int, int>>> load_skip_cache(
    const std::string& dir, std::uint64_t key, const std::vector<std::string>& link_names) {
  const auto text = load_cache_text(dir, kPrefix, key);
  if (!text) return std::nullopt;
  std::istringstream lines(*text);
  std::string line;
  std::size_t count = 0;
  if (!std::getline(lines, line) || line != kHeader) return std::nullopt;
  if (!std::getline(lines, line) || line != "key " + hex64(key)) return std::nullopt;
  if (!std::getline(lines, line) || line != "links " + std::to_string(link_names.size()))
    return std::nullopt;
  for (const auto& name : link_names)
    if (!std::getline(lines, line) || line != name) return std::nullopt;
  if (!std::getline(lines, line) || std::sscanf(line.c_str(), "pairs %zu", &count) != 1 ||
      line != "pairs " + std::to_string(count))
    return std::nullopt;
  const int n = static_cast<int>(link_names.size());
  if (count > static_cast<std::size_t>(n) * static_cast<std::size_t>(n)) return std::nullopt;
  std::vector<std::pair<int, int>> pairs;
  for (std::size_t i = 0; i < count; ++i) {
    int a = -1, b = -1;
    if (!std::getline(lines, line) || std::sscanf(line.c_str(), "%d %d", &a, &b) != 2 ||
        line != std::to_string(a) + ' ' + std::to_string(b))
      return std::nullopt;
    if (a < 0 || b <= a || b >= n || (!pairs.empty() && !(pairs.back() < std::make_pair(a, b))))
      return std::nullopt;
    pairs.emplace_back(a, b);
  }
  if (std::getline(lines, line)) return std::nullopt;  // trailing content
  return pairs;
}

bool store_skip_cache(const std::string& dir, std::uint64_t key,
                      const std::vector<std::string>& link_names,
                      const std::vector<std::pair<int, int>>& pairs) {
  return store_cache_text(dir, kPrefix, key, body(key, link_names, pairs));
}

}  // namespace simpnet::detail
