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
///
/// write_file() writes an output whole or not at all (a temporary file in the target's
/// directory, renamed over the target); printable() and xml_text() make untrusted
/// strings safe for a terminal and for XML.

#include <cstdint>
#include <stdexcept>
#include <string>

#include "ase/core/config.hpp"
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
ASE_INLINE std::string format_number(double x);

/// \brief Throws ase::invalid_input unless `path` is a usable file name (not
/// empty, no NUL character: a NUL would silently truncate the name the
/// operating system sees).
ASE_INLINE void check_path(const char* where, const std::string& path);

/// \brief Reads the whole of a regular file into memory.
///
/// \param where     the public function reading (for messages)
/// \param path      the file
/// \param max_bytes largest size accepted; a larger file is refused before it is read,
///                  with a message stating the size and the limit
/// \param limit_name how the user raises the limit (named in the message)
/// \throws ase::invalid_input if the path is not a regular file, cannot be opened
///         (with the operating system's reason), or exceeds `max_bytes`.
ASE_INLINE std::string read_regular_file(const char* where, const std::string& path, std::uintmax_t max_bytes,
                                         const char* limit_name);

/// \brief Decodes one UTF-8 sequence of `s` at `i`: its length (1-4), or 0 when the
/// bytes there are not well-formed UTF-8 (overlong forms, surrogates and values above
/// U+10FFFF are not). `cp` receives the code point.
ASE_INLINE std::size_t utf8_sequence(const std::string& s, std::size_t i, char32_t& cp);

/// \brief `s` safe to print on a terminal: control characters (C0, DEL, C1) are shown
/// as \xNN or \u{NNNN} escapes, bytes that are not UTF-8 as \xNN, so a string from a
/// model file cannot move the cursor, erase a line or hide text.
ASE_INLINE std::string printable(const std::string& s);

/// \brief `s` as XML character data (text or an attribute value): the markup characters
/// escaped, and characters XML 1.0 does not allow (controls other than tab, newline and
/// carriage return; U+FFFE, U+FFFF; bytes that are not UTF-8) replaced by U+FFFD.
ASE_INLINE std::string xml_text(const std::string& s);

/// \brief Writes `text` to `path` whole or not at all.
///
/// A regular file (or a new one) is written to a temporary file in the same directory,
/// flushed to disk and renamed over `path`: a reader never sees a partial file, two
/// writers leave one complete file, and a failure (disk full, file size limit, no
/// permission) removes the temporary file and leaves `path` as it was. A path that is
/// not a regular file (a terminal, /dev/null, a pipe) is written directly. A symbolic
/// link is followed (the file it names is replaced).
/// \throws ase::invalid_input for an empty path or one with a NUL; ase::io::write_error
///         (with the operating system's reason) when the file cannot be written.
ASE_INLINE void write_file(const char* where, const std::string& path, const std::string& text);

}  // namespace ase::io

#if !ASE_COMPILED
#include "ase/io/file-inl.hpp"
#endif
