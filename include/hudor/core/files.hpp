#pragma once
// Output files that a kill at any instant leaves either as they were or complete: a file is written
// in a temporary folder beside it (TemporaryFolder: a name no user writes, a marker and a lock
// inside that prove it is hudor's and whether its owner is alive), flushed to disk (fsync) and
// renamed over its name, so readers see the old file or the new one, never a mixture; an
// append-only log writes whole lines and flushes them; a folder of outputs is built beside its
// place and renamed into it (StagedDirectory); one writer per folder (FolderLock). Inputs must be
// regular files, and an output may not be an input of the same command (check_output_not_input).
// POSIX and the standard library only. Every failure throws FileError naming the file and the
// system's reason.

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <iterator>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <string_view>
#include <system_error>
#include <thread>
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

}  // namespace internal

/// An input file's problem, or "" when path is a regular file (symbolic links followed): missing,
/// a folder, a FIFO, a device or a socket. Reading a FIFO would block; a device is never an input.
[[nodiscard]] inline std::string input_file_problem(const std::filesystem::path& path) {
  struct stat st{};
  if (::stat(path.c_str(), &st) != 0) return errno == ENOENT ? "does not exist" : "cannot be read (" + internal::errno_text(errno) + ")";
  if (S_ISREG(st.st_mode)) return {};
  if (S_ISDIR(st.st_mode)) return "is a directory, not a file";
  if (S_ISFIFO(st.st_mode)) return "is a FIFO (a named pipe), not a regular file";
  if (S_ISCHR(st.st_mode)) return "is a character device, not a regular file";
  if (S_ISBLK(st.st_mode)) return "is a block device, not a regular file";
  if (S_ISSOCK(st.st_mode)) return "is a socket, not a regular file";
  return "is not a regular file";
}

/// Throws Error("<path>: <problem>") unless path is a regular file (input_file_problem).
template <class Error = FileError>
void check_input_file(const std::filesystem::path& path) {
  if (const std::string problem = input_file_problem(path); !problem.empty()) throw Error(path.string() + ": " + problem);
}

namespace internal {

/// The name a temporary folder's marker file has, and how its text begins (TemporaryFolder).
inline constexpr const char* k_temporary_marker_file = "hudor-temporary";
inline constexpr std::string_view k_temporary_marker_magic = "hudor temporary folder, version 1\n";
inline constexpr std::string_view k_temporary_suffix = ".tmp";

/// 16 random hex digits (the kernel's entropy, std::random_device).
[[nodiscard]] inline std::string random_hex16() {
  std::random_device device;
  std::uint64_t bits = (static_cast<std::uint64_t>(device()) << 32) ^ device();
  static std::atomic<std::uint64_t> counter{0};
  bits ^= counter++ * 0x9E3779B97F4A7C15ULL;  // distinct even if the device repeated itself
  static constexpr char hex[] = "0123456789abcdef";
  std::string out(16, '0');
  for (int i = 15; i >= 0; --i, bits >>= 4) out[static_cast<std::size_t>(i)] = hex[bits & 0xf];
  return out;
}

/// Whether name has the form of a temporary folder's: <base>.<app>.<16 hex digits>.tmp with app
/// starting "hudor" (TemporaryFolder). The form alone proves nothing: the marker inside must too.
[[nodiscard]] inline bool temporary_folder_name(std::string_view name) {
  const std::size_t tail = 1 + 16 + k_temporary_suffix.size();
  if (name.size() < tail + 6 || name.substr(name.size() - k_temporary_suffix.size()) != k_temporary_suffix) return false;
  if (name[name.size() - tail] != '.') return false;
  for (const char c : name.substr(name.size() - tail + 1, 16))
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  const std::string_view rest = name.substr(0, name.size() - tail);
  const auto dot = rest.rfind('.');
  return dot != std::string_view::npos && rest.substr(dot + 1).starts_with("hudor");
}

/// path with its last component's symbolic links followed (a chain of them, relative ones from
/// their folder): an output written there replaces the file a link points to, never the link.
/// Throws Error naming path for a loop.
template <class Error>
[[nodiscard]] std::filesystem::path follow_symlinks(std::filesystem::path path) {
  namespace fs = std::filesystem;
  for (int hops = 0; hops < 40; ++hops) {
    std::error_code ec;
    if (!fs::is_symlink(path, ec)) return path;
    const fs::path to = fs::read_symlink(path, ec);
    if (ec) throw Error(path.string() + ": cannot read the symbolic link: " + ec.message());
    path = to.is_absolute() ? to : path.parent_path() / to;
  }
  throw Error(path.string() + ": a loop of symbolic links");
}

/// path without trailing separators ("D/" -> "D"), so that its last component names it.
[[nodiscard]] inline std::filesystem::path without_trailing_separator(const std::filesystem::path& path) {
  std::string text = path.string();
  while (text.size() > 1 && text.back() == '/') text.pop_back();
  return text;
}

}  // namespace internal

/// A private folder beside an output, where the output is built before it is renamed into place:
/// <dir>/<base>.<app>.<16 random hex digits>.tmp/ (base: the output's name, app: app_name()),
/// holding a marker file (hudor-temporary) that names the folder, the app and its pid, and that
/// the owner keeps locked (flock) while it lives. No user writes such a name, and another process
/// removes only a folder whose marker proves it is a hudor temporary and whose owner is gone: its
/// lock is free (the kernel drops it when a process ends, SIGKILL included; see
/// remove_stale_temporaries). The destructor removes the folder and what is left in it; a signal
/// that ends the process does too (CleanupRegistration).
class TemporaryFolder {
 public:
  /// Throws FileError naming dir when the folder cannot be made there (a read-only folder, a full disk).
  TemporaryFolder(const std::filesystem::path& dir, const std::string& base) {
    namespace fs = std::filesystem;
    const fs::path where = dir.empty() ? fs::path(".") : dir;
    const std::string app = app_name();
    for (int attempt = 0;; ++attempt) {
      name_ = base.substr(0, 100) + "." + app + "." + internal::random_hex16() + std::string(internal::k_temporary_suffix);
      path_ = where / name_;
      if (::mkdir(path_.c_str(), 0700) == 0) break;
      if (errno != EEXIST || attempt > 8)
        throw FileError(where.string() + ": cannot create a temporary folder for '" + base + "' there: " + internal::errno_text(errno));
    }
    registration_ = CleanupRegistration(path_);
    const fs::path marker = path_ / internal::k_temporary_marker_file;
    fd_ = ::open(marker.c_str(), O_RDWR | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0600);
    // The lock first, the text after: whoever reads the text finds the lock held.
    const std::string text = std::string(internal::k_temporary_marker_magic) + "folder " + name_ + "\napp " + app + "\npid " +
                             std::to_string(::getpid()) + "\n";
    if (fd_ < 0 || ::flock(fd_, LOCK_EX) != 0 || !internal::write_all(fd_, text)) {
      const int err = errno;
      remove();
      throw FileError(where.string() + ": cannot create a temporary folder for '" + base + "' there: " + internal::errno_text(err));
    }
  }
  TemporaryFolder(const TemporaryFolder&) = delete;
  TemporaryFolder& operator=(const TemporaryFolder&) = delete;
  ~TemporaryFolder() { remove(); }

  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  void remove() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
    if (fd_ >= 0) ::close(fd_);  // the lock goes with the descriptor, after the folder
    fd_ = -1;
  }
  std::string name_;
  std::filesystem::path path_;
  int fd_ = -1;
  CleanupRegistration registration_;
};

/// Removes the temporary folders (TemporaryFolder) in dir whose owner is gone, e.g. after a kill:
/// a folder of that form whose marker names it and is locked by no live process (or, left by a
/// kill while it was being made, one that is empty or holds only an empty marker). Nothing else
/// is touched: a user's "photos.tmp-2023-trip/", a name of the form holding anything without its
/// marker, and a live process's temporary all stay. Returns how many were removed.
inline int remove_stale_temporaries(const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  int removed = 0;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    std::error_code type;
    if (!internal::temporary_folder_name(name) || !fs::is_directory(fs::symlink_status(it->path(), type))) continue;
    // A kill between the folder's mkdir and its marker's text leaves it empty, or holding only an
    // empty marker: removed once old enough that no live owner can still be making it.
    struct stat folder{};
    const bool old = ::lstat(it->path().c_str(), &folder) == 0 && std::time(nullptr) - folder.st_mtime > 60;
    if (old && ::rmdir(it->path().c_str()) == 0) {
      ++removed;
      continue;
    }
    const fs::path marker = it->path() / internal::k_temporary_marker_file;
    const int fd = ::open(marker.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
    if (fd < 0) continue;
    struct stat st{};
    bool stale = ::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && ::flock(fd, LOCK_EX | LOCK_NB) == 0;
    if (stale && st.st_size == 0) {
      stale = false;
      std::error_code listing;
      const bool only_marker = old && std::distance(fs::directory_iterator(it->path(), listing), fs::directory_iterator()) == 1;
      if (only_marker && ::unlink(marker.c_str()) == 0 && ::rmdir(it->path().c_str()) == 0) ++removed;
    } else if (stale) {
      char text[512];
      const ssize_t n = ::pread(fd, text, sizeof text, 0);
      const std::string_view got(text, n > 0 ? static_cast<std::size_t>(n) : 0);
      stale = got.starts_with(std::string(internal::k_temporary_marker_magic) + "folder " + name + "\n");
    }
    if (stale) {
      std::error_code rm;
      if (fs::remove_all(it->path(), rm) > 0 && !rm) ++removed;
    }
    ::close(fd);
  }
  return removed;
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

/// Throws Error unless path can be written as a file: it is not a folder, a FIFO or a device (a
/// symbolic link is followed) and its folder exists (or, with create_parent, could be created: no
/// ancestor is a file). what names the option or role.
template <class Error = FileError>
void check_writable_file(const std::filesystem::path& path, const std::string& what, bool create_parent = false) {
  std::error_code ec;
  const std::filesystem::path target = internal::follow_symlinks<Error>(path);
  if (std::filesystem::is_directory(target, ec)) throw Error(what + " '" + path.string() + "' is a directory, not a file");
  if (std::filesystem::exists(target, ec) && !std::filesystem::is_regular_file(target, ec))
    throw Error(what + " '" + path.string() + "' " + input_file_problem(target) + ": an output must be a regular file");
  internal::check_folder_path<Error>(std::filesystem::absolute(target, ec).parent_path(), path, what, !create_parent);
}

/// Throws Error unless the existing folder of path takes new files now: a temporary folder is made
/// there and removed, as a write at the end will need (a read-only folder or a full disk fail here).
template <class Error = FileError>
void check_folder_takes_files(const std::filesystem::path& path, const std::string& what) {
  std::error_code ec;
  const std::filesystem::path target = internal::follow_symlinks<Error>(path);
  try {
    const TemporaryFolder probe(std::filesystem::absolute(target, ec).parent_path(), target.filename().string());
  } catch (const FileError& e) {
    throw Error(what + " '" + path.string() + "' cannot be written: " + e.what());
  }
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

/// Whether a and b name the same file or folder: the same path once symbolic links and "." or ".."
/// are resolved, or the same inode (a hard link).
[[nodiscard]] inline bool same_file(const std::filesystem::path& a, const std::filesystem::path& b) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path x = fs::weakly_canonical(fs::absolute(internal::without_trailing_separator(a), ec), ec);
  const fs::path y = fs::weakly_canonical(fs::absolute(internal::without_trailing_separator(b), ec), ec);
  std::error_code same;
  return x == y || (fs::exists(x, ec) && fs::exists(y, ec) && fs::equivalent(x, y, same));
}

/// Throws Error when writing output (a file, or with replaced_whole a folder replaced with all it
/// holds) would replace or remove input, which the same command reads: the same file (by path once
/// symbolic links are resolved, or by inode: a hard link), an existing file inside input when
/// input is a folder (a demonstration's own files), or, for a folder replaced whole, input inside it.
template <class Error = FileError>
void check_output_not_input(const std::filesystem::path& output, const std::string& output_what, const std::filesystem::path& input,
                            const std::string& input_what, bool replaced_whole = false) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path out = fs::weakly_canonical(fs::absolute(internal::without_trailing_separator(output), ec), ec);
  const fs::path in = fs::weakly_canonical(fs::absolute(internal::without_trailing_separator(input), ec), ec);
  const auto inside = [](const fs::path& child, const fs::path& parent) {
    auto c = child.begin();
    for (auto p = parent.begin(); p != parent.end(); ++p, ++c)
      if (c == child.end() || *c != *p) return false;
    return c != child.end();
  };
  const std::string refused = output_what + " '" + output.string() + "' ";
  if (same_file(out, in))
    throw Error(refused + "is " + input_what + " '" + input.string() + "', an input of this command: choose another output");
  if (fs::is_directory(in, ec) && inside(out, in) && fs::exists(out, ec) && !fs::is_directory(out, ec))
    throw Error(refused + "is a file of " + input_what + " '" + input.string() + "', an input of this command: choose another output");
  if (replaced_whole && inside(in, out))
    throw Error(refused + "holds " + input_what + " '" + input.string() + "', an input of this command, and would be replaced: choose another output");
}

/// Writes path atomically with write_to(temporary) doing the writing (an image or video writer, a
/// plotting tool): the temporary, a file of path's name (writers that choose the format by the
/// extension choose right) in a TemporaryFolder beside path, is flushed to disk and renamed over
/// path. A symbolic link at path is followed: the file it points to is replaced, not the link. On
/// any failure, or when write_to leaves no file, the temporary is removed, path is left as it was
/// and Error (or write_to's exception) is thrown.
template <class Error = FileError, class WriteTo>
void write_atomically(const std::filesystem::path& path, WriteTo&& write_to) {
  namespace fs = std::filesystem;
  check_writable_file<Error>(path, "output");
  const fs::path target = internal::follow_symlinks<Error>(path);
  std::optional<TemporaryFolder> folder;
  try {
    folder.emplace(target.parent_path(), target.filename().string());
  } catch (const FileError& e) {
    throw Error(path.string() + ": cannot write (" + e.what() + ")");
  }
  const fs::path tmp = folder->path() / target.filename();
  std::forward<WriteTo>(write_to)(tmp);
  const int fd = ::open(tmp.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw Error(path.string() + ": cannot write (the writer left no file: " + internal::errno_text(errno) + ")");
  const bool synced = ::fsync(fd) == 0;
  const int sync_err = errno;
  ::close(fd);
  if (!synced) throw Error(path.string() + ": cannot write (flushing it to disk failed: " + internal::errno_text(sync_err) + ")");
  if (::rename(tmp.c_str(), target.c_str()) != 0)
    throw Error(path.string() + ": cannot write (renaming '" + tmp.string() + "' over it failed: " + internal::errno_text(errno) + ")");
  internal::sync_directory(target.parent_path());
}

namespace internal {

/// Writes bytes to the new file tmp (path: the output it stands for, named in errors) and flushes it.
template <class Error>
void write_new_file(const std::filesystem::path& tmp, const std::filesystem::path& path, std::string_view bytes) {
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) throw Error(path.string() + ": cannot write (creating its temporary failed: " + errno_text(errno) + ")");
  if (!write_all(fd, bytes) || ::fsync(fd) != 0) {
    const int err = errno;
    ::close(fd);
    throw Error(path.string() + ": write failed (" + errno_text(err) + "); the file is as it was");
  }
  if (::close(fd) != 0) throw Error(path.string() + ": write failed (" + errno_text(errno) + "); the file is as it was");
}

}  // namespace internal

/// Writes bytes to path in place (no temporary, no flush to disk): for a file inside a folder that
/// is staged (StagedDirectory) or scratch as a whole. A failed write (a full disk, a file-size
/// limit) names path and the reason.
template <class Error = FileError>
void write_file(const std::filesystem::path& path, std::string_view bytes) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw Error(path.string() + ": cannot write (" + internal::errno_text(errno) + ")");
  const bool written = internal::write_all(fd, bytes);
  const int err = errno;
  if (::close(fd) != 0 || !written) throw Error(path.string() + ": write failed (" + internal::errno_text(written ? errno : err) + ")");
}

/// Writes bytes to path atomically (a temporary beside it, fsync, rename, fsync of the folder). A
/// failed write (a full disk, a file-size limit: ENOSPC, EFBIG) names path and the reason.
template <class Error = FileError>
void write_file_atomically(const std::filesystem::path& path, std::string_view bytes) {
  write_atomically<Error>(path, [&](const std::filesystem::path& tmp) { internal::write_new_file<Error>(tmp, path, bytes); });
}

/// Writes several files so that a failed write replaces none of them: each is written and flushed
/// in a temporary folder beside it first, and only then are all renamed into place (a full disk
/// or a file-size limit leaves every one as it was). Symbolic links are followed as by
/// write_atomically.
template <class Error = FileError>
void write_files_atomically(const std::vector<std::pair<std::filesystem::path, std::string>>& files) {
  namespace fs = std::filesystem;
  std::vector<std::unique_ptr<TemporaryFolder>> folders;
  std::vector<std::pair<fs::path, fs::path>> renames;  // temporary, target
  for (const auto& [path, bytes] : files) {
    check_writable_file<Error>(path, "output");
    const fs::path target = internal::follow_symlinks<Error>(path);
    try {
      folders.push_back(std::make_unique<TemporaryFolder>(target.parent_path(), target.filename().string()));
    } catch (const FileError& e) {
      throw Error(path.string() + ": cannot write (" + e.what() + ")");
    }
    const fs::path tmp = folders.back()->path() / target.filename();
    internal::write_new_file<Error>(tmp, path, bytes);
    renames.emplace_back(tmp, target);
  }
  for (const auto& [tmp, target] : renames) {
    if (::rename(tmp.c_str(), target.c_str()) != 0)
      throw Error(target.string() + ": cannot write (renaming '" + tmp.string() + "' over it failed: " + internal::errno_text(errno) + ")");
    internal::sync_directory(target.parent_path());
  }
}

/// The bytes of a regular file; throws Error naming it when it is missing, a folder, a FIFO or a
/// device (input_file_problem), or unreadable.
template <class Error = FileError>
[[nodiscard]] std::string read_file(const std::filesystem::path& path) {
  if (const std::string problem = input_file_problem(path); !problem.empty())
    throw Error(path.string() + (problem == "does not exist" ? ": cannot open (it does not exist)" : ": " + problem));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path.string() + ": cannot open (unreadable)");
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
    check_input_file<Error>(path);
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(path.string() + ": cannot open (unreadable)");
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

/// One writer per folder: an exclusive lock (flock) on <dir>/hudor.lock, held while the object
/// lives, whose file names the holder (its app and pid). A second writer is refused with one line
/// naming the holder; the kernel drops the lock when the holder ends in any way, SIGKILL included
/// (the file it then leaves is taken over by the next writer). Released, the lock file is removed,
/// and so is dir when the lock created it and it holds nothing else.
class FolderLock {
 public:
  static constexpr const char* k_file = "hudor.lock";
  static constexpr std::string_view k_magic = "hudor lock\n";

  /// Creates dir when it is missing; throws FileError naming dir (what: the option) when another
  /// process holds its lock, or when the lock file cannot be made (a read-only folder).
  FolderLock(const std::filesystem::path& dir, const std::string& what) : dir_(dir), file_(dir / k_file) {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (!fs::is_directory(dir_, ec)) {
      create_folder(dir_.parent_path().empty() ? fs::path(".") : dir_.parent_path(), what);
      if (::mkdir(dir_.c_str(), 0755) == 0) created_ = true;
      else if (errno != EEXIST) throw FileError(what + " '" + dir_.string() + "': cannot create the folder: " + internal::errno_text(errno));
    }
    const std::string refused = what + " '" + dir_.string() + "'";
    for (int attempt = 0; fd_ < 0; ++attempt) {
      const int fd = ::open(file_.c_str(), O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0644);
      if (fd < 0) fail(refused + ": cannot create its lock file '" + file_.string() + "': " + internal::errno_text(errno));
      struct stat mine{}, now{};
      if (::fstat(fd, &mine) != 0 || !S_ISREG(mine.st_mode)) {
        ::close(fd);
        fail(refused + ": '" + file_.string() + "' is not a lock file");
      }
      if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
        const int err = errno;
        const std::string holder = err == EWOULDBLOCK ? holder_of(fd) : std::string();
        ::close(fd);
        if (err == EWOULDBLOCK)
          fail(refused + " is in use by " + holder + ": one writer per folder at a time; wait for it to end or choose another folder");
        fail(refused + ": cannot lock '" + file_.string() + "': " + internal::errno_text(err));
      }
      // A holder that was releasing may have removed the file meanwhile: lock the one the name shows.
      if (::stat(file_.c_str(), &now) != 0 || now.st_ino != mine.st_ino || now.st_dev != mine.st_dev) {
        ::close(fd);
        if (attempt > 100) fail(refused + ": its lock file '" + file_.string() + "' keeps changing");
        continue;
      }
      char head[64];
      const ssize_t n = ::pread(fd, head, sizeof head, 0);
      if (n > 0 && !std::string_view(head, static_cast<std::size_t>(n)).starts_with(k_magic)) {
        ::close(fd);
        fail(refused + ": '" + file_.string() + "' exists and is not a hudor lock file (remove or rename it)");
      }
      const std::string text = std::string(k_magic) + "app " + app_name() + "\npid " + std::to_string(::getpid()) + "\n";
      if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, text.data(), text.size(), 0) != static_cast<ssize_t>(text.size())) {
        const int err = errno;
        ::close(fd);
        fail(refused + ": cannot write its lock file '" + file_.string() + "': " + internal::errno_text(err));
      }
      fd_ = fd;
    }
    registration_ = CleanupRegistration(file_);  // a signal that ends the process takes the file along
  }
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;
  ~FolderLock() {
    struct stat mine{}, now{};
    // The file is removed only while it is still this lock's (a folder replaced whole took it along).
    if (::fstat(fd_, &mine) == 0 && ::stat(file_.c_str(), &now) == 0 && now.st_ino == mine.st_ino && now.st_dev == mine.st_dev)
      static_cast<void>(::unlink(file_.c_str()));
    ::close(fd_);
    if (created_) static_cast<void>(::rmdir(dir_.c_str()));  // only if it holds nothing
  }

  /// Keeps dir at release even when the lock created it (its outputs are in place).
  void keep_folder() { created_ = false; }
  [[nodiscard]] const std::filesystem::path& file() const { return file_; }

 private:
  [[noreturn]] void fail(const std::string& message) {
    if (created_) static_cast<void>(::rmdir(dir_.c_str()));
    throw FileError(message);
  }
  /// "<app> (pid <pid>)" from the holder's lock file (which it writes just after locking).
  [[nodiscard]] static std::string holder_of(int fd) {
    for (int tries = 0; tries < 50; ++tries) {
      char text[256];
      const ssize_t n = ::pread(fd, text, sizeof text - 1, 0);
      const std::string got(text, n > 0 ? static_cast<std::size_t>(n) : 0);
      const auto app = got.find("\napp "), pid = got.find("\npid ");
      if (got.starts_with(k_magic) && app != std::string::npos && pid != std::string::npos && got.back() == '\n') {
        const auto line = [&](std::size_t at) { return got.substr(at + 5, got.find('\n', at + 5) - at - 5); };
        return line(app) + " (pid " + line(pid) + ")";
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return "another process (pid unknown)";
  }

  std::filesystem::path dir_, file_;
  int fd_ = -1;
  bool created_ = false;
  CleanupRegistration registration_;
};

/// A folder of outputs built beside its final place and renamed into it by commit(), so that the
/// final folder is either absent, the previous one, or complete: staged inside a TemporaryFolder
/// beside the target, which the destructor removes until commit() (an error), as does a signal
/// that ends the process; one a SIGKILL left is removed by the next staging beside the same
/// target. The target is locked (FolderLock) while the object lives: one writer at a time.
class StagedDirectory {
 public:
  /// Refuses (FileError naming the reason) a target that is a file, an existing folder that holds
  /// files unless replace, and one another process is writing; creates the parent folders and the
  /// staging folder beside target. A trailing separator ("D/") names D; a symbolic link to a
  /// folder is followed (the folder it points to is replaced, the link kept).
  StagedDirectory(const std::filesystem::path& target, bool replace, const std::string& what) {
    namespace fs = std::filesystem;
    std::error_code ec;
    target_ = internal::without_trailing_separator(target);
    const std::string last = target_.filename().string();
    if (last.empty() || last == "." || last == "..") target_ = internal::without_trailing_separator(fs::absolute(target_, ec).lexically_normal());
    target_ = internal::follow_symlinks<FileError>(target_);
    check_creatable_folder<FileError>(target_, what);
    if (fs::is_directory(target_, ec) && !replace)
      for (fs::directory_iterator it(target_, ec), end; !ec && it != end; it.increment(ec))
        if (it->path().filename() != FolderLock::k_file)
          throw FileError(what + " '" + target.string() + "' already holds files: pass --force to replace them, or choose another folder");
    const fs::path parent = fs::absolute(target_, ec).parent_path();
    create_folder(parent, what);
    lock_.emplace(target_, what);
    remove_stale_temporaries(parent);  // a staging folder that a killed process left beside the target
    const std::string name = target_.filename().string();
    folder_.emplace(parent, name);
    stage_ = folder_->path() / name;
    if (::mkdir(stage_.c_str(), 0755) != 0)
      throw FileError(what + " '" + target.string() + "': cannot create '" + stage_.string() + "': " + internal::errno_text(errno));
  }
  StagedDirectory(const StagedDirectory&) = delete;
  StagedDirectory& operator=(const StagedDirectory&) = delete;

  /// Where to write the outputs until commit().
  [[nodiscard]] const std::filesystem::path& path() const { return stage_; }
  [[nodiscard]] const std::filesystem::path& target() const { return target_; }

  /// Moves the staged folder into place; the old target is moved into the temporary folder first
  /// and removed with it after.
  void commit() {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::path old = folder_->path() / (target_.filename().string() + ".old");
    const bool had_old = fs::exists(fs::symlink_status(target_, ec));
    if (had_old && ::rename(target_.c_str(), old.c_str()) != 0)
      throw FileError(target_.string() + ": cannot move the old folder aside: " + internal::errno_text(errno));
    if (::rename(stage_.c_str(), target_.c_str()) != 0) {
      const int err = errno;
      if (had_old) static_cast<void>(::rename(old.c_str(), target_.c_str()));
      throw FileError(target_.string() + ": cannot move '" + stage_.string() + "' into place: " + internal::errno_text(err));
    }
    lock_->keep_folder();
    internal::sync_directory(fs::absolute(target_, ec).parent_path());
    folder_.reset();
  }

 private:
  std::filesystem::path target_;
  std::optional<FolderLock> lock_;  // declared first: released after the staging is gone
  std::optional<TemporaryFolder> folder_;
  std::filesystem::path stage_;
};

}  // namespace hudor
