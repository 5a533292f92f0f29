// Tests of ase/core/dependent.hpp: dependent<D, T> is T itself, for any D, so a body whose
// locals are declared through it instantiates exactly the code it did before.
#include <ase/core/dependent.hpp>

#include <Eigen/Core>
#include <complex>
#include <type_traits>

#include "support/catch.hpp"

namespace test_dependent {
// the convention of the library: a `Defer` parameter and function-local aliases
template <class Defer = void>
Eigen::MatrixXcd gram(const Eigen::MatrixXd& A) {
  using MatrixXcd = ase::detail::dependent<Defer, Eigen::MatrixXcd>;
  using Matrix22c = ase::detail::dependent<Defer, Eigen::Matrix<std::complex<double>, 2, 2>>;
  const MatrixXcd Ac = A.cast<std::complex<double>>();
  MatrixXcd G = Ac.adjoint() * Ac;
  const Matrix22c corner = G.template topLeftCorner<2, 2>();
  G.template topLeftCorner<2, 2>() = 2.0 * corner;
  return G;
}
}  // namespace test_dependent

TEST_CASE("dependent: the type itself, whatever the parameter", "[core]") {
  static_assert(std::is_same_v<ase::detail::dependent<void, Eigen::MatrixXd>, Eigen::MatrixXd>);
  static_assert(std::is_same_v<ase::detail::dependent<int, Eigen::VectorXcd>, Eigen::VectorXcd>);
  static_assert(std::is_same_v<ase::detail::dependent<void, const double&>, const double&>);
  // a function written with it gives what the same body on the plain types gives
  Eigen::MatrixXd A(3, 2);
  A << 1, 2, 3, 4, 5, 6;
  const Eigen::MatrixXcd G = test_dependent::gram(A);
  Eigen::MatrixXd ref = A.transpose() * A;
  ref.topLeftCorner<2, 2>() *= 2.0;
  CHECK(G.imag().norm() == 0.0);
  CHECK((G.real() - ref).norm() == 0.0);
  static_assert(std::is_same_v<decltype(test_dependent::gram<>(A)), Eigen::MatrixXcd>);
}
