# The core library (one folder per concern, see DESIGN.md §3) and the plenillum CLI.
file(GLOB_RECURSE CORE_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER CORE_SOURCES EXCLUDE REGEX "/cli/|/bench/|/image/oiio/")

add_library(plenillum_core STATIC ${CORE_SOURCES})
target_include_directories(plenillum_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>)
target_compile_options(plenillum_core PRIVATE -Wall -Wextra -Wno-unused-parameter)
# Their batch loops (positional lights; a panorama view's warp) take square roots and select on
# float comparisons: g++ vectorises those only without errno and trapping maths (the files read
# neither).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/relight/positional_batch.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/views/panorama_view.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
target_compile_definitions(plenillum_core PUBLIC PLENILLUM_VERSION="${PROJECT_VERSION}")
# Only the two files that look for the source tree learn where it is: every other object is the
# same in every checkout (ccache hits in a fresh clone), and the installed package exports no
# build path.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/util/data_dir.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/cli/bench_command.cpp PROPERTIES
  COMPILE_DEFINITIONS "PLENILLUM_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\"")
target_link_libraries(plenillum_core PUBLIC
  Eigen3::Eigen nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX
  PRIVATE OpenEXR::OpenEXR PNG::PNG zstd::libzstd_shared ZLIB::ZLIB ${CMAKE_DL_LIBS})

# Every image format but EXR goes through OpenImageIO in this module, which the core dlopens on
# first use (image/oiio_loader.h): Debian's OpenImageIO links a few hundred libraries, and a
# process that only reads captures and writes EXR should not pay for loading them.
add_library(plenillum_oiio MODULE ${CMAKE_CURRENT_SOURCE_DIR}/image/oiio/oiio_module.cpp)
target_include_directories(plenillum_oiio PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(plenillum_oiio PRIVATE -Wall -Wextra -fvisibility=hidden)
target_link_libraries(plenillum_oiio PRIVATE OpenImageIO::OpenImageIO)
set_target_properties(plenillum_oiio PROPERTIES PREFIX "lib"
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
# Only the loader learns where the build put the module (other objects stay the same in every
# checkout, for ccache).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/image/oiio_loader.cpp PROPERTIES
  COMPILE_DEFINITIONS "PLENILLUM_OIIO_MODULE_BUILD_PATH=\"$<TARGET_FILE:plenillum_oiio>\"")
add_dependencies(plenillum_core plenillum_oiio)

# The benchmark (`plenillum bench`) and the reference implementations it and the tests measure
# the core against: above the core, never inside it.
file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
add_library(plenillum_bench STATIC ${BENCH_SOURCES})
target_compile_options(plenillum_bench PRIVATE -Wall -Wextra -Wno-unused-parameter)
target_link_libraries(plenillum_bench PUBLIC plenillum_core)

file(GLOB CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(plenillum ${CLI_SOURCES})
target_compile_options(plenillum PRIVATE -Wall -Wextra -Wno-unused-parameter)
target_link_libraries(plenillum PRIVATE plenillum_bench plenillum_core CLI11::CLI11)
