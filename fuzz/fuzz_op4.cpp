// libFuzzer target: the NASTRAN OUTPUT4 reader must reject any malformed input
// with ase::invalid_input and never crash, hang or read out of bounds. When an
// input parses, writing it back (binary and ASCII) and reading again must give
// the same matrices.
#include <ase/io/op4_reader.hpp>
#include <ase/io/op4_writer.hpp>

#include <cstdint>
#include <cstdlib>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  ase::io::Op4ReadOptions opt;
  opt.max_entries = 1 << 16;  // keep allocations small under the fuzzer
  ase::io::Op4File f;
  try {
    f = ase::io::parse_op4(bytes, "fuzz", opt);
  } catch (const ase::invalid_input&) {
    return 0;
  }
  for (int binary = 0; binary < 2; ++binary) {
    ase::io::Op4WriteOptions w;
    w.binary = binary;
    std::string again;
    try {
      again = ase::io::write_op4_string(f.matrices, w);
    } catch (const ase::invalid_input&) {
      return 0;  // e.g. a name with an inner blank cannot be written back
    }
    const ase::io::Op4File g = ase::io::parse_op4(again, "fuzz-roundtrip", opt);
    if (g.matrices.size() != f.matrices.size()) std::abort();
    for (std::size_t i = 0; i < f.matrices.size(); ++i)
      if (!(g.matrices[i].values == f.matrices[i].values) || g.matrices[i].name != f.matrices[i].name ||
          g.matrices[i].type != f.matrices[i].type)
        if (!binary || f.matrices[i].is_double()) std::abort();  // binary single rounds to float
  }
  return 0;
}
