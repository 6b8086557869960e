// CRC32C (Castagnoli polynomial 0x1EDC6F41, reflected 0x82F63B78), the checksum of every
// .mcs chunk (spec/FORMAT.md, "Conventions"). Same definition as iSCSI (RFC 3720) and
// zstd's frame checksum family; check value crc32c("123456789") = 0xE3069283.
#pragma once

#include <cstddef>
#include <cstdint>

namespace mc::fmt {

// CRC of `size` bytes, continuing from a previous `crc32c()` result (0 to start).
uint32_t crc32c(const void* data, size_t size, uint32_t previous = 0);

}  // namespace mc::fmt
