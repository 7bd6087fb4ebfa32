#pragma once
// The checkpoint file format: a versioned, checksummed sequence of named fields, written
// atomically (temporary file, fsync, rename, fsync of the directory) so that a crash during a save
// leaves the previous checkpoint intact.
//
// Layout (little-endian):
//   magic "HUDORCKP" (8 bytes) | format version u32 | payload size u64 | FNV-1a 64 of payload u64 |
//   payload: fields, each  name length u16 | name | data size u64 | data.
// The reader checks magic, version, size and checksum before it parses anything, then checks
// every field's name and size, so a refused file names the file and the field.

#include <bit>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>

#include <Eigen/Core>

#include "hudor/core/files.hpp"
#include "hudor/policy/error.hpp"
#include "hudor/policy/rng.hpp"

namespace hudor::policy {

static_assert(std::endian::native == std::endian::little, "hudor checkpoints are little-endian");

/// The version this build writes and reads; bump it whenever a field changes.
inline constexpr std::uint32_t k_checkpoint_version = 1;
inline constexpr char k_checkpoint_magic[8] = {'H', 'U', 'D', 'O', 'R', 'C', 'K', 'P'};
inline constexpr std::size_t k_checkpoint_header_bytes = 8 + 4 + 8 + 8;

/// FNV-1a 64 over a byte range.
inline std::uint64_t fnv1a64(const void* data, std::size_t n, std::uint64_t hash = 0xcbf29ce484222325ULL) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    hash ^= p[i];
    hash *= 0x100000001b3ULL;
  }
  return hash;
}

/// Collects named fields in memory, then writes them to a file atomically.
class CheckpointWriter {
 public:
  void bytes(std::string_view name, const void* data, std::size_t n) {
    const auto len = static_cast<std::uint16_t>(name.size());
    append(&len, sizeof(len));
    append(name.data(), name.size());
    const auto size = static_cast<std::uint64_t>(n);
    append(&size, sizeof(size));
    append(data, n);
  }

  template <class T>
    requires std::is_trivially_copyable_v<T>
  void value(std::string_view name, const T& v) {
    bytes(name, &v, sizeof(T));
  }

  void text(std::string_view name, std::string_view s) { bytes(name, s.data(), s.size()); }

  /// A dense matrix: its shape (two int64) in "<name>.shape", then its coefficients.
  template <class Derived>
  void matrix(std::string_view name, const Eigen::DenseBase<Derived>& m) {
    const std::int64_t shape[2] = {static_cast<std::int64_t>(m.rows()), static_cast<std::int64_t>(m.cols())};
    bytes(std::string(name) + ".shape", shape, sizeof(shape));
    const typename Derived::PlainObject plain = m;
    bytes(name, plain.data(), sizeof(typename Derived::Scalar) * static_cast<std::size_t>(plain.size()));
  }

  void rng(std::string_view name, const Rng& r) {
    const Rng::State& s = r.state();
    bytes(std::string(name) + ".s", s.s.data(), sizeof(s.s));
    value(std::string(name) + ".spare_normal", s.spare_normal);
    value(std::string(name) + ".has_spare", s.has_spare);
  }

  [[nodiscard]] const std::string& payload() const { return payload_; }

  /// Writes header + payload to `path` through a temporary file in the same directory, fsyncs
  /// it and renames it over `path`: readers see the old file or the new one, never a mixture.
  void write_file(const std::filesystem::path& path) const {
    std::string file;
    file.reserve(k_checkpoint_header_bytes + payload_.size());
    file.append(k_checkpoint_magic, 8);
    const std::uint32_t version = k_checkpoint_version;
    file.append(reinterpret_cast<const char*>(&version), sizeof(version));
    const auto size = static_cast<std::uint64_t>(payload_.size());
    file.append(reinterpret_cast<const char*>(&size), sizeof(size));
    const std::uint64_t sum = fnv1a64(payload_.data(), payload_.size());
    file.append(reinterpret_cast<const char*>(&sum), sizeof(sum));
    file.append(payload_);

    write_file_atomically<PolicyError>(path, file);
  }

 private:
  void append(const void* p, std::size_t n) {
    if (n > 0) payload_.append(static_cast<const char*>(p), n);
  }
  std::string payload_;
};

/// Reads a checkpoint written by CheckpointWriter; every mismatch throws PolicyError naming the
/// file and the field.
class CheckpointReader {
 public:
  /// Reads and verifies the whole file (magic, version, size, checksum).
  explicit CheckpointReader(const std::filesystem::path& path) : path_(path.string()) {
    if (const std::string problem = input_file_problem(path); !problem.empty()) throw error("file", problem);
    const std::string file = read_file<PolicyError>(path);
    if (file.size() < k_checkpoint_header_bytes)
      throw error("header", "truncated: " + std::to_string(file.size()) + " bytes, the header alone needs " +
                                std::to_string(k_checkpoint_header_bytes));
    if (std::memcmp(file.data(), k_checkpoint_magic, 8) != 0) throw error("magic", "not a hudor checkpoint");
    std::uint32_t version = 0;
    std::memcpy(&version, file.data() + 8, sizeof(version));
    if (version != k_checkpoint_version)
      throw error("version", "is " + std::to_string(version) + ", this build reads version " +
                                 std::to_string(k_checkpoint_version));
    std::uint64_t size = 0;
    std::uint64_t sum = 0;
    std::memcpy(&size, file.data() + 12, sizeof(size));
    std::memcpy(&sum, file.data() + 20, sizeof(sum));
    const std::uint64_t have = file.size() - k_checkpoint_header_bytes;
    if (have != size)
      throw error("payload", (have < size ? "truncated: the header announces " : "has trailing bytes: the header announces ") +
                                 std::to_string(size) + " bytes, the file holds " + std::to_string(have));
    payload_ = file.substr(k_checkpoint_header_bytes);
    const std::uint64_t computed = fnv1a64(payload_.data(), payload_.size());
    if (computed != sum)
      throw error("checksum", "mismatch (stored " + std::to_string(sum) + ", computed " + std::to_string(computed) +
                                  "): the file is corrupt");
  }

  /// Reads fields from a payload in memory (CheckpointWriter::payload(): a message between
  /// processes, experiment/mpi_training.hpp); `source` names it in errors as a file's path would.
  [[nodiscard]] static CheckpointReader from_payload(std::string payload, std::string source) {
    CheckpointReader r;
    r.path_ = std::move(source);
    r.payload_ = std::move(payload);
    return r;
  }

  [[nodiscard]] const std::string& path() const { return path_; }

  /// An error naming this file and a field.
  [[nodiscard]] PolicyError error(std::string_view field, const std::string& what) const {
    return PolicyError("checkpoint '" + path_ + "': field '" + std::string(field) + "' " + what);
  }

  /// Reads the next field, which must be called `name` and hold exactly n bytes.
  void bytes(std::string_view name, void* data, std::size_t n) {
    const std::string_view view = next(name);
    if (view.size() != n)
      throw error(name, "holds " + std::to_string(view.size()) + " bytes, expected " + std::to_string(n));
    if (n > 0) std::memcpy(data, view.data(), n);  // an empty matrix's data() may be null
  }

  template <class T>
    requires std::is_trivially_copyable_v<T>
  T value(std::string_view name) {
    T v;
    bytes(name, &v, sizeof(T));
    return v;
  }

  std::string text(std::string_view name) { return std::string(next(name)); }

  /// Reads a matrix that must have the shape `rows` x `cols` (-1: any), resizing m.
  template <class Derived>
  void matrix(std::string_view name, Eigen::PlainObjectBase<Derived>& m, Eigen::Index rows, Eigen::Index cols) {
    std::int64_t shape[2] = {0, 0};
    bytes(std::string(name) + ".shape", shape, sizeof(shape));
    if ((rows >= 0 && shape[0] != rows) || (cols >= 0 && shape[1] != cols) || shape[0] < 0 || shape[1] < 0)
      throw error(name, "has shape " + std::to_string(shape[0]) + " x " + std::to_string(shape[1]) + ", expected " +
                            (rows >= 0 ? std::to_string(rows) : std::string("any")) + " x " +
                            (cols >= 0 ? std::to_string(cols) : std::string("any")));
    // A corrupt shape must not size an allocation: the coefficients have to fit in what is left.
    const std::uint64_t scalars_left = (payload_.size() - pos_) / sizeof(typename Derived::Scalar);
    if (shape[0] > 0 && static_cast<std::uint64_t>(shape[1]) > scalars_left / static_cast<std::uint64_t>(shape[0]))
      throw error(name, "has shape " + std::to_string(shape[0]) + " x " + std::to_string(shape[1]) + ", more coefficients than the file holds");
    m.resize(shape[0], shape[1]);
    bytes(name, m.data(), sizeof(typename Derived::Scalar) * static_cast<std::size_t>(m.size()));
  }

  void rng(std::string_view name, Rng& r) {
    Rng::State s;
    bytes(std::string(name) + ".s", s.s.data(), sizeof(s.s));
    s.spare_normal = value<double>(std::string(name) + ".spare_normal");
    s.has_spare = value<std::uint8_t>(std::string(name) + ".has_spare");
    r.set_state(s);
  }

  /// Checks that an integer read from the file matches the configuration it is loaded into.
  template <class T>
  void expect(std::string_view name, T expected) {
    const T got = value<T>(name);
    if (got != expected)
      throw error(name, "is " + std::to_string(got) + ", the learner is configured with " + std::to_string(expected));
  }

  /// Whether the next field is called name (a file of an earlier layout may lack a field).
  [[nodiscard]] bool next_is(std::string_view name) const {
    std::uint16_t len = 0;
    if (payload_.size() - pos_ < sizeof(len)) return false;
    std::memcpy(&len, payload_.data() + pos_, sizeof(len));
    return payload_.size() - pos_ - sizeof(len) >= len && std::string_view(payload_.data() + pos_ + sizeof(len), len) == name;
  }

  /// Every field must have been read.
  void finish() const {
    if (pos_ != payload_.size())
      throw error("end", "unexpected: " + std::to_string(payload_.size() - pos_) + " unread bytes");
  }

 private:
  CheckpointReader() = default;
  std::string_view next(std::string_view name) {
    std::uint16_t len = 0;
    need(name, sizeof(len));
    std::memcpy(&len, payload_.data() + pos_, sizeof(len));
    pos_ += sizeof(len);
    need(name, len);
    const std::string_view found(payload_.data() + pos_, len);
    pos_ += len;
    if (found != name) throw error(name, "expected, found field '" + printable(found) + "'");
    std::uint64_t size = 0;
    need(name, sizeof(size));
    std::memcpy(&size, payload_.data() + pos_, sizeof(size));
    pos_ += sizeof(size);
    need(name, size);
    const std::string_view view(payload_.data() + pos_, size);
    pos_ += size;
    return view;
  }
  void need(std::string_view name, std::uint64_t n) const {
    if (payload_.size() - pos_ < n) throw error(name, "runs past the end of the payload");
  }

  std::string path_;
  std::string payload_;
  std::size_t pos_ = 0;
};

}  // namespace hudor::policy
