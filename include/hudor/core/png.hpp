#pragma once
// Whether bytes are a whole PNG file, checked before a decoder sees them: the signature, every
// chunk's length within the file and its CRC, IHDR first, IEND last. A file cut short (a copy
// interrupted, a full disk) or corrupted is refused with its reason instead of reaching libpng,
// which would print its own line on stderr before any message of ours. Dependency-free.

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace hudor {

namespace internal {

[[nodiscard]] constexpr std::array<std::uint32_t, 256> crc32_table() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t n = 0; n < 256; ++n) {
    std::uint32_t c = n;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    table[n] = c;
  }
  return table;
}

/// The CRC-32 of PNG chunks (ISO 3309, as zlib's crc32).
[[nodiscard]] inline std::uint32_t crc32(std::string_view bytes) {
  static constexpr std::array<std::uint32_t, 256> table = crc32_table();
  std::uint32_t c = 0xFFFFFFFFu;
  for (const char b : bytes) c = table[(c ^ static_cast<unsigned char>(b)) & 0xFF] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

[[nodiscard]] inline std::uint32_t big_endian32(std::string_view bytes, std::size_t at) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(bytes[at + i]);
  return v;
}

}  // namespace internal

/// What is wrong with bytes as a PNG file ("" when nothing is): e.g. "truncated: chunk IDAT at
/// byte 33 announces 9000 bytes, the file ends 412 bytes later".
[[nodiscard]] inline std::string png_problem(std::string_view bytes) {
  static constexpr std::string_view signature("\x89PNG\r\n\x1a\n", 8);
  if (bytes.size() < signature.size() || bytes.substr(0, signature.size()) != signature) return "not a PNG file (no PNG signature)";
  std::size_t at = signature.size();
  bool first = true;
  while (true) {
    if (bytes.size() - at < 12)
      return "truncated: the file ends at byte " + std::to_string(bytes.size()) + " before its IEND chunk (a copy cut short?)";
    const std::uint64_t length = internal::big_endian32(bytes, at);
    const std::string type(bytes.substr(at + 4, 4));
    if (bytes.size() - at - 12 < length)
      return "truncated: chunk " + type + " at byte " + std::to_string(at) + " announces " + std::to_string(length) + " bytes, the file ends " +
             std::to_string(bytes.size() - at - 12) + " bytes after its header";
    if (first && type != "IHDR") return "chunk " + type + " at byte " + std::to_string(at) + " comes before IHDR";
    first = false;
    const std::uint32_t stored = internal::big_endian32(bytes, at + 8 + static_cast<std::size_t>(length));
    if (internal::crc32(bytes.substr(at + 4, 4 + static_cast<std::size_t>(length))) != stored)
      return "chunk " + type + " at byte " + std::to_string(at) + " fails its CRC check: the file is corrupt";
    at += 12 + static_cast<std::size_t>(length);
    if (type == "IEND") return {};
  }
}

}  // namespace hudor
