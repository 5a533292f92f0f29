# Optional ase::io target: model files (JSON) and NASTRAN OUTPUT4 input.
# The core (ase::ase) stays Eigen-only; ase::io adds nlohmann/json to the headers. Link it
# beside ase::ase (the compiled library) or ase::header_only.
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
add_library(ase_io INTERFACE)
add_library(ase::io ALIAS ase_io)
set_target_properties(ase_io PROPERTIES EXPORT_NAME io)
target_link_libraries(ase_io INTERFACE ase_header_only nlohmann_json::nlohmann_json)
