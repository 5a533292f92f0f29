#pragma once
/// \file file.hpp
/// \brief Reading untrusted input files with bounded resources, and numbers in
/// messages: the helpers the OUTPUT4 and JSON model readers share.
///
/// read_regular_file() reads only regular files (FIFOs, devices, sockets and
/// directories are refused before they are opened, so a FIFO cannot hang the
/// reader and /dev/zero cannot exhaust memory), refuses files beyond a stated
/// size limit and reports the operating system's reason (strerror) when a file
/// cannot be opened (missing, permission, symbolic-link loop).

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <system_error>

#include "ase/core/error.hpp"

namespace ase::io {

/// \brief An output file could not be written (disk full, no permission, ...).
///
/// Distinct from ase::invalid_input: the input was fine, the environment failed
/// (the `ase` program exits with code 5 on it).
class write_error : public std::runtime_error {
 public:
  explicit write_error(const std::string& what) : std::runtime_error(what) {}
};

/// \brief The shortest decimal form of `x` that reads back to the same double
/// (at most 17 significant digits), for messages: two distinct numbers never
/// print alike.
inline std::string format_number(double x) {
  char buf[40];
  for (int p = 15; p <= 17; ++p) {
    std::snprintf(buf, sizeof buf, "%.*g", p, x);
    if (std::strtod(buf, nullptr) == x) break;
  }
  return buf;
}

/// \brief Throws ase::invalid_input unless `path` is a usable file name (not
/// empty, no NUL character: a NUL would silently truncate the name the
/// operating system sees).
inline void check_path(const char* where, const std::string& path) {
  ASE_THROW_UNLESS(!path.empty(), where << ": argument 'path' must name a file; found an empty name");
  const std::size_t nul = path.find('\0');
  ASE_THROW_UNLESS(nul == std::string::npos, where << ": argument 'path' must not contain a NUL character; found one at "
                                                      "position "
                                                   << nul << " of '" << path.substr(0, nul) << "\\u0000...'");
}

/// \brief Reads the whole of a regular file into memory.
///
/// \param where     the public function reading (for messages)
/// \param path      the file
/// \param max_bytes largest size accepted; a larger file is refused before it is read,
///                  with a message stating the size and the limit
/// \param limit_name how the user raises the limit (named in the message)
/// \throws ase::invalid_input if the path is not a regular file, cannot be opened
///         (with the operating system's reason), or exceeds `max_bytes`.
inline std::string read_regular_file(const char* where, const std::string& path, std::uintmax_t max_bytes,
                                     const char* limit_name) {
  namespace fs = std::filesystem;
  check_path(where, path);
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);  // follows symbolic links (a loop is ELOOP)
  ASE_THROW_UNLESS(!ec, where << ": cannot open '" << path << "': " << ec.message());
  const fs::file_type type = st.type();
  ASE_THROW_UNLESS(type != fs::file_type::not_found, where << ": cannot open '" << path
                                                           << "': No such file or directory");
  ASE_THROW_UNLESS(type != fs::file_type::directory,
                   where << ": '" << path << "' is a directory; expected a regular file");
  if (type != fs::file_type::regular) {
    const char* what = type == fs::file_type::fifo        ? "a FIFO (named pipe)"
                       : type == fs::file_type::character ? "a character device"
                       : type == fs::file_type::block     ? "a block device"
                       : type == fs::file_type::socket    ? "a socket"
                                                          : "not a regular file";
    ASE_THROW_UNLESS(false, where << ": '" << path << "' is " << what
                                  << "; only regular files are read (their size is known before reading)");
  }
  const std::uintmax_t size = fs::file_size(path, ec);
  ASE_THROW_UNLESS(!ec, where << ": cannot read the size of '" << path << "': " << ec.message());
  ASE_THROW_UNLESS(size <= max_bytes, where << ": '" << path << "' is " << size << " bytes; the limit is " << max_bytes
                                            << " bytes (" << limit_name << ")");
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int e = errno;
    ASE_THROW_UNLESS(false, where << ": cannot open '" << path << "': "
                                  << (e ? std::strerror(e) : "the stream could not be opened"));
  }
  std::string data(static_cast<std::size_t>(size), '\0');
  if (size > 0) in.read(&data[0], static_cast<std::streamsize>(size));
  ASE_THROW_UNLESS(in.gcount() == static_cast<std::streamsize>(size),
                   where << ": reading '" << path << "' stopped after " << in.gcount() << " of " << size << " bytes");
  // a file that grows while it is read is not read beyond its size at the start
  return data;
}

}  // namespace ase::io
