// Tests of ase/io/op4.hpp: round trips over every OUTPUT4 variant the writer
// produces, the BAH wing file of the NASTRAN aeroelastic handbook, the QHHL
// split, and malformed input.
#include <ase/io/nastran_aero.hpp>
#include <ase/io/op4_reader.hpp>
#include <ase/io/op4_writer.hpp>

#include <cstring>
#include <fstream>
#include <random>

#include "support/catch.hpp"

using ase::io::Op4File;
using ase::io::Op4Matrix;
using ase::io::Op4Storage;
using ase::io::Op4WriteOptions;
using ase_test::WithinAbs;
using ase_test::WithinRel;

namespace {

// A matrix with zero columns, gaps inside columns and a full column, so that
// dense and sparse storage both have something to do.
Op4Matrix sample(const std::string& name, int type, Eigen::Index rows, Eigen::Index cols, unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::MatrixXcd m = Eigen::MatrixXcd::Zero(rows, cols);
  const bool cplx = type >= 3, single = type == 1 || type == 3;
  for (Eigen::Index j = 0; j < cols; ++j)
    for (Eigen::Index i = 0; i < rows; ++i) {
      if (j == 1 || (i + 2 * j) % 3 == 0) continue;  // column 1 all zero
      double re = u(gen) * std::pow(10.0, double(int(i) - 3));
      double im = cplx ? u(gen) : 0.0;
      if (single) {
        // volatile: g++ 12 -O2 was seen to drop a plain double(float(x)) here
        volatile float fr = float(re), fi = float(im);
        re = double(fr);
        im = double(fi);
      }
      m(i, j) = {re, im};
    }
  if (!single && rows > 2 && cols > 3) m(rows - 1, 3) = {1e-300, cplx ? -2.5e200 : 0.0};  // 3-digit exponents
  Op4Matrix r;
  r.name = name;
  r.type = type;
  r.form = rows == cols ? 1 : 2;
  r.values = m;
  return r;
}

void check_equal(const Op4Matrix& a, const Op4Matrix& b) {
  REQUIRE(a.name == b.name);
  REQUIRE(a.type == b.type);
  REQUIRE(a.form == b.form);
  REQUIRE(a.rows() == b.rows());
  REQUIRE(a.cols() == b.cols());
    for (Eigen::Index j = 0; j < a.cols(); ++j)
    for (Eigen::Index i = 0; i < a.rows(); ++i) {
      const std::complex<double> x = a.values(i, j), y = b.values(i, j);
      CHECK(x == y);
    }
}

bool have_file(const std::string& path) {
  std::ifstream f(path);
  return bool(f);
}

}  // namespace

TEST_CASE("op4: round trip of every variant (ASCII/binary, endianness, keys, storage, type)", "[op4]") {
  for (int binary = 0; binary < 2; ++binary)
    for (int big = 0; big < (binary ? 2 : 1); ++big)
      for (int key64 = 0; key64 < (binary ? 2 : 1); ++key64)
        for (Op4Storage st : {Op4Storage::dense, Op4Storage::sparse, Op4Storage::bigmat})
          for (int type = 1; type <= 4; ++type) {
            CAPTURE(binary, big, key64, int(st), type);
            Op4WriteOptions o;
            o.binary = binary;
            o.big_endian = big;
            o.key64 = key64;
            o.storage = st;
            const std::vector<Op4Matrix> in = {sample("QHH", type, 7, 5, 1), sample("KHH", type, 4, 4, 2),
                                               sample("QHH", type, 7, 5, 3), sample("EMPTY", type, 3, 2, 4)};
            std::vector<Op4Matrix> mats = in;
            mats[3].values.setZero();
            const std::string bytes = ase::io::write_op4_string(mats, o);
            const Op4File f = ase::io::parse_op4(bytes, "roundtrip");
            REQUIRE(f.matrices.size() == 4);
            CHECK(f.binary == bool(binary));
            if (binary) {
              CHECK(f.big_endian == bool(big));
              CHECK(f.key64 == bool(key64));
            }
            for (size_t i = 0; i < 4; ++i) check_equal(mats[i], f.matrices[i]);
            // repeated names are kept as a list, in file order
            REQUIRE(f.count("qhh") == 2);
            CHECK(f.find("QHH")[1]->values == f.matrices[2].values);
            CHECK(&f.get("QHH", 1) == &f.matrices[2]);
          }
}

TEST_CASE("op4: header fields and sizes 0 and 1", "[op4]") {
  Op4Matrix one = Op4Matrix::from_real("ONE", Eigen::MatrixXd::Constant(1, 1, 3.25));
  CHECK(one.form == 6);
  Op4Matrix none = Op4Matrix::from_real("NONE", Eigen::MatrixXd(0, 0));
  Op4Matrix wide = Op4Matrix::from_complex("W", Eigen::MatrixXcd::Constant(1, 3, {1.0, -2.0}));
  for (int binary = 0; binary < 2; ++binary) {
    Op4WriteOptions o;
    o.binary = binary;
    const Op4File f = ase::io::parse_op4(ase::io::write_op4_string({one, none, wide}, o));
    REQUIRE(f.matrices.size() == 3);
    CHECK(f.matrices[0].values(0, 0).real() == 3.25);
    CHECK(f.matrices[0].form == 6);
    CHECK(f.matrices[1].rows() == 0);
    CHECK(f.matrices[2].is_complex());
    CHECK(f.matrices[2].values(0, 2) == std::complex<double>(1.0, -2.0));
    REQUIRE_THROWS_WITH(f.matrices[2].real(), ASE_CONTAINS("must be real"));
    REQUIRE_THROWS_WITH(f.get("MISSING"), ASE_CONTAINS("'MISSING' not found"));
  }
}

TEST_CASE("op4: hand-written ASCII with D exponents, sparse strings and BIGMAT", "[op4]") {
  // 3 x 2 real double: column 1 dense rows 2-3, column 2 via a sparse string.
  const std::string dense =
      "       2       3       2       2A       1P,3D23.16\n"
      "       1       2       2\n"
      " 1.5000000000000000D+00-2.0000000000000000D-01\n"
      "       3       1       1\n"
      " 1.0000000000000000D+00\n";
  const Op4File f = ase::io::parse_op4(dense);
  REQUIRE(f.matrices.size() == 1);
  CHECK(f.matrices[0].values(1, 0).real() == 1.5);
  CHECK(f.matrices[0].values(2, 0).real() == -0.2);
  // Non-BIGMAT sparse: IS = IROW + 65536 (L + 1), L = 2 words (one double)
  const std::string sparse =
      "       2       3       2       2S       1P,3E23.16\n"
      "       2       0       3\n"
      "      196610\n"
      " 4.0000000000000000E+00\n"
      "       3       1       1\n"
      " 1.0000000000000000E+00\n";
  CHECK(65536 * 3 + 2 == 196610);
  const Op4File s = ase::io::parse_op4(sparse);
  CHECK(s.matrices[0].values(1, 1).real() == 4.0);
  CHECK(s.matrices[0].values.cwiseAbs().sum() == 4.0);
  // BIGMAT: NROW negative, string header "L+1 IROW"
  const std::string big =
      "       2      -3       2       2B       1P,3E23.16\n"
      "       1       0       4\n"
      "       3       3\n"
      "-7.0000000000000000E+00\n"
      "       3       1       1\n"
      " 1.0000000000000000E+00\n";
  const Op4File b = ase::io::parse_op4(big);
  CHECK(b.matrices[0].rows() == 3);
  CHECK(b.matrices[0].values(2, 0).real() == -7.0);
}

TEST_CASE("op4: BAH wing (NASTRAN handbook HA145B) from the shared data", "[op4][data]") {
  const std::string path = std::string(ASE_SHARED_DATA_DIR) + "/bah-wing-ha145b.op4";
  if (!have_file(path)) {
    WARN("SKIPPED: " << path << " is not present (the BAH wing OP4 file is not part of the project)");
    return;
  }
  const Op4File f = ase::io::read_op4(path);
  REQUIRE(f.names() == std::vector<std::string>{"KHH", "MHH", "QHHL"});
  CHECK_FALSE(f.binary);
  const Eigen::MatrixXd K = f.get("KHH").real(), M = f.get("MHH").real();
  REQUIRE(K.rows() == 10);
  REQUIRE(K.cols() == 10);
  CHECK(f.get("KHH").form == 6);
  CHECK(f.get("KHH").type == 2);
  // Diagonal values as printed in the file
  CHECK(K(0, 0) == 1.336571171e+03);
  CHECK(K(1, 1) == 2.753223868e+04);
  CHECK(K(7, 7) == 1.323620618e+05);
  CHECK((K - Eigen::MatrixXd(K.diagonal().asDiagonal())).isZero(0.0));
  CHECK((M - Eigen::MatrixXd(M.diagonal().asDiagonal())).isZero(0.0));
  CHECK((M.diagonal().array() > 0.0).all());
  const Op4Matrix& q = f.get("QHHL");
  REQUIRE(q.rows() == 10);
  REQUIRE(q.cols() == 70);
  CHECK(q.type == 4);
  CHECK(q.values(0, 0) == std::complex<double>(1.649469876e+00, -9.973875097e-04));
  CHECK(q.values(1, 0) == std::complex<double>(-1.757759442e+00, 3.135701492e-04));

  Eigen::VectorXd k(7);
  k << 0.000001, 0.001, 0.05, 0.1, 0.2, 0.5, 1.0;
  const ase::AeroTable t = ase::io::split_aero_table(q, k, 65.616);
  REQUIRE(t.size() == 7);
  CHECK(t.nh == 10);
  CHECK(t.semichord == 65.616);
  // NASTRAN's sign (force +qQu) is turned into ase's (P = -qQξ, Eq. 2.38)
  for (Eigen::Index i = 0; i < 7; ++i) CHECK(t.Q[size_t(i)] == -q.values.middleCols(10 * i, 10));
  // In ase's sign the aerodynamic damping is positive: Im Q_ii > 0 at k > 0 for every mode,
  // and the apparent mass makes Re Q_ii < 0 at k = 1.
  for (Eigen::Index i = 0; i < 10; ++i) {
    CHECK(t.Q[3](i, i).imag() > 0.0);
    CHECK(t.Q[6](i, i).real() < 0.0);
  }
  // Near k = 0 the aerodynamic matrix is (nearly) real: the imaginary part
  // grows with k (Im Q ~ k dQ/dk).
  const double im0 = t.Q[0].imag().norm(), re0 = t.Q[0].real().norm();
  const double im3 = t.Q[3].imag().norm();
  CHECK(im0 < 1e-3 * re0);
  CHECK(im3 > 100.0 * im0);
  // Round trip of the real file through the writer, ASCII and binary.
  for (int binary = 0; binary < 2; ++binary) {
    Op4WriteOptions o;
    o.binary = binary;
    const Op4File g = ase::io::parse_op4(ase::io::write_op4_string(f.matrices, o));
    for (size_t i = 0; i < 3; ++i) CHECK(g.matrices[i].values == f.matrices[i].values);
  }
}

TEST_CASE("op4: split of tabulated blocks side by side and stacked", "[op4]") {
  const Eigen::Index nh = 3, nc = 1, nk = 4;
  Eigen::VectorXd k = Eigen::VectorXd::LinSpaced(nk, 0.0, 1.5);
  Eigen::MatrixXcd sbs(nh, nk * (nh + nc)), stk(nk * nh, nh + nc);
  for (Eigen::Index l = 0; l < nk; ++l) {
    const Eigen::MatrixXcd b = Eigen::MatrixXcd::Random(nh, nh + nc);
    sbs.middleCols(l * (nh + nc), nh + nc) = b;
    stk.middleRows(l * nh, nh) = b;
  }
  ase::io::AeroPartition p;
  p.nc = nc;
  p.nastran_sign = false;
  const ase::AeroTable a = ase::io::split_aero_table(Op4Matrix::from_complex("QHHL", sbs), k, 2.0, p);
  const ase::AeroTable b = ase::io::split_aero_table(Op4Matrix::from_complex("QHHS", stk), k, 2.0, p);
  REQUIRE(a.size() == nk);
  REQUIRE(b.size() == nk);
  CHECK(a.nh == nh);
  CHECK(a.nc == nc);
  for (Eigen::Index l = 0; l < nk; ++l) CHECK(a.Q[size_t(l)] == b.Q[size_t(l)]);
  // From a list of repeated matrices
  std::vector<Op4Matrix> blocks;
  for (Eigen::Index l = 0; l < nk; ++l) blocks.push_back(Op4Matrix::from_complex("QHH", a.Q[size_t(l)]));
  std::vector<const Op4Matrix*> ptrs;
  for (const Op4Matrix& m : blocks) ptrs.push_back(&m);
  const ase::AeroTable c = ase::io::aero_table_from_list(ptrs, k, 2.0, p);
  CHECK(c.Q[2] == a.Q[2]);
  p.nastran_sign = true;
  CHECK(ase::io::aero_table_from_list(ptrs, k, 2.0, p).Q[2] == -a.Q[2]);
  CHECK(ase::io::split_aero_table(Op4Matrix::from_complex("QHHL", sbs), k, 2.0, p).Q[1] == -a.Q[1]);
  p.nastran_sign = false;
  // Errors
  Eigen::VectorXd k3 = Eigen::VectorXd::LinSpaced(3, 0.0, 1.0);
  REQUIRE_THROWS_WITH(ase::io::split_aero_table(Op4Matrix::from_complex("QHHL", sbs), k3, 2.0, p),
                      ASE_CONTAINS("cannot be split into 3 blocks"));
  Eigen::VectorXd kbad = k;
  kbad(2) = kbad(1);
  REQUIRE_THROWS_WITH(ase::io::split_aero_table(Op4Matrix::from_complex("QHHL", sbs), kbad, 2.0, p),
                      ASE_CONTAINS("'k'"));
  REQUIRE_THROWS_WITH(ase::io::split_aero_table(Op4Matrix::from_complex("QHHL", sbs), k, -1.0, p),
                      ASE_CONTAINS("semichord"));
  REQUIRE_THROWS_WITH(ase::io::aero_table_from_list(ptrs, k3, 2.0, p), ASE_CONTAINS("one matrix per reduced frequency"));
}

TEST_CASE("op4: malformed input is rejected with a message, never a crash", "[op4][malformed]") {
  const std::vector<Op4Matrix> mats = {sample("A", 4, 5, 4, 7), sample("B", 2, 3, 3, 8)};
  for (int binary = 0; binary < 2; ++binary)
    for (Op4Storage st : {Op4Storage::dense, Op4Storage::sparse, Op4Storage::bigmat}) {
      Op4WriteOptions o;
      o.binary = binary;
      o.storage = st;
      const std::string bytes = ase::io::write_op4_string(mats, o);
      // every truncation either parses (cut after a complete matrix) or throws invalid_input
      for (size_t n = 0; n < bytes.size(); n += (binary ? 1 : 3)) {
        try {
          const Op4File f = ase::io::parse_op4(bytes.substr(0, n), "cut");
          CHECK(f.matrices.size() <= 2);
        } catch (const ase::invalid_input& e) {
          CHECK(std::string(e.what()).find("cut") != std::string::npos);
        }
      }
      // single-byte corruption
      std::mt19937 gen(11);
      for (int trial = 0; trial < 300; ++trial) {
        std::string c = bytes;
        c[gen() % c.size()] = char(gen() % 256);
        try {
          (void)ase::io::parse_op4(c, "corrupt");
        } catch (const ase::invalid_input&) {
        }
      }
    }
  Op4WriteOptions bin;
  bin.binary = true;
  std::string b = ase::io::write_op4_string({sample("A", 2, 3, 3, 1)}, bin);
  {
    std::string c = b;
    c[28] = 9;  // first column record marker no longer matches its trailer
    REQUIRE_THROWS_WITH(ase::io::parse_op4(c, "x"), ASE_CONTAINS("record"));
  }
  {
    std::string c = b;
    c[16] = 7;  // NTYPE = 7 (little-endian word after the 4-byte marker and 3 keys)
    REQUIRE_THROWS_WITH(ase::io::parse_op4(c, "x"), ASE_CONTAINS("NTYPE must be 1, 2, 3 or 4; found 7"));
  }
  REQUIRE_THROWS_WITH(ase::io::parse_op4(b.substr(0, b.size() - 3), "x"), ASE_CONTAINS("truncated"));
  {
    // found by fuzzing: NW = 2^62 with 64-bit keys, NW * 8 wraps to the record's size
    Op4WriteOptions b64 = bin;
    b64.key64 = true;
    std::string c = ase::io::write_op4_string({sample("A", 2, 3, 3, 1)}, b64);
    const size_t nw_at = 4 + 48 + 4 + 4 + 16;  // header record, then marker, ICOL, IROW of column 1
    for (int i = 0; i < 8; ++i) c[nw_at + size_t(i)] = i == 7 ? char(0x40) : char(0);
    REQUIRE_THROWS_WITH(ase::io::parse_op4(c, "x"), ASE_CONTAINS("disagrees with the record"));
  }
  REQUIRE_THROWS_WITH(ase::io::parse_op4("", "x"), ASE_CONTAINS("empty"));
  REQUIRE_THROWS_WITH(ase::io::parse_op4("      \n  \n", "x"), ASE_CONTAINS("holds no matrix"));  // found by fuzzing
  REQUIRE_THROWS_WITH(ase::io::parse_op4(std::string("\x01\x02\x03\x04\x05", 5), "x"),
                      ASE_CONTAINS("neither a binary"));
  const std::string nan_ascii =
      "       1       1       2       2N       1P,3E23.16\n"
      "       1       1       1\n"
      "                    NaN\n"
      "       2       1       1\n"
      " 1.0000000000000000E+00\n";
  REQUIRE_THROWS_WITH(ase::io::parse_op4(nan_ascii, "x"), ASE_CONTAINS("expected a number"));
  Op4Matrix nanm = sample("N", 2, 2, 2, 1);
  std::string nb = ase::io::write_op4_string({nanm}, bin);
  // overwrite the first value (after the header record: 4+24+4, column record: 4 + 12 keys)
  const double qnan = std::numeric_limits<double>::quiet_NaN();
  std::memcpy(&nb[32 + 4 + 12], &qnan, 8);
  REQUIRE_THROWS_WITH(ase::io::parse_op4(nb, "x"), ASE_CONTAINS("non-finite value at row"));
  const std::string too_big = "99999999999999999       2       2A       1P,3E23.16\n";
  REQUIRE_THROWS_AS(ase::io::parse_op4(too_big, "x"), ase::invalid_input);
  const std::string huge =
      "  100000  100000       2       2A       1P,3E23.16\n"
      "  100001       1       1\n"
      " 1.0000000000000000E+00\n";
  REQUIRE_THROWS_WITH(ase::io::parse_op4(huge, "x"), ASE_CONTAINS("exceeds the reader limit"));
  const std::string out_of_range =
      "       2       2       2       2A       1P,3E23.16\n"
      "       1       2       2\n"
      " 1.0000000000000000E+00 1.0000000000000000E+00\n"
      "       3       1       1\n"
      " 1.0000000000000000E+00\n";
  REQUIRE_THROWS_WITH(ase::io::parse_op4(out_of_range, "x"), ASE_CONTAINS("outside 1..2"));
  const std::string no_end =
      "       2       2       2       2A       1P,3E23.16\n"
      "       1       1       1\n"
      " 1.0000000000000000E+00\n";
  REQUIRE_THROWS_WITH(ase::io::parse_op4(no_end, "x"), ASE_CONTAINS("terminating column record"));
  REQUIRE_THROWS_WITH(ase::io::read_op4("/nonexistent/file.op4"), ASE_CONTAINS("cannot open"));
  // writer input checks
  Op4Matrix bad = sample("TOOLONGNAME", 2, 2, 2, 1);
  REQUIRE_THROWS_WITH(ase::io::write_op4_string({bad}), ASE_CONTAINS("1 to 8 characters"));
  bad.name = "OK";
  bad.values(0, 0) = qnan;
  REQUIRE_THROWS_WITH(ase::io::write_op4_string({bad}), ASE_CONTAINS("finite"));
}

namespace test_op4 {
const char* one = " 1.0000000000000000E+00";  // a 23-wide field of format 1P,3E23.16
std::string header(const char* ncol, const char* nrow, const char* type, const char* name) {
  char b[128];
  std::snprintf(b, sizeof b, "%8s%8s       2%8s%-8s1P,3E23.16\n", ncol, nrow, type, name);
  return b;
}
}  // namespace test_op4

TEST_CASE("op4: a few bytes that claim huge matrices are refused before memory is committed", "[op4][limits]") {
  using test_op4::header;
  // eight headers of 8192 x 8192 complex (1 GiB each, within max_entries) in ~600 bytes
  std::string bomb;
  for (int i = 0; i < 8; ++i) bomb += header("8192", "8192", "4", "QHH") + "    8193       1       1\n" + test_op4::one + "\n";
  REQUIRE(bomb.size() < 1000);
  REQUIRE_THROWS_WITH(ase::io::parse_op4(bomb, "bomb"),
                      ASE_CONTAINS("bomb: line 1: matrix 'QHH': size 8192 x 8192") &&
                          ASE_CONTAINS("is not backed by the file") && ASE_CONTAINS("max_unbacked_entries"));
  // the same in binary
  Op4WriteOptions bin;
  bin.binary = true;
  std::string b = ase::io::write_op4_string({Op4Matrix::from_complex("QHH", Eigen::MatrixXcd::Zero(2, 2))}, bin);
  const std::int32_t n = 8192;
  std::memcpy(&b[4], &n, 4);  // NCOL
  std::memcpy(&b[8], &n, 4);  // NROW (refused at the header, before any column is read)
  REQUIRE_THROWS_WITH(ase::io::parse_op4(b, "bomb"), ASE_CONTAINS("is not backed by the file"));
  // the budget is per file and cumulative
  ase::io::Op4ReadOptions opt;
  opt.max_unbacked_entries = 1000;
  const std::string end31 = "      31       1       1\n" + std::string(test_op4::one) + "\n";
  const std::string z30 = header("30", "30", "2", "Z") + end31;
  CHECK(ase::io::parse_op4(z30, "x", opt).matrices[0].values.isZero());
  REQUIRE_THROWS_WITH(ase::io::parse_op4(z30 + z30, "x", opt),
                      ASE_CONTAINS("line 4: matrix 'Z': size 30 x 30 (900 entries, with 900 already read)"));
  REQUIRE_THROWS_WITH(ase::io::parse_op4(header("40", "40", "2", "Z") + "      41       1       1\n" + test_op4::one + "\n",
                                         "x", opt),
                      ASE_CONTAINS("not backed"));
  // a dense column claiming more values than the file holds is refused before reserving them
  REQUIRE_THROWS_WITH(ase::io::parse_op4(header("1", "1", "2", "A") + "       1       1 5000000\n", "x"),
                      ASE_CONTAINS("file truncated inside matrix 'A' column 1 (5000000 values expected"));
}

TEST_CASE("op4: repeated column records and overlapping strings are errors", "[op4][malformed]") {
  using test_op4::header;
  const std::string o = test_op4::one;
  const std::string col1 = "       1       1       2\n" + o + o + "\n";
  const std::string end3 = "       3       1       1\n" + o + "\n";
  const std::string good = header("2", "2", "2", "A") + col1 + "       2       1       2\n" + o + o + "\n" + end3;
  CHECK(ase::io::parse_op4(good, "x").matrices[0].values.real() == Eigen::MatrixXd::Ones(2, 2));
  REQUIRE_THROWS_WITH(ase::io::parse_op4(header("2", "2", "2", "A") + col1 + col1 + end3, "x"),
                      ASE_CONTAINS("x: line 4: matrix 'A': column record ICOL = 1 repeats the previous one"));
  REQUIRE_THROWS_WITH(ase::io::parse_op4(header("2", "2", "2", "A") + "       2       1       2\n" + o + o + "\n" + col1 + end3, "x"),
                      ASE_CONTAINS("ICOL = 1 comes after column 2"));
  // sparse strings at the same rows
  const std::string overlap = header("1", "3", "2", "S") + "       1       0       6\n      196609\n" + o +
                              "\n      196609\n" + o + "\n       2       1       1\n" + o + "\n";
  REQUIRE_THROWS_WITH(ase::io::parse_op4(overlap, "x"), ASE_CONTAINS("a string starts at row 1, at or before row 1"));
  // binary: the first column record written twice
  Op4WriteOptions bin;
  bin.binary = true;
  std::string b = ase::io::write_op4_string({Op4Matrix::from_real("A", Eigen::MatrixXd::Ones(2, 2))}, bin);
  const size_t rec = 4 + 24 + 4, len = 4 + 12 + 16 + 4;  // header record; column record of 2 doubles
  b.insert(rec + len, b.substr(rec, len));
  REQUIRE_THROWS_WITH(ase::io::parse_op4(b, "x"), ASE_CONTAINS("column record ICOL = 1 repeats the previous one"));
}

TEST_CASE("op4: blank lines cost nothing and messages carry one location", "[op4]") {
  using test_op4::header;
  const std::string o = test_op4::one;
  const std::string m = header("1", "1", "2", "A") + "       1       1       1\n" + o + "\n       2       1       1\n" + o + "\n";
  const std::string padded = std::string(1000, '\n') + m + std::string(5000, '\n') + m + std::string(100000, '\n');
  const Op4File f = ase::io::parse_op4(padded, "x");
  REQUIRE(f.matrices.size() == 2);
  CHECK(f.matrices[1].values(0, 0) == std::complex<double>(1.0, 0.0));
  // one location prefix, the line of the bad field
  const std::string bad = header("1", "1", "2", "A") + "       1       1       1\n    not-a-number\n       2       1       1\n" + o + "\n";
  REQUIRE_THROWS_WITH(ase::io::parse_op4(bad, "x"),
                      ASE_CONTAINS("x: line 3: matrix 'A' column 1: expected a number in columns 1-23"));
  // the line numbers count the blank lines before
  REQUIRE_THROWS_WITH(ase::io::parse_op4("\n\n" + bad, "x"), ASE_CONTAINS("x: line 5: matrix 'A' column 1"));
}

TEST_CASE("op4: a size beyond the ASCII format's 8-digit fields is refused on writing, not shifted", "[op4][malformed]") {
  // found by fuzz_op4: a binary file may hold a 0 x 1275068416 matrix (no entries); its
  // ASCII header would need a 10-digit NROW in an I8 field and shift the fields after it
  Op4Matrix m;
  m.name = "A";
  m.type = 2;
  m.form = 2;
  m.values = Eigen::MatrixXcd::Zero(1275068416, 0);
  REQUIRE_THROWS_WITH(ase::io::write_op4_string({m}), ASE_CONTAINS("matrix 'A' is 1275068416 x 0") &&
                                                          ASE_CONTAINS("at most 99999999 rows and columns"));
  Op4WriteOptions bin;
  bin.binary = true;
  const ase::io::Op4File back = ase::io::parse_op4(ase::io::write_op4_string({m}, bin), "binary");
  REQUIRE(back.matrices.size() == 1);
  CHECK(back.matrices[0].values.rows() == 1275068416);
  CHECK(back.matrices[0].values.cols() == 0);
  m.values = Eigen::MatrixXcd::Zero(99999999, 0);  // the largest that fits
  const ase::io::Op4File ascii = ase::io::parse_op4(ase::io::write_op4_string({m}), "ascii");
  CHECK(ascii.matrices[0].values.rows() == 99999999);
}

TEST_CASE("op4: fixed-width fields are strict", "[op4][reliability]") {
  const std::string head = "       1       1       6       2KHH     1P,5E16.9\n       1       1       1\n";
  const std::string tail = "       2       1       1\n 1.000000000E+00\n";
  // the field as written: read
  CHECK(ase::io::parse_op4(head + " 1.336571171E+03\n" + tail).matrices[0].values(0, 0).real() == 1336.571171);
  // a 44-character number in a 16-column field was cut to 1.3366: refused, naming the line
  REQUIRE_THROWS_WITH(ase::io::parse_op4(head + " 1.3365711710000000000000000000000000000E+03\n" + tail, "k.op4"),
                      ASE_CONTAINS("k.op4") && ASE_CONTAINS("line 3: matrix 'KHH' column 1: unexpected characters "
                                                            "after column 16"));
  // an extra number on a line was ignored: refused
  REQUIRE_THROWS_WITH(ase::io::parse_op4(head + " 1.336571171E+03 2.000000000E+00\n" + tail),
                      ASE_CONTAINS("line 3: matrix 'KHH' column 1: unexpected characters after column 16"));
  // two values per line, the first one too wide: it runs into the second field
  const std::string two = "       1       2       2       2KHH     1P,5E16.9\n       1       1       2\n";
  REQUIRE_THROWS_WITH(ase::io::parse_op4(two + " 1.3365711710000000000E+03 2.0E+00\n" + tail),
                      ASE_CONTAINS("line 3: matrix 'KHH' column 1: the number in columns 1-16 runs into column 17"));
  // full-width negative values touch: allowed (a sign starts the next field)
  const Op4File f = ase::io::parse_op4(two + "-1.336571171E+03-2.000000000E+00\n" + tail);
  CHECK(f.matrices[0].values(1, 0).real() == -2.0);
  // trailing blanks (and a carriage return) are fine
  CHECK(ase::io::parse_op4(head + " 1.336571171E+03    \r\n" + tail).matrices.size() == 1);
}
