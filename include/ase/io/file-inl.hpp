#pragma once
/// \file file-inl.hpp
/// \brief Definitions of <ase/io/file.hpp> (core/config.hpp, `ASE_INLINE`).

#include "ase/io/file.hpp"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <system_error>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace ase::io {

ASE_INLINE std::string format_number(double x) {
  char buf[40];
  for (int p = 15; p <= 17; ++p) {
    std::snprintf(buf, sizeof buf, "%.*g", p, x);
    if (std::strtod(buf, nullptr) == x) break;
  }
  return buf;
}

ASE_INLINE void check_path(const char* where, const std::string& path) {
  ASE_THROW_UNLESS(!path.empty(), where << ": argument 'path' must name a file; found an empty name");
  const std::size_t nul = path.find('\0');
  ASE_THROW_UNLESS(nul == std::string::npos, where << ": argument 'path' must not contain a NUL character; found one at "
                                                      "position "
                                                   << nul << " of '" << path.substr(0, nul) << "\\u0000...'");
}

ASE_INLINE std::string read_regular_file(const char* where, const std::string& path, std::uintmax_t max_bytes,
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

ASE_INLINE std::size_t utf8_sequence(const std::string& s, std::size_t i, char32_t& cp) {
  const unsigned char c = static_cast<unsigned char>(s[i]);
  if (c < 0x80) {
    cp = c;
    return 1;
  }
  std::size_t n = c >= 0xF0 ? 4 : c >= 0xE0 ? 3 : c >= 0xC0 ? 2 : 0;
  if (n == 0 || c > 0xF4 || i + n > s.size()) return 0;
  char32_t v = c & (0x7F >> n);
  for (std::size_t k = 1; k < n; ++k) {
    const unsigned char d = static_cast<unsigned char>(s[i + k]);
    if ((d & 0xC0) != 0x80) return 0;
    v = (v << 6) | (d & 0x3F);
  }
  const char32_t lowest[] = {0, 0, 0x80, 0x800, 0x10000};
  if (v < lowest[n] || v > 0x10FFFF || (v >= 0xD800 && v <= 0xDFFF)) return 0;
  cp = v;
  return n;
}

ASE_INLINE std::string printable(const std::string& s) {
  std::string r;
  r.reserve(s.size());
  char buf[16];
  for (std::size_t i = 0; i < s.size();) {
    char32_t cp = 0;
    const std::size_t n = utf8_sequence(s, i, cp);
    if (n == 0) {
      std::snprintf(buf, sizeof buf, "\\x%02X", unsigned(static_cast<unsigned char>(s[i])));
      r += buf;
      ++i;
    } else if (cp < 0x20 || cp == 0x7F) {
      std::snprintf(buf, sizeof buf, "\\x%02X", unsigned(cp));
      r += buf;
      ++i;
    } else if (cp >= 0x80 && cp <= 0x9F) {
      std::snprintf(buf, sizeof buf, "\\u{%04X}", unsigned(cp));
      r += buf;
      i += n;
    } else {
      r.append(s, i, n);
      i += n;
    }
  }
  return r;
}

ASE_INLINE std::string xml_text(const std::string& s) {
  std::string r;
  r.reserve(s.size());
  for (std::size_t i = 0; i < s.size();) {
    char32_t cp = 0;
    const std::size_t n = utf8_sequence(s, i, cp);
    if (n == 0 || (cp < 0x20 && cp != 0x09 && cp != 0x0A && cp != 0x0D) || cp == 0xFFFE || cp == 0xFFFF) {
      r += "\xEF\xBF\xBD";  // U+FFFD
      i += n == 0 ? 1 : n;
      continue;
    }
    if (cp == '&') r += "&amp;";
    else if (cp == '<') r += "&lt;";
    else if (cp == '>') r += "&gt;";
    else if (cp == '"') r += "&quot;";
    else r.append(s, i, n);
    i += n;
  }
  return r;
}

ASE_INLINE void write_file(const char* where, const std::string& path, const std::string& text) {
  namespace fs = std::filesystem;
  check_path(where, path);
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  const bool exists = !ec && fs::exists(st);
  const auto fail = [&](const std::string& what, int e) {
    throw write_error(std::string(where) + ": " + what + ": " + std::strerror(e ? e : EIO));
  };
  const auto write_all = [&](int fd) -> int {
    std::size_t done = 0;
    while (done < text.size()) {
      const ssize_t w = ::write(fd, text.data() + done, text.size() - done);
      if (w < 0 && errno == EINTR) continue;
      if (w <= 0) return w < 0 ? errno : ENOSPC;
      done += std::size_t(w);
    }
    return 0;
  };
  if (exists && fs::is_directory(st)) fail("cannot open '" + path + "' for writing", EISDIR);
  if (exists && !fs::is_regular_file(st)) {
    errno = 0;
    const int fd = ::open(path.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC);
    if (fd < 0) fail("cannot open '" + path + "' for writing", errno);
    const int e = write_all(fd);
    if (e != 0) {
      ::close(fd);
      fail("writing '" + path + "' failed", e);
    }
    if (::close(fd) != 0) fail("writing '" + path + "' failed", errno);
    return;
  }
  std::string target = path;
  if (exists) {
    const fs::path c = fs::canonical(path, ec);
    if (!ec) target = c.string();
  }
  const std::size_t slash = target.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : slash == 0 ? "/" : target.substr(0, slash);
  std::string tmp = target + ".tmp-XXXXXX";
  errno = 0;
  const int fd = ::mkstemp(&tmp[0]);
  if (fd < 0) fail("cannot open '" + path + "' for writing (a temporary file in '" + dir + "')", errno);
  const auto discard = [&](const std::string& what, int e) {
    ::close(fd);
    ::unlink(tmp.c_str());
    fail(what, e);
  };
  // the permissions a new file gets (mkstemp makes 0600), or those of the file replaced
  mode_t mode = 0;
  if (exists) {
    struct stat sb;
    mode = ::stat(target.c_str(), &sb) == 0 ? (sb.st_mode & 07777) : 0644;
  } else {
    const mode_t mask = ::umask(0);
    ::umask(mask);
    mode = 0666 & ~mask;
  }
  if (::fchmod(fd, mode) != 0) discard("cannot set the permissions of '" + tmp + "'", errno);
  int e = write_all(fd);
  if (e != 0) discard("writing '" + path + "' failed", e);
  if (::fsync(fd) != 0 && errno != EINVAL && errno != EROFS) discard("writing '" + path + "' failed", errno);
  if (::close(fd) != 0) {
    e = errno;
    ::unlink(tmp.c_str());
    fail("writing '" + path + "' failed", e);
  }
  if (std::rename(tmp.c_str(), target.c_str()) != 0) {
    e = errno;
    ::unlink(tmp.c_str());
    fail("cannot replace '" + path + "'", e);
  }
}

}  // namespace ase::io
