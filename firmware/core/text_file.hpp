// Reading a configuration file (a scene or a sim scenario, TOML) whole, with a size limit: a
// path such as /dev/zero or a log file given by mistake is refused with a clear message instead
// of growing a string until the allocation fails. Never inside a task (it allocates).
#pragma once
#include <cstddef>
#include <string>

namespace exo {

// Scene and scenario files are a few kB (the largest shipped, an experiment's, is ~21 kB).
inline constexpr std::size_t kMaxConfigFileBytes = 64 * 1024;

// false with "<path>: cannot open" or "<path>: over <max> bytes ..." in err (err_size chars).
bool read_text_file(const char* path, std::string& out, char* err, std::size_t err_size,
                    std::size_t max_bytes = kMaxConfigFileBytes);

}  // namespace exo
