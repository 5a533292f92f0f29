// The peak heap of reading a model (docs/model-format.md, "Limits"): for generated files
// (inline Q with full-precision entries, inline Q of terse [0,0] entries, an OUTPUT4
// file of zero matrices) the peak of live heap bytes while io::read_model runs stays
// within the stated rule, and once it returns only the problem's matrices are left.
//
// Bytes are counted, not resident size: malloc, calloc, realloc, free and the aligned
// allocators are replaced in this executable (glibc's __libc_* do the work) and add or
// subtract malloc_usable_size of each block, so the count is deterministic and covers
// operator new (libstdc++ calls malloc) and Eigen's aligned allocations alike. Its own
// executable: the replacement would count for every test linked with it. AddressSanitizer,
// ThreadSanitizer and MemorySanitizer replace malloc themselves, so there it reports
// "skipped" (exit code 77, ctest's SKIP_RETURN_CODE) instead of counting.

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#if defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || __has_feature(memory_sanitizer)
#define ASE_PARSE_MEMORY_SKIP 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define ASE_PARSE_MEMORY_SKIP 1
#endif

#ifndef ASE_PARSE_MEMORY_SKIP
#include <malloc.h>
#include <mm_malloc.h>  // declared before the replacements below, which match their noexcept

#include <atomic>

extern "C" {
void* __libc_malloc(std::size_t);
void __libc_free(void*);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
}

namespace parse_memory {
std::atomic<std::int64_t> live{0}, peak{0};
void added(void* p) {
  if (!p) return;
  const std::int64_t now = live.fetch_add(std::int64_t(malloc_usable_size(p))) + std::int64_t(malloc_usable_size(p));
  std::int64_t seen = peak.load();
  while (now > seen && !peak.compare_exchange_weak(seen, now)) {
  }
}
void removed(void* p) {
  if (p) live.fetch_sub(std::int64_t(malloc_usable_size(p)));
}
}  // namespace parse_memory

extern "C" {
void* malloc(std::size_t n) noexcept {
  void* p = __libc_malloc(n);
  parse_memory::added(p);
  return p;
}
void free(void* p) noexcept {
  parse_memory::removed(p);
  __libc_free(p);
}
void* calloc(std::size_t n, std::size_t s) noexcept {
  void* p = __libc_calloc(n, s);
  parse_memory::added(p);
  return p;
}
void* realloc(void* old, std::size_t n) noexcept {
  const std::int64_t before = old ? std::int64_t(malloc_usable_size(old)) : 0;
  void* p = __libc_realloc(old, n);
  if (p || n == 0) parse_memory::live.fetch_sub(before);  // the old block is gone (moved or freed)
  parse_memory::added(p);
  return p;
}
void* memalign(std::size_t a, std::size_t n) noexcept {
  void* p = __libc_memalign(a, n);
  parse_memory::added(p);
  return p;
}
void* aligned_alloc(std::size_t a, std::size_t n) noexcept { return memalign(a, n); }
int posix_memalign(void** out, std::size_t a, std::size_t n) noexcept {
  void* p = memalign(a, n);
  if (!p) return ENOMEM;
  *out = p;
  return 0;
}
}
#endif

#include <ase/io/model.hpp>

#ifndef ASE_PARSE_MEMORY_SKIP  // the checks need the counters above
namespace parse_memory {

int failures = 0;

void write(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
}

/// An n x n real matrix as JSON rows: the identity times `scale`, terse zeros.
std::string diagonal_json(int n, double scale) {
  std::string s = "[";
  for (int i = 0; i < n; ++i) {
    s += i ? ",[" : "[";
    for (int j = 0; j < n; ++j) s += (j ? "," : "") + (i == j ? std::to_string(scale * (i + 1)) : std::string("0"));
    s += "]";
  }
  return s + "]";
}

/// A model of nh modes and nk reduced frequencies with Q inline; entries "[0,0]" (terse)
/// or "[0.1234567, 0.7654321]"-like (full precision, 24 bytes of text each).
std::string inline_model(int nh, int nk, bool terse) {
  std::string s = "{\"format\": \"ase-model-1\", \"structure\": {\"Mhh\": " + diagonal_json(nh, 1.0) +
                  ", \"Khh\": " + diagonal_json(nh, 4.0) + "},\n\"aero\": {\"k\": [";
  for (int l = 0; l < nk; ++l) s += (l ? "," : "") + std::to_string(0.01 * (l + 1));
  s += "], \"semichord\": 1.0, \"Q\": [";
  std::uint32_t seed = 1;
  const auto digits = [&seed]() {
    seed = seed * 1664525u + 1013904223u;
    return std::to_string(1000000 + seed % 9000000);
  };
  for (int l = 0; l < nk; ++l) {
    s += l ? ",\n[" : "\n[";
    for (int i = 0; i < nh; ++i) {
      s += i ? ",[" : "[";
      for (int j = 0; j < nh; ++j) {
        if (j) s += ",";
        s += terse ? "[0,0]" : "[0." + digits() + ", 0." + digits() + "]";
      }
      s += "]";
    }
    s += "]";
  }
  return s + "]},\n\"flight\": {\"velocities\": [0.5, 1.0], \"density\": 0.2}}\n";
}

/// An OUTPUT4 text file (1P,5E16.9) with the n x n identity "MI" and an n x (nk n) zero
/// matrix "QZ": each holds only the values it needs (the zero matrix one column).
std::string op4_file(int n, int nk) {
  char line[128];
  std::string s;
  std::snprintf(line, sizeof line, "%8d%8d%8d%8d%-8s1P,5E16.9\n", n, n, 1, 2, "MI");
  s += line;
  for (int j = 1; j <= n; ++j) {
    std::snprintf(line, sizeof line, "%8d%8d%8d\n%16.9E\n", j, j, 1, 1.0);
    s += line;
  }
  std::snprintf(line, sizeof line, "%8d%8d%8d\n%16.9E\n", n + 1, 1, 1, 1.0);
  s += line;
  std::snprintf(line, sizeof line, "%8d%8d%8d%8d%-8s1P,5E16.9\n", nk * n, n, 2, 2, "QZ");
  s += line;
  std::snprintf(line, sizeof line, "%8d%8d%8d\n%16.9E\n", nk * n + 1, 1, 1, 1.0);
  return s + line;
}

std::string op4_model(int nk) {
  std::string s = "{\"format\": \"ase-model-1\", \"structure\": {\"Mhh\": {\"op4\": \"parse_memory.op4\", \"name\": "
                  "\"MI\"}, \"Khh\": {\"op4\": \"parse_memory.op4\", \"name\": \"MI\"}},\n\"aero\": {\"k\": [";
  for (int l = 0; l < nk; ++l) s += (l ? "," : "") + std::to_string(0.01 * (l + 1));
  return s + "], \"semichord\": 1.0, \"op4\": {\"file\": \"parse_memory.op4\", \"name\": \"QZ\", \"sign\": \"ase\"}},\n"
             "\"flight\": {\"velocities\": [0.5, 1.0], \"density\": 0.2}}\n";
}

/// Reads `path` and checks the rule of docs/model-format.md ("Limits"): the peak is at most
/// F + M + P + 1 MiB, F the model file's bytes, P the bytes of the problem's matrices (16
/// per entry of Q, 8 per entry of a real matrix, Bhh included when it is left out) and M
/// what is held beside them while reading (16 bytes per entry of each OUTPUT4 matrix the
/// model references, 8 per entry of each inline real matrix); once read_model returns,
/// at most P + 1 MiB is left.
void check(const std::string& what, const std::string& path, double file_bytes, double problem_bytes,
           double held_bytes, std::size_t modes) {
  const std::int64_t before = live.load();
  peak.store(before);
  std::int64_t kept = 0;
  {
    const ase::analysis::Problem p = ase::io::read_model(path);
    kept = live.load() - before;
    if (std::size_t(p.table.nh) != modes) {
      std::printf("FAILED %s: %ld modes read, expected %zu\n", what.c_str(), long(p.table.nh), modes);
      ++failures;
    }
  }
  const double used = double(peak.load() - before), constant = 1 << 20;
  const double bound = file_bytes + held_bytes + problem_bytes + constant, kept_bound = problem_bytes + constant;
  const bool ok = used <= bound && double(kept) <= kept_bound;
  std::printf("%s %s: F %.2f MB, M %.2f MB, P %.2f MB: peak %.2f MB (%.2f x F, F + M + P + %.2f MB; bound %.2f MB), "
              "kept %.2f MB (bound %.2f MB)\n",
              ok ? "ok" : "FAILED", what.c_str(), file_bytes / 1e6, held_bytes / 1e6, problem_bytes / 1e6, used / 1e6,
              used / file_bytes, (used - file_bytes - held_bytes - problem_bytes) / 1e6, bound / 1e6,
              double(kept) / 1e6, kept_bound / 1e6);
  if (!ok) ++failures;
}

double size_of(const std::string& path) {
  std::ifstream f(path, std::ios::binary | std::ios::ate);
  return double(f.tellg());
}

}  // namespace parse_memory
#endif

int main() {
#ifdef ASE_PARSE_MEMORY_SKIP
  std::printf("skipped: the sanitizer replaces malloc, so this executable cannot count the heap\n");
  return 77;
#else
  using namespace parse_memory;
  const auto inline_case = [](const char* what, const char* path, int nh, int nk, bool terse) {
    write(path, inline_model(nh, nk, terse));
    const double square = double(nh) * nh;
    // P: Q, Mhh, Khh and the zero Bhh; M: the packed rows of Mhh and Khh
    check(what, path, size_of(path), 16 * square * nk + 3 * 8 * square, 2 * 8 * square, std::size_t(nh));
  };
  inline_case("inline Q, full-precision entries", "parse_memory_inline.json", 60, 60, false);
  inline_case("inline Q, [0,0] entries", "parse_memory_terse.json", 60, 100, true);
  {
    const int nh = 128, nk = 32;
    const double square = double(nh) * nh;
    write("parse_memory.op4", op4_file(nh, nk));
    write("parse_memory_op4.json", op4_model(nk));
    // P: Q, Mhh, Khh and the zero Bhh; M: the file's matrices QZ and MI (complex doubles)
    check("OUTPUT4 zero matrices", "parse_memory_op4.json",
          size_of("parse_memory_op4.json") + size_of("parse_memory.op4"), 16 * square * nk + 3 * 8 * square,
          16 * square * nk + 16 * square, std::size_t(nh));
  }
  return failures == 0 ? 0 : 1;
#endif
}
