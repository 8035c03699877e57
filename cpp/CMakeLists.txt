# The core library (one folder per concern, see DESIGN.md §3) and the plenillum CLI.
file(GLOB_RECURSE CORE_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER CORE_SOURCES EXCLUDE REGEX "/cli/")

add_library(plenillum_core STATIC ${CORE_SOURCES})
target_include_directories(plenillum_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>)
target_compile_options(plenillum_core PRIVATE -Wall -Wextra -Wno-unused-parameter)
# Its batch loops take square roots and select on float comparisons: g++ vectorises those only
# without errno and trapping maths (the file reads neither).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/relight/positional_batch.cpp
  PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
target_compile_definitions(plenillum_core PUBLIC
  PLENILLUM_VERSION="${PROJECT_VERSION}"
  PLENILLUM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(plenillum_core PUBLIC
  Eigen3::Eigen nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX
  PRIVATE OpenImageIO::OpenImageIO zstd::libzstd_shared ZLIB::ZLIB)

file(GLOB CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(plenillum ${CLI_SOURCES})
target_compile_options(plenillum PRIVATE -Wall -Wextra -Wno-unused-parameter)
target_link_libraries(plenillum PRIVATE plenillum_core CLI11::CLI11)
