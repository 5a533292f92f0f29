#pragma once
/// \file op4_writer.hpp
/// \brief The NASTRAN OUTPUT4 writer: write_op4 (a stream or a file), write_op4_string. ASCII
/// or binary (either byte order, 32- or 64-bit record keys), dense or sparse columns, as
/// Op4WriteOptions say; what it writes, io/op4_reader.hpp reads back bit for bit.

#include <iosfwd>
#include <string>
#include <vector>

#include "ase/core/config.hpp"
#include "ase/io/file.hpp"  // write_error, which the writers throw
#include "ase/io/op4.hpp"

namespace ase::io {

/// \brief Writes matrices in OUTPUT4 form (ASCII or binary as `options` say).
ASE_INLINE void write_op4(std::ostream& os, const std::vector<Op4Matrix>& matrices, const Op4WriteOptions& options = {});

/// \brief write_op4 into a string (binary content is returned byte for byte).
ASE_INLINE std::string write_op4_string(const std::vector<Op4Matrix>& matrices, const Op4WriteOptions& options = {});

/// \brief write_op4 to a file.
ASE_INLINE void write_op4(const std::string& path, const std::vector<Op4Matrix>& matrices,
                          const Op4WriteOptions& options = {});

}  // namespace ase::io

#if !ASE_COMPILED
#include "ase/io/op4_writer-inl.hpp"
#endif
