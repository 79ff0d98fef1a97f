#pragma once
/// \file
/// Checkpoint files: a versioned binary container with a checksum, written atomically.
///
/// Layout (little-endian, as the machine writes it):
///   8 bytes magic "SPHCHKPT" | u32 format version | u64 payload size | payload | u64 checksum
/// The checksum is the 64-bit FNV-1a hash (Fowler, Noll & Vo) of the payload. A reader checks
/// the magic, the version, the size and the checksum before it interprets a single payload
/// byte, so a truncated, corrupted or foreign file is refused, never half-read.
/// The payload is a sequence of sections written by StateWriter and read back in the same
/// order by StateReader; each value carries no type tag, each array carries its length.
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#if defined(__unix__) || defined(__APPLE__)
#include <unistd.h>
#endif

namespace sph {

/// Thrown when a checkpoint cannot be written, or is refused on reading; what() says why.
class checkpoint_error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Version of the payload layout; a reader refuses any other.
inline constexpr std::uint32_t checkpoint_format_version = 3;

namespace detail {

inline constexpr char checkpoint_magic[8] = {'S', 'P', 'H', 'C', 'H', 'K', 'P', 'T'};

inline std::uint64_t fnv1a64(std::string_view bytes) {
  std::uint64_t hash = 14695981039346656037ull;
  for (unsigned char c : bytes) {
    hash ^= c;
    hash *= 1099511628211ull;
  }
  return hash;
}

template <class T>
void append_raw(std::string& out, const T& value) {
  static_assert(std::is_trivially_copyable_v<T>, "only trivially copyable values are stored raw");
  const char* p = reinterpret_cast<const char*>(&value);
  out.append(p, sizeof(T));
}

}  // namespace detail

/// Serialises values into a checkpoint payload.
class StateWriter {
 public:
  /// A single value, as its raw bytes.
  template <class T>
  requires std::is_trivially_copyable_v<T>
  void value(const T& v) { detail::append_raw(bytes_, v); }

  /// An array: its length, then its elements.
  template <class T>
  requires std::is_trivially_copyable_v<T>
  void values(std::span<const T> v) {
    value(std::uint64_t(v.size()));
    bytes_.append(reinterpret_cast<const char*>(v.data()), v.size_bytes());
  }

  /// An array: its length, then its elements.
  template <class T>
  void values(const std::vector<T>& v) {
    values(std::span<const T>(v));
  }

  /// A string: its length, then its characters.
  void text(std::string_view s) {
    value(std::uint64_t(s.size()));
    bytes_.append(s.data(), s.size());
  }

  /// The payload written so far.
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

/// Reads a payload back in the order it was written; every read is bounds-checked.
class StateReader {
 public:
  /// Reads payload, which must outlive the reader.
  explicit StateReader(std::string_view payload) : bytes_(payload) {}

  /// A single value written by StateWriter::value; what names it in the error if the payload
  /// ends first, or if a bool's byte is neither 0 nor 1 (no bool holds another).
  template <class T>
  requires std::is_trivially_copyable_v<T> T value(std::string_view what) {
    need(sizeof(T), what);
    if constexpr (std::is_same_v<T, bool>) {
      const auto byte = static_cast<unsigned char>(bytes_[pos_]);
      if (byte > 1) {
        throw checkpoint_error("sph: checkpoint " + std::string(what) + " is the byte " +
                               std::to_string(byte) + ", not a flag (0 or 1)");
      }
    }
    T v;
    std::memcpy(&v, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }

  /// An array written by StateWriter::values; its length must equal expected_size.
  template <class T>
  requires std::is_trivially_copyable_v<T>
  void values(std::vector<T>& out, std::size_t expected_size, std::string_view what) {
    const auto n = value<std::uint64_t>(what);
    if (n != expected_size) {
      throw checkpoint_error("sph: checkpoint " + std::string(what) + " has " + std::to_string(n) +
                             " entries, expected " + std::to_string(expected_size));
    }
    need_elements(n, sizeof(T), what);
    out.resize(n);
    if (n > 0) std::memcpy(out.data(), bytes_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
  }

  /// An array of any length up to max_size.
  template <class T>
  requires std::is_trivially_copyable_v<T> std::vector<T> values_up_to(std::size_t max_size,
                                                                       std::string_view what) {
    const auto n = value<std::uint64_t>(what);
    if (n > max_size) {
      throw checkpoint_error("sph: checkpoint " + std::string(what) + " has " + std::to_string(n) +
                             " entries, more than " + std::to_string(max_size));
    }
    need_elements(n, sizeof(T), what);
    std::vector<T> out(n);
    if (n > 0) std::memcpy(out.data(), bytes_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
    return out;
  }

  /// A string written by StateWriter::text.
  std::string text(std::string_view what) {
    const auto n = value<std::uint64_t>(what);
    need(n, what);
    std::string s(bytes_.substr(pos_, n));
    pos_ += n;
    return s;
  }

  /// A text that must equal expected (a composition or scene signature).
  void expect_text(std::string_view expected, std::string_view what) {
    const std::string got = text(what);
    if (got != expected) {
      throw checkpoint_error("sph: checkpoint " + std::string(what) + " is '" + got +
                             "', this run has '" + std::string(expected) + "'");
    }
  }

  /// True when every byte of the payload has been read.
  bool at_end() const { return pos_ == bytes_.size(); }

 private:
  void need(std::uint64_t n, std::string_view what) const {
    if (n > bytes_.size() - pos_) {
      throw checkpoint_error("sph: checkpoint payload ends inside " + std::string(what));
    }
  }

  /// As need(n * size), without the product wrapping around.
  void need_elements(std::uint64_t n, std::size_t size, std::string_view what) const {
    if (n > (bytes_.size() - pos_) / size) {
      throw checkpoint_error("sph: checkpoint payload ends inside " + std::string(what));
    }
  }

  std::string_view bytes_;
  std::size_t pos_ = 0;
};

/// Writes payload into a checkpoint file at path atomically: to path + ".tmp", flushed to
/// disk, then renamed over path, so that path always holds a complete checkpoint.
inline void write_checkpoint_file(const std::filesystem::path& path, std::string_view payload) {
  std::string file(detail::checkpoint_magic, sizeof detail::checkpoint_magic);
  detail::append_raw(file, checkpoint_format_version);
  detail::append_raw(file, std::uint64_t(payload.size()));
  file.append(payload);
  detail::append_raw(file, detail::fnv1a64(payload));
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw checkpoint_error("sph: cannot write checkpoint " + tmp.string());
  const bool written = std::fwrite(file.data(), 1, file.size(), f) == file.size() &&
                       std::fflush(f) == 0
#if defined(__unix__) || defined(__APPLE__)
                       && ::fsync(::fileno(f)) == 0
#endif
      ;
  const bool closed = std::fclose(f) == 0;
  if (!written || !closed) {
    std::filesystem::remove(tmp);
    throw checkpoint_error("sph: writing checkpoint " + tmp.string() + " failed (disk full?)");
  }
  std::filesystem::rename(tmp, path);
}

/// Verifies the bytes of a checkpoint file (magic, version, size, checksum) and returns its
/// payload. Throws checkpoint_error naming the file by `path` and the reason (not a
/// checkpoint, other version, truncated, corrupted).
inline std::string checkpoint_payload(std::string_view file, const std::string& path) {
  const std::string name = "sph: checkpoint " + path;
  constexpr std::size_t head = sizeof detail::checkpoint_magic + 4 + 8;
  if (file.size() < head ||
      std::memcmp(file.data(), detail::checkpoint_magic, sizeof detail::checkpoint_magic) != 0) {
    throw checkpoint_error(name + " is not an sph checkpoint (no SPHCHKPT header)");
  }
  std::uint32_t version;
  std::memcpy(&version, file.data() + 8, 4);
  if (version != checkpoint_format_version) {
    throw checkpoint_error(name + " has format version " + std::to_string(version) +
                           "; this build reads version " +
                           std::to_string(checkpoint_format_version));
  }
  std::uint64_t size;
  std::memcpy(&size, file.data() + 12, 8);
  // (compared without adding to size, which could wrap around)
  if (file.size() < head + 8 || size != file.size() - head - 8) {
    throw checkpoint_error(
        name + " is truncated or has trailing bytes: " + std::to_string(file.size()) +
        " bytes, the header announces a payload of " + std::to_string(size) + " bytes");
  }
  std::string payload(file.substr(head, size));
  std::uint64_t checksum;
  std::memcpy(&checksum, file.data() + head + size, 8);
  if (checksum != detail::fnv1a64(payload)) {
    throw checkpoint_error(name + " is corrupted (checksum mismatch)");
  }
  return payload;
}

/// Reads and verifies a checkpoint file; returns its payload. Throws checkpoint_error naming
/// the file and the reason (missing, not a checkpoint, other version, truncated, corrupted).
inline std::string read_checkpoint_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw checkpoint_error("sph: cannot open checkpoint " + path.string());
  const std::string file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return checkpoint_payload(file, path.string());
}

}  // namespace sph
