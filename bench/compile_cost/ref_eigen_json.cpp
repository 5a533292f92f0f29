// Reference translation unit of the JSON headers' compile cost (compile_cost.sh): the two
// libraries they are built on, included, nothing called.
#include <Eigen/Dense>
#include <nlohmann/json.hpp>
int main() { return 0; }
