"""Builds the extension ase._core for `pip install --no-build-isolation ./python` (or
`cd python && pip install --no-build-isolation .`): one translation unit, header-only
(the repository's include/ directory, Eigen 3.4 and nlohmann/json from the system).
CMake builds the same module linked to the compiled library (ase::ase) (-DASE_BUILD_PYTHON, docs/python.md).

Environment: ASE_EIGEN_INCLUDE, ASE_JSON_INCLUDE (other header locations), ASE_CXXFLAGS
(default -O2)."""

import os
import re

from pybind11.setup_helpers import Pybind11Extension, build_ext
from setuptools import setup

here = os.path.dirname(os.path.abspath(__file__))
root = os.path.dirname(here)
include = os.path.join(root, "include")
if not os.path.isfile(os.path.join(include, "ase", "ase.hpp")):
    raise SystemExit(f"ase: the library headers are not at {include}: build from the repository's python/ directory")


def first_dir(env, candidates, probe):
    paths = [os.environ[env]] if os.environ.get(env) else candidates
    for p in paths:
        if os.path.isfile(os.path.join(p, probe)):
            return p
    raise SystemExit(f"ase: {probe} not found in {paths}; set {env} (Debian: libeigen3-dev, nlohmann-json3-dev)")


eigen = first_dir("ASE_EIGEN_INCLUDE", ["/usr/include/eigen3", "/usr/local/include/eigen3"], "Eigen/Dense")
json_dir = first_dir("ASE_JSON_INCLUDE", ["/usr/include", "/usr/local/include"], "nlohmann/json.hpp")
with open(os.path.join(include, "ase", "core", "config.hpp")) as f:
    version = re.search(r'#define ASE_VERSION_STRING "([^"]+)"', f.read()).group(1)

ext = Pybind11Extension(
    "ase._core",
    [os.path.join("src", "module.cpp")],
    # the compiler's own /usr/include must not be added again (it breaks #include_next)
    include_dirs=[d for d in (include, eigen, json_dir) if d not in ("/usr/include", "/usr/local/include")],
    cxx_std=17,
    extra_compile_args=os.environ.get("ASE_CXXFLAGS", "-O2").split(),
)

setup(version=version, ext_modules=[ext], cmdclass={"build_ext": build_ext})
