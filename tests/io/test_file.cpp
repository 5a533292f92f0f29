// Tests of ase/io/file.hpp: only regular files are read, with a size limit and
// the operating system's reason in every refusal; numbers in messages round-trip.
#include <ase/io/file.hpp>
#include <ase/io/model.hpp>
#include <ase/io/op4_reader.hpp>
#include <ase/io/op4_writer.hpp>

#include <sys/stat.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "support/catch.hpp"

namespace test_file {

namespace fs = std::filesystem;

/// A fresh directory under the test's working directory, removed at the end.
struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& name) : path(fs::current_path() / ("test_file_tmp_" + name)) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string operator/(const std::string& f) const { return (path / f).string(); }
};

void write(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
}

}  // namespace test_file

TEST_CASE("file: numbers in messages print with enough digits to differ", "[file]") {
  using ase::io::format_number;
  CHECK(format_number(0.1) == "0.1");
  CHECK(format_number(1e308) == "1e+308");
  CHECK(format_number(-2.5) == "-2.5");
  const double a = 0.1, b = std::nextafter(0.1, 1.0);
  CHECK(format_number(a) != format_number(b));
  CHECK(std::strtod(format_number(b).c_str(), nullptr) == b);
  CHECK(std::strtod(format_number(1.0 / 3.0).c_str(), nullptr) == 1.0 / 3.0);
}

TEST_CASE("file: only regular files are read, refusals say why", "[file]") {
  using ase::io::read_regular_file;
  const test_file::TempDir dir("special");
  const std::string ok = dir / "ok.txt";
  test_file::write(ok, std::string(100, 'x'));
  CHECK(read_regular_file("t", ok, 1000, "L").size() == 100);
  // the size is checked before reading, and the message states size and limit
  REQUIRE_THROWS_WITH(read_regular_file("t", ok, 99, "the limit L"),
                      ASE_CONTAINS("is 100 bytes; the limit is 99 bytes (the limit L)"));
  REQUIRE_THROWS_WITH(read_regular_file("t", dir.path.string(), 1000, "L"),
                      ASE_CONTAINS("is a directory; expected a regular file"));
  REQUIRE_THROWS_WITH(read_regular_file("t", dir / "missing", 1000, "L"),
                      ASE_CONTAINS("cannot open") && ASE_CONTAINS("No such file or directory"));
  // a FIFO is refused before it is opened (opening it would block until a writer comes)
  const std::string fifo = dir / "fifo";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  REQUIRE_THROWS_WITH(read_regular_file("t", fifo, 1000, "L"), ASE_CONTAINS("is a FIFO (named pipe)"));
  // devices: /dev/zero would never end
  if (std::filesystem::exists("/dev/zero"))
    REQUIRE_THROWS_WITH(read_regular_file("t", "/dev/zero", 1000, "L"), ASE_CONTAINS("is a character device"));
  // a symbolic-link loop names the reason
  std::filesystem::create_symlink(dir / "b", dir / "a");
  std::filesystem::create_symlink(dir / "a", dir / "b");
  REQUIRE_THROWS_WITH(read_regular_file("t", dir / "a", 1000, "L"),
                      ASE_CONTAINS("cannot open") && ASE_CONTAINS("symbolic links"));
  // a NUL inside a path would silently truncate it
  REQUIRE_THROWS_WITH(read_regular_file("t", std::string("ok.txt\0.op4", 11), 1000, "L"),
                      ASE_CONTAINS("must not contain a NUL character"));
  REQUIRE_THROWS_WITH(read_regular_file("t", "", 1000, "L"), ASE_CONTAINS("empty name"));
  // the readers use it
  REQUIRE_THROWS_WITH(ase::io::read_op4(fifo), ASE_CONTAINS("ase::io::read_op4") && ASE_CONTAINS("FIFO"));
  REQUIRE_THROWS_WITH(ase::io::read_op4(dir.path.string()), ASE_CONTAINS("is a directory"));
  REQUIRE_THROWS_WITH(ase::io::read_model(dir.path.string()), ASE_CONTAINS("is a directory"));
  REQUIRE_THROWS_WITH(ase::io::read_model(dir / "a"), ASE_CONTAINS("symbolic links"));
  ase::io::ModelLimits small;
  small.max_file_bytes = 10;
  REQUIRE_THROWS_WITH(ase::io::read_model(ok, small), ASE_CONTAINS("ModelLimits::max_file_bytes"));
}

TEST_CASE("file: failed writes are write errors with the reason, not invalid input", "[file]") {
  const Eigen::MatrixXd one = Eigen::MatrixXd::Identity(1, 1);
  REQUIRE_THROWS_AS(ase::io::write_op4("/nonexistent-dir/x.op4", {ase::io::Op4Matrix::from_real("A", one)}),
                    ase::io::write_error);
  REQUIRE_THROWS_WITH(ase::io::write_op4("/nonexistent-dir/x.op4", {ase::io::Op4Matrix::from_real("A", one)}),
                      ASE_CONTAINS("No such file or directory"));
  if (std::filesystem::exists("/dev/full")) {
    // the error of a full disk shows only when the stream is flushed
    REQUIRE_THROWS_AS(ase::io::write_op4("/dev/full", {ase::io::Op4Matrix::from_real("A", one)}), ase::io::write_error);
  }
}

#include <sys/resource.h>

#include <csignal>
#include <thread>

namespace fs = std::filesystem;

TEST_CASE("file: printable() escapes what a terminal would obey", "[file][reliability]") {
  using ase::io::printable;
  CHECK(printable("plain text, ω_α") == "plain text, ω_α");
  CHECK(printable("\x1b[2K\r ok \x1b[8m") == "\\x1B[2K\\x0D ok \\x1B[8m");
  CHECK(printable(std::string("a\0b\x7f", 4)) == "a\\x00b\\x7F");
  CHECK(printable("\xc2\x9b" "31m") == "\\u{009B}31m");  // C1 CSI encoded as UTF-8
  CHECK(printable("\x9b" "31m \xff") == "\\x9B31m \\xFF");  // bytes that are not UTF-8
  CHECK(printable("\xed\xa0\x80") == "\\xED\\xA0\\x80");    // a UTF-16 surrogate is not UTF-8
  CHECK(printable("\xc0\xaf") == "\\xC0\\xAF");             // overlong
}

TEST_CASE("file: write_file writes whole or not at all", "[file][reliability]") {
  using test_file::TempDir;
  TempDir d("write");
  const std::string target = d / "results.json";
  const auto read = [](const std::string& p) {
    std::ifstream f(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  };
  const auto entries = [&]() {
    int n = 0;
    for (const auto& e : fs::directory_iterator(d.path)) n += e.exists();
    return n;
  };
  ase::io::write_file("test", target, "first\n");
  CHECK(read(target) == "first\n");
  // new files get the usual permissions (mkstemp's 0600 widened by the umask)
  const mode_t mask = ::umask(022);
  ase::io::write_file("test", d / "new.json", "x");
  ::umask(mask);
  CHECK((fs::status(d / "new.json").permissions() & fs::perms::others_read) != fs::perms::none);
  fs::remove(d / "new.json");
  // a failure part way (here the file size limit, EFBIG) leaves the old file and no debris
  {
    struct rlimit old;
    REQUIRE(::getrlimit(RLIMIT_FSIZE, &old) == 0);
    void (*prev)(int) = std::signal(SIGXFSZ, SIG_IGN);
    struct rlimit small = old;
    small.rlim_cur = 1000;
    REQUIRE(::setrlimit(RLIMIT_FSIZE, &small) == 0);
    bool threw = false;
    std::string what;
    try {
      ase::io::write_file("test", target, std::string(100000, 'y'));
    } catch (const ase::io::write_error& e) {
      threw = true;
      what = e.what();
    }
    ::setrlimit(RLIMIT_FSIZE, &old);
    std::signal(SIGXFSZ, prev);
    CHECK(threw);
    CHECK_THAT(what, ASE_CONTAINS("test: writing '") && ASE_CONTAINS("results.json' failed: File too large"));
    CHECK(read(target) == "first\n");
    CHECK(entries() == 1);  // no temporary file left
  }
  // two writers of one file: every read sees one complete version
  {
    const std::string a(200000, 'a'), b(300000, 'b');
    std::thread t1([&] { for (int i = 0; i < 30; ++i) ase::io::write_file("test", target, a); });
    std::thread t2([&] { for (int i = 0; i < 30; ++i) ase::io::write_file("test", target, b); });
    int torn = 0;
    for (int i = 0; i < 60; ++i) {
      const std::string now = read(target);
      torn += !(now == a || now == b || now == "first\n");
    }
    t1.join();
    t2.join();
    CHECK(torn == 0);
    CHECK(entries() == 1);
  }
  // a directory is refused with the reason; a non-regular file (/dev/null) is written directly
  CHECK_THROWS_WITH(ase::io::write_file("test", d.path.string(), "x"), ASE_CONTAINS("Is a directory"));
  ase::io::write_file("test", "/dev/null", "discarded");
  // a directory that cannot be written: nothing created, the reason given
  if (::geteuid() != 0) {
    fs::create_directories(d.path / "ro");
    fs::permissions(d.path / "ro", fs::perms::owner_read | fs::perms::owner_exec);
    CHECK_THROWS_WITH(ase::io::write_file("test", d / "ro/x.json", "x"),
                      ASE_CONTAINS("cannot open") && ASE_CONTAINS("(a temporary file in") &&
                          ASE_CONTAINS("Permission denied"));
    fs::permissions(d.path / "ro", fs::perms::owner_all);
  }
}
