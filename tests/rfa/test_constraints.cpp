// Tests of ase/rfa/constraints.hpp: policy default sets, overrides, resolution.
#include <ase/rfa/constraints.hpp>

#include "support/catch.hpp"

namespace rfa = ase::rfa;

namespace {
ase::AeroTable small_table(bool with_zero = true) {
  ase::AeroTable t;
  t.nh = 2; t.nc = 1; t.ng = 1; t.nl = 1;
  t.k = with_zero ? Eigen::Vector4d(0.0, 0.1, 0.4, 1.0) : Eigen::Vector4d(0.05, 0.1, 0.4, 1.0);
  t.Q.assign(4, Eigen::MatrixXcd::Ones(3, 4));
  return t;
}
}  // namespace

TEST_CASE("constraints: policy lists build the default set", "[constraints]") {
  rfa::ConstraintOptions o;
  o.kf = 0.4;
  const rfa::TermConstraint c =
      rfa::Constraints<rfa::SteadyMatch, rfa::ImagMatchAt, rfa::RealMatchAt>::default_set(o);
  CHECK(c.steady);
  CHECK(c.imag == rfa::ImagRule::match);
  CHECK(c.real == rfa::RealRule::match);
  CHECK(c.kf == 0.4);
  const rfa::TermConstraint z = rfa::Constraints<rfa::ImagZero, rfa::RealZero>::default_set(o);
  CHECK(!z.steady);
  CHECK(z.imag == rfa::ImagRule::zero);
  CHECK(z.real == rfa::RealRule::zero);
  const rfa::TermConstraint u = rfa::Constraints<>::default_set(o);
  CHECK(!u.steady);
  CHECK(u.imag == rfa::ImagRule::free);
}

TEST_CASE("constraints: resolution with column and term overrides", "[constraints]") {
  const ase::AeroTable t = small_table();
  rfa::ConstraintOptions o;
  o.columns[2] = rfa::TermConstraint{false, rfa::ImagRule::zero, 0.0, rfa::RealRule::free, 0.0};
  o.terms[{2, 2}] = rfa::TermConstraint{true, rfa::ImagRule::match, 0.4, rfa::RealRule::match, 1.0};
  rfa::TermConstraint def;
  def.steady = true;
  def.imag = rfa::ImagRule::match;  // kg = 0 -> smallest nonzero k
  const rfa::ConstraintGrid g = rfa::resolve_constraints("test", t, def, o);
  CHECK(g(0, 0).steady);
  CHECK(g(0, 0).lg == 1);
  CHECK(g(0, 0).kg == 0.1);
  CHECK(g(1, 2).imag == rfa::ImagRule::zero);  // column override
  CHECK(!g(1, 2).steady);
  CHECK(g(2, 2).lg == 2);  // term override (a load row)
  CHECK(g(2, 2).lf == 3);
  CHECK(g(0, 3).real == rfa::RealRule::zero);  // gust column: A_G2 = 0
  CHECK(g(2, 3).real == rfa::RealRule::zero);
  CHECK(g.free_locals(0, 0) == 1);  // A2 only
  o.gust_A2_zero = false;
  CHECK(rfa::resolve_constraints("test", t, def, o)(0, 3).real == rfa::RealRule::free);
}

TEST_CASE("constraints: bad input", "[constraints][input]") {
  rfa::ConstraintOptions o;
  rfa::TermConstraint def;
  def.steady = true;
  REQUIRE_THROWS_WITH(rfa::resolve_constraints("f", small_table(false), def, o),
                      ASE_CONTAINS("f: argument 'table.k' must contain k = 0 (or a lowest k <= steady_k_max = 0.01) because the steady constraint (3.17) is applied to term (0, 0); found k[0] = 0.05"));
  def = rfa::TermConstraint{};
  def.real = rfa::RealRule::match;
  def.kf = 0.5;
  REQUIRE_THROWS_WITH(rfa::resolve_constraints("f", small_table(), def, o),
                      ASE_CONTAINS("argument 'kf' must be a nonzero tabulated reduced frequency (Eq. 3.20) for term (0, 0); found 0.5"));
  def = rfa::TermConstraint{};
  o.terms[{3, 0}] = def;
  REQUIRE_THROWS_WITH(rfa::resolve_constraints("f", small_table(), def, o),
                      ASE_CONTAINS("argument 'constraints.terms (row index)' must be in [0, 3); found 3"));
}
