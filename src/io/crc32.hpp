#pragma once
#include <cstddef>
#include <cstdint>

namespace mp::io {

// CRC-32 (IEEE 802.3, the polynomial of zip and PNG); `crc` chains calls.
uint32_t crc32(const void* data, size_t size, uint32_t crc = 0);

}  // namespace mp::io
