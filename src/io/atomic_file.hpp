#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace mp::io {

// Writes `bytes` to `path` so that a reader sees either the old file or the
// whole new one: the data goes to a temporary file beside it, is flushed to
// disk, then renamed over `path`. Throws std::runtime_error naming the path.
void writeFileAtomic(const std::string& path, const void* data, size_t size);
void writeFileAtomic(const std::string& path, const std::string& text);

// Reads a whole file; throws std::runtime_error naming the path and the reason.
std::vector<uint8_t> readFile(const std::string& path);

}  // namespace mp::io
