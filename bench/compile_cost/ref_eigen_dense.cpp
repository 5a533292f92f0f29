// Reference TU of the compile-cost benchmark: parsing Eigen/Dense, nothing called.
#include <Eigen/Dense>
int main() { return 0; }
