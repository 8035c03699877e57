# plenillum: relightable rendered scenes (the plenoptic illumination function, Wong et al. 2002).
cmake_minimum_required(VERSION 3.25)
project(plenillum VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# Rebuilds (CI, several checkouts) reuse compiled objects when ccache is there: paths are hashed
# relative to this checkout (base_dir), so a clone elsewhere hits the same objects.
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER
    ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${PROJECT_SOURCE_DIR} ${CCACHE_PROGRAM})
endif()

option(PLENILLUM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(PLENILLUM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()
# libFuzzer targets in tests/fuzz (clang): every object gets coverage instrumentation and
# ASan+UBSan; only the fuzz targets link the fuzzer's main.
option(PLENILLUM_FUZZ "Build the libFuzzer targets of tests/fuzz (needs clang)" OFF)
if(PLENILLUM_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(OpenImageIO CONFIG REQUIRED)
include(cmake/FilterOpenImageIOIncludes.cmake)
find_package(OpenEXR 3 CONFIG REQUIRED)
find_package(PNG REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(zstd REQUIRED)
find_package(ZLIB REQUIRED)
find_package(OpenMP REQUIRED)
find_package(Python 3.11 COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 CONFIG REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark)

add_subdirectory(cpp)
add_subdirectory(python_bindings)
add_subdirectory(bench)
include(cmake/plenillum_install.cmake)

enable_testing()
add_subdirectory(tests)
