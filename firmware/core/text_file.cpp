#include "firmware/core/text_file.hpp"

#include <cstdio>

namespace exo {

bool read_text_file(const char* path, std::string& out, char* err, std::size_t err_size, std::size_t max_bytes) {
  out.clear();
  std::FILE* f = std::fopen(path, "rb");
  if (!f) {
    std::snprintf(err, err_size, "%s: cannot open the file", path);
    return false;
  }
  char buf[4096];
  std::size_t n = 0;
  bool over = false;
  // One byte past the limit is enough to know: an endless device stops here.
  while (!over && (n = std::fread(buf, 1, sizeof buf, f)) > 0) {
    if (out.size() + n > max_bytes) over = true;
    else out.append(buf, n);
  }
  const bool failed = std::ferror(f) != 0;  // a directory, a read error
  std::fclose(f);
  if (failed) {
    std::snprintf(err, err_size, "%s: cannot read the file", path);
    out.clear();
    return false;
  }
  if (over) {
    std::snprintf(err, err_size, "%s: over %zu bytes, not a scene or scenario file", path, max_bytes);
    out.clear();
    return false;
  }
  return true;
}

}  // namespace exo
