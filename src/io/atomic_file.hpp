#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace mp::io {

// Writes `bytes` to `path` so that a reader sees either the old file or the
// whole new one: the data goes to a temporary file beside it, is flushed to
// disk, then renamed over `path`. The temporary file has an unpredictable
// name and is created exclusively (O_EXCL: never an existing file, never
// through a planted symlink). Throws std::runtime_error naming the path.
void writeFileAtomic(const std::string& path, const void* data, size_t size);
void writeFileAtomic(const std::string& path, const std::string& text);

// Reads a whole file; throws std::runtime_error naming the path and the
// reason. A file longer than `maxBytes` is refused, at once when its size
// says so, else (a pipe, a device) as soon as that many bytes are read.
std::vector<uint8_t> readFile(const std::string& path, uint64_t maxBytes = UINT64_MAX);
// At most the first `n` bytes of a file.
std::vector<uint8_t> readFilePrefix(const std::string& path, size_t n);

}  // namespace mp::io
