#pragma once
/// \file op4_reader.hpp
/// \brief The NASTRAN OUTPUT4 reader: parse_op4 (bytes in memory), read_op4 (a file).
///
///
/// Every variant OUTPUT4 writes is read:
///  - ASCII (formatted, the Fortran format string on the header line, e.g.
///    `1P,5E16.9`; `D` exponents and exponent-only fields such as `1.0-300` too)
///    and binary (Fortran unformatted sequential records, each framed by a 4-byte
///    byte count before and after);
///  - binary in either byte order (detected from the first record marker) and
///    with 32- or 64-bit record keys (header record of 24 or 48 bytes);
///  - dense columns (ICOL, IROW = first row, NW, values) and sparse columns
///    (IROW = 0, then strings); non-BIGMAT strings carry one header word
///    IS = IROW + 65536 (L + 1), BIGMAT strings (NROW < 0 in the header, or
///    NROW >= 65536) carry two words L + 1, IROW; L is the string's length in
///    words;
///  - types 1 (real single), 2 (real double), 3 (complex single), 4 (complex double).
///
/// Word counts. In binary files a word is 4 bytes with 32-bit keys (a double is
/// two words) and 8 bytes with 64-bit keys (every real is one 8-byte word). In
/// ASCII files the NW of a dense column counts numbers (a complex entry is two),
/// while sparse NW and string lengths L count words as in binary with 32-bit keys.
/// Each matrix ends with the dummy column record ICOL = NCOL + 1.
///
/// Matrices keep the order of the file and repeated names are kept: NASTRAN
/// writes one QHH per Mach number and reduced frequency under the same name.
/// Malformed input (truncated records, inconsistent record lengths, indices out
/// of range, non-finite values, bad headers) throws ase::invalid_input naming the
/// source and what was wrong there.

#include <string>

#include "ase/core/config.hpp"
#include "ase/io/op4.hpp"

namespace ase::io {

/// \brief Parses OUTPUT4 content held in memory (binary or ASCII, detected).
/// \param bytes  the file's bytes
/// \param source a label for messages (usually the file name)
ASE_INLINE Op4File parse_op4(const std::string& bytes, const std::string& source = "<memory>",
                             const Op4ReadOptions& options = {});

/// \brief Reads an OUTPUT4 file (binary or ASCII, detected from its first bytes).
/// Only regular files are read (read_regular_file()), up to Op4ReadOptions::max_file_bytes.
ASE_INLINE Op4File read_op4(const std::string& path, const Op4ReadOptions& options = {});


}  // namespace ase::io

#if !ASE_COMPILED
#include "ase/io/op4_reader-inl.hpp"
#endif
