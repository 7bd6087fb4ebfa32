#pragma once
// Output files that a kill at any instant leaves either as they were or complete: a file is written
// to a temporary sibling, flushed to disk (fsync) and renamed over its name, so readers see the old
// file or the new one, never a mixture; an append-only log writes whole lines and flushes them; a
// folder of outputs is built beside its place and renamed into it (StagedDirectory). POSIX and the
// standard library only. Every failure throws FileError naming the file and the system's reason.

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "hudor/core/cleanup.hpp"
#include "hudor/core/error.hpp"

namespace hudor {

namespace internal {

[[nodiscard]] inline std::string errno_text(int err) { return std::strerror(err); }

/// Writes all of bytes to fd (retrying short writes and EINTR); false with errno set on failure.
[[nodiscard]] inline bool write_all(int fd, std::string_view bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

/// Makes a rename in dir durable (best effort: some file systems refuse to fsync a folder).
inline void sync_directory(const std::filesystem::path& dir) {
  const std::filesystem::path d = dir.empty() ? std::filesystem::path(".") : dir;
  const int fd = ::open(d.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd >= 0) {
    static_cast<void>(::fsync(fd));
    ::close(fd);
  }
}

/// The marker every temporary name carries: ".tmp-<pid>-<n>" (see remove_stale_temporaries).
inline constexpr std::string_view k_temporary_marker = ".tmp-";

}  // namespace internal

/// A fresh name beside path for its temporary version, keeping path's extension (writers such as
/// cv::imwrite choose the format from it): "reward.png" -> "reward.tmp-<pid>-<n>.png".
[[nodiscard]] inline std::filesystem::path temporary_sibling(const std::filesystem::path& path) {
  static std::atomic<unsigned> counter{0};
  const std::string tag = std::string(internal::k_temporary_marker) + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  return path.parent_path() / (path.stem().string() + tag + path.extension().string());
}

namespace internal {

/// Throws Error (about shown) unless the nearest existing path at or above dir is a folder; with
/// must_exist, dir itself must be that folder.
template <class Error>
void check_folder_path(const std::filesystem::path& dir, const std::filesystem::path& shown, const std::string& what, bool must_exist) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path start = fs::absolute(dir, ec);
  for (fs::path p = start;; p = p.parent_path()) {
    if (fs::exists(p, ec)) {
      if (!fs::is_directory(p, ec)) throw Error(what + " '" + shown.string() + "': '" + p.string() + "' is a file, not a folder");
      if (must_exist && p != start) throw Error(what + " '" + shown.string() + "': folder '" + dir.string() + "' does not exist");
      return;
    }
    if (p.empty() || p == p.parent_path()) return;
  }
}

}  // namespace internal

/// Throws Error unless path can be written as a file: it is not a folder and its folder exists (or,
/// with create_parent, could be created: no ancestor is a file). what names the option or role.
template <class Error = FileError>
void check_writable_file(const std::filesystem::path& path, const std::string& what, bool create_parent = false) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw Error(what + " '" + path.string() + "' is a directory, not a file");
  internal::check_folder_path<Error>(std::filesystem::absolute(path, ec).parent_path(), path, what, !create_parent);
}

/// Throws Error unless folder dir exists or can be created: neither it nor an ancestor is a file.
template <class Error = FileError>
void check_creatable_folder(const std::filesystem::path& dir, const std::string& what) {
  internal::check_folder_path<Error>(dir, dir, what, false);
}

/// Creates folder dir and its parents; throws Error naming it and what stood in the way.
template <class Error = FileError>
void create_folder(const std::filesystem::path& dir, const std::string& what) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(dir, ec)) return;
  check_creatable_folder<Error>(dir, what);
  fs::create_directories(dir, ec);
  if (ec) throw Error(what + " '" + dir.string() + "': cannot create the folder: " + ec.message());
}

/// Writes path atomically with write_to(temporary) doing the writing (an image or video writer, a
/// plotting tool): the temporary is flushed to disk and renamed over path. On any failure, or when
/// write_to leaves no file, the temporary is removed and Error (or write_to's exception) is thrown.
template <class Error = FileError, class WriteTo>
void write_atomically(const std::filesystem::path& path, WriteTo&& write_to) {
  namespace fs = std::filesystem;
  check_writable_file<Error>(path, "output");
  const fs::path tmp = temporary_sibling(path);
  const CleanupRegistration cleanup(tmp);  // removed if a signal ends the process meanwhile
  const auto discard = [&] {
    std::error_code ec;
    fs::remove(tmp, ec);
  };
  try {
    std::forward<WriteTo>(write_to)(tmp);
  } catch (...) {
    discard();
    throw;
  }
  const int fd = ::open(tmp.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    discard();
    throw Error(path.string() + ": cannot write (the writer left no file: " + internal::errno_text(err) + ")");
  }
  const bool synced = ::fsync(fd) == 0;
  const int sync_err = errno;
  ::close(fd);
  if (!synced) {
    discard();
    throw Error(path.string() + ": cannot write (flushing '" + tmp.string() + "' to disk failed: " + internal::errno_text(sync_err) + ")");
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    discard();
    throw Error(path.string() + ": cannot write (renaming '" + tmp.string() + "' over it failed: " + internal::errno_text(err) + ")");
  }
  internal::sync_directory(path.parent_path());
}

/// Writes bytes to path atomically (temporary sibling, fsync, rename, fsync of the folder).
template <class Error = FileError>
void write_file_atomically(const std::filesystem::path& path, std::string_view bytes) {
  write_atomically<Error>(path, [&](const std::filesystem::path& tmp) {
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd < 0) throw Error(path.string() + ": cannot write (creating '" + tmp.string() + "' failed: " + internal::errno_text(errno) + ")");
    if (!internal::write_all(fd, bytes)) {
      const int err = errno;
      ::close(fd);
      throw Error(path.string() + ": write failed (" + internal::errno_text(err) + ")");
    }
    if (::close(fd) != 0) throw Error(path.string() + ": write failed (" + internal::errno_text(errno) + ")");
  });
}

/// The bytes of a regular file; throws Error naming it when it is a folder, missing or unreadable.
template <class Error = FileError>
[[nodiscard]] std::string read_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw Error(path.string() + ": is a directory, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path.string() + ": cannot open (missing or unreadable)");
  std::string bytes;
  try {
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  } catch (const std::exception& e) {
    throw Error(path.string() + ": read failed (" + e.what() + ")");
  }
  if (in.bad()) throw Error(path.string() + ": read failed");
  return bytes;
}

/// An append-only log file: whole lines, written with one write() each and flushed to disk on
/// sync(), so a kill leaves every line appended before it and at most one unterminated line.
class AppendFile {
 public:
  AppendFile() = default;
  explicit AppendFile(std::filesystem::path path) : path_(std::move(path)) {
    fd_ = ::open(path_.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw FileError(path_.string() + ": cannot open for appending: " + internal::errno_text(errno));
  }
  AppendFile(AppendFile&& other) noexcept : path_(std::move(other.path_)), fd_(std::exchange(other.fd_, -1)) {}
  AppendFile& operator=(AppendFile&& other) noexcept {
    if (this != &other) {
      close();
      path_ = std::move(other.path_);
      fd_ = std::exchange(other.fd_, -1);
    }
    return *this;
  }
  AppendFile(const AppendFile&) = delete;
  AppendFile& operator=(const AppendFile&) = delete;
  ~AppendFile() { close(); }

  /// Appends text (whole lines) in one write.
  void append(std::string_view text) {
    if (fd_ < 0) throw FileError(path_.string() + ": not open");
    if (!internal::write_all(fd_, text)) throw FileError(path_.string() + ": append failed: " + internal::errno_text(errno));
  }
  /// Flushes what was appended to disk.
  void sync() {
    if (fd_ >= 0 && ::fsync(fd_) != 0) throw FileError(path_.string() + ": cannot flush to disk: " + internal::errno_text(errno));
  }
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  void close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  std::filesystem::path path_;
  int fd_ = -1;
};

/// Removes the temporaries (temporary_sibling names) that processes no longer running left in dir,
/// e.g. after a kill; a live process's temporaries are kept. Returns how many were removed.
inline int remove_stale_temporaries(const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  int removed = 0;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    const auto at = name.find(internal::k_temporary_marker);
    if (at == std::string::npos) continue;
    std::size_t p = at + internal::k_temporary_marker.size();
    long pid = 0;
    const std::size_t digits = p;
    while (p < name.size() && name[p] >= '0' && name[p] <= '9' && pid < (1L << 40)) pid = pid * 10 + (name[p++] - '0');
    if (p == digits || p >= name.size() || name[p] != '-' || pid <= 0) continue;
    if (pid == ::getpid() || ::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;
    std::error_code rm;
    if (fs::remove_all(it->path(), rm) > 0) ++removed;
  }
  return removed;
}

/// FNV-1a 64 over bytes, continuing from hash.
[[nodiscard]] inline std::uint64_t fnv1a64(std::string_view bytes, std::uint64_t hash = 0xcbf29ce484222325ULL) {
  for (const char c : bytes) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 0x100000001b3ULL;
  }
  return hash;
}

/// A content hash of files under root (their relative names and bytes, in the given order) as 16 hex
/// digits: two folders with the same files hash alike wherever they are. Files are streamed, not
/// loaded whole. Throws Error naming a file that is missing, a folder or unreadable.
template <class Error = FileError>
[[nodiscard]] std::string content_hash(const std::filesystem::path& root, const std::vector<std::filesystem::path>& files) {
  std::uint64_t hash = 0xcbf29ce484222325ULL;
  std::string buffer(1 << 20, '\0');
  for (const std::filesystem::path& file : files) {
    const std::string name = file.generic_string();
    hash = fnv1a64(std::string_view(name.c_str(), name.size() + 1), hash);  // the NUL ends the name
    const std::filesystem::path path = root / file;
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) throw Error(path.string() + ": is a directory, not a file");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(path.string() + ": cannot open (missing or unreadable)");
    const std::uint64_t size = std::filesystem::file_size(path, ec);
    hash = fnv1a64(std::string_view(reinterpret_cast<const char*>(&size), sizeof size), hash);  // where the bytes end
    try {
      while (in) {
        in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
        hash = fnv1a64(std::string_view(buffer.data(), static_cast<std::size_t>(in.gcount())), hash);
      }
    } catch (const std::exception& e) {
      throw Error(path.string() + ": read failed (" + e.what() + ")");
    }
    if (in.bad()) throw Error(path.string() + ": read failed");
  }
  static constexpr char hex[] = "0123456789abcdef";
  std::string out(16, '0');
  for (int i = 15; i >= 0; --i, hash >>= 4) out[static_cast<std::size_t>(i)] = hex[hash & 0xf];
  return out;
}

/// A folder of outputs built beside its final place and renamed into it by commit(), so that the
/// final folder is either absent, the previous one, or complete. Until commit() the staging folder is
/// removed by the destructor (an error) and by a signal that ends the process (CleanupRegistration);
/// one a SIGKILL left is removed by the next staging beside the same target.
class StagedDirectory {
 public:
  /// Refuses (FileError naming the reason) a target that is a file, or an existing non-empty folder
  /// unless replace; creates the parent folders and the staging folder beside target.
  StagedDirectory(std::filesystem::path target, bool replace, const std::string& what)
      : target_(std::move(target)), replace_(replace) {
    namespace fs = std::filesystem;
    std::error_code ec;
    check_creatable_folder<FileError>(target_, what);
    if (fs::is_directory(target_, ec) && !fs::is_empty(target_, ec) && !replace_)
      throw FileError(what + " '" + target_.string() + "' already holds files: pass --force to replace them, or choose another folder");
    fs::path parent = fs::absolute(target_, ec).parent_path();
    create_folder(parent, what);
    std::string name = target_.filename().string();
    if (name.empty() || name == "." || name == "..") name = fs::absolute(target_, ec).lexically_normal().filename().string();
    remove_stale_temporaries(parent);  // a staging folder that a killed process left beside the target
    stage_ = temporary_sibling(parent / name);
    registration_ = CleanupRegistration(stage_);
    fs::create_directory(stage_, ec);
    if (ec) throw FileError(what + " '" + target_.string() + "': cannot create '" + stage_.string() + "': " + ec.message());
  }
  StagedDirectory(const StagedDirectory&) = delete;
  StagedDirectory& operator=(const StagedDirectory&) = delete;
  ~StagedDirectory() {
    if (!committed_) {
      std::error_code ec;
      std::filesystem::remove_all(stage_, ec);
    }
  }

  /// Where to write the outputs until commit().
  [[nodiscard]] const std::filesystem::path& path() const { return stage_; }
  [[nodiscard]] const std::filesystem::path& target() const { return target_; }

  /// Moves the staged folder into place; an old target (replace) is moved aside first and removed after.
  void commit() {
    namespace fs = std::filesystem;
    std::error_code ec;
    fs::path old;
    if (fs::exists(target_, ec)) {
      old = temporary_sibling(fs::absolute(target_, ec).parent_path() / (target_.filename().string() + ".old"));
      if (::rename(target_.c_str(), old.c_str()) != 0)
        throw FileError(target_.string() + ": cannot move the old folder aside: " + internal::errno_text(errno));
    }
    if (::rename(stage_.c_str(), target_.c_str()) != 0) {
      const int err = errno;
      if (!old.empty()) static_cast<void>(::rename(old.c_str(), target_.c_str()));
      throw FileError(target_.string() + ": cannot move '" + stage_.string() + "' into place: " + internal::errno_text(err));
    }
    committed_ = true;
    registration_ = CleanupRegistration();
    internal::sync_directory(fs::absolute(target_, ec).parent_path());
    if (!old.empty()) fs::remove_all(old, ec);
  }

 private:
  std::filesystem::path target_;
  bool replace_ = false;
  std::filesystem::path stage_;
  CleanupRegistration registration_;
  bool committed_ = false;
};

}  // namespace hudor
