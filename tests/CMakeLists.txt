# C++ tests: one GoogleTest binary (plenillum_tests) with a file per concern, run by CTest.
file(GLOB TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/*_test.cpp)
add_executable(plenillum_tests ${TEST_SOURCES})
target_link_libraries(plenillum_tests PRIVATE plenillum_core GTest::gtest GTest::gtest_main
                      OpenImageIO::OpenImageIO)
target_compile_definitions(plenillum_tests PRIVATE
  PLENILLUM_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  PLENILLUM_BINARY_DIR="${CMAKE_BINARY_DIR}")
include(GoogleTest)
gtest_discover_tests(plenillum_tests DISCOVERY_TIMEOUT 60)

if(PLENILLUM_FUZZ)
  add_subdirectory(fuzz)
endif()
