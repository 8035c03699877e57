# libFuzzer targets (clang only, configured with -DPLENILLUM_FUZZ=ON; see tests/fuzz/README.md).
# They link a small library of the sources the .pif reader, the tile relight and the manifest
# parser need, so the fuzz build compiles neither OpenImageIO users nor the samplers.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "PLENILLUM_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
endif()

set(CORE ${PROJECT_SOURCE_DIR}/cpp)
file(GLOB FUZZ_CORE_SOURCES CONFIGURE_DEPENDS
  ${CORE}/container/*.cpp ${CORE}/codec/*.cpp ${CORE}/util/*.cpp ${CORE}/sh/*.cpp
  ${CORE}/sphere/*.cpp ${CORE}/capture/manifest.cpp ${CORE}/light/lights.cpp
  ${CORE}/relight/relight.cpp ${CORE}/relight/relight_kernel.cpp ${CORE}/relight/tile_relight.cpp)
add_library(plenillum_fuzz_core STATIC ${FUZZ_CORE_SOURCES})
target_include_directories(plenillum_fuzz_core PUBLIC ${CORE})
target_compile_definitions(plenillum_fuzz_core PUBLIC PLENILLUM_VERSION="${PROJECT_VERSION}")
set_source_files_properties(${CORE}/util/data_dir.cpp PROPERTIES
  COMPILE_DEFINITIONS "PLENILLUM_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\"")
target_link_libraries(plenillum_fuzz_core PUBLIC
  Eigen3::Eigen nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX
  PRIVATE zstd::libzstd_shared ZLIB::ZLIB)

foreach(target pif_reader manifest)
  add_executable(fuzz_${target} ${target}_fuzz.cpp)
  target_link_libraries(fuzz_${target} PRIVATE plenillum_fuzz_core)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
add_custom_target(plenillum_fuzzers DEPENDS fuzz_pif_reader fuzz_manifest)
