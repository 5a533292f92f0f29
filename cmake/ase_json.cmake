# Optional ase::io target: model files (JSON), the results JSON, NASTRAN OUTPUT4 input and
# output, SVG plots. The core (ase::ase) stays Eigen-only; ase::io adds nlohmann/json.
#
# ase::io follows ase::ase: where the compiled library is built (ASE_BUILD_COMPILED), ase::io
# is ase::io_compiled, a static library of the definitions of the JSON headers (io/model.hpp,
# io/results_json.hpp: src/io_model.cpp, src/io_results_json.cpp, one translation unit with
# ASE_COMPILED_UNITY) that links ase::compiled, which holds those of the other io headers (they
# need no nlohmann/json); a translation unit that includes an io header then compiles its
# declarations only. Otherwise ase::io is ase::io_header_only, the headers with their -inl.hpp
# definitions. The JSON code has a library of its own rather than a part of ase_compiled so
# that ase::ase, and the package of a user who reads no JSON, need no nlohmann/json
# (docs/architecture.md, "Targets").
if(NOT TARGET nlohmann_json::nlohmann_json)
  find_package(nlohmann_json 3.10 QUIET)
  if(NOT nlohmann_json_FOUND)
    message(STATUS "ase: nlohmann_json not found, fetching 3.11.2")
    FetchContent_Declare(nlohmann_json
      URL https://github.com/nlohmann/json/releases/download/v3.11.2/json.tar.xz
      URL_HASH SHA256=8c4b26bf4b422252e13f332bc5e388ec0ab5c3443d24399acb675e68278d341f)
    set(JSON_BuildTests OFF CACHE INTERNAL "")
    FetchContent_MakeAvailable(nlohmann_json)
  endif()
endif()
add_library(ase_io_header_only INTERFACE)
add_library(ase::io_header_only ALIAS ase_io_header_only)
set_target_properties(ase_io_header_only PROPERTIES EXPORT_NAME io_header_only)
target_link_libraries(ase_io_header_only INTERFACE ase_header_only nlohmann_json::nlohmann_json)
add_library(ase_io INTERFACE)
add_library(ase::io ALIAS ase_io)
set_target_properties(ase_io PROPERTIES EXPORT_NAME io)
if(ASE_BUILD_COMPILED)
  ase_add_compiled_library(ase_io_compiled ${CMAKE_CURRENT_BINARY_DIR}/ase_io_compiled_unity.cpp
                           ${ase_io_compiled_sources})
  add_library(ase::io_compiled ALIAS ase_io_compiled)
  set_target_properties(ase_io_compiled PROPERTIES EXPORT_NAME io_compiled)
  target_link_libraries(ase_io_compiled PUBLIC ase_compiled nlohmann_json::nlohmann_json)
  target_link_libraries(ase_io INTERFACE ase_io_compiled)
else()
  target_link_libraries(ase_io INTERFACE ase_io_header_only)
endif()
# The package exports ase::io only when nlohmann_json is itself a package (found, not
# fetched): its users then find it as a dependency of ase (cmake/aseConfig.cmake.in).
set(ase_install_io OFF)
get_target_property(ase_json_imported nlohmann_json::nlohmann_json IMPORTED)
if(ase_json_imported)
  set(ase_install_io ON)
elseif(ASE_INSTALL)
  message(STATUS "ase: nlohmann_json was fetched, not found: ase::io is not installed with the package")
endif()
