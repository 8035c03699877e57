# C++ tests: one GoogleTest binary (plenillum_tests) with a file per concern, run by CTest.
file(GLOB TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/*_test.cpp)
add_executable(plenillum_tests ${TEST_SOURCES})
target_link_libraries(plenillum_tests PRIVATE plenillum_bench plenillum_core GTest::gtest GTest::gtest_main
                      OpenImageIO::OpenImageIO)
# Paths of this checkout only where a test reads them (other objects stay ccache hits in a clone).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/cpp/camera_model_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/cpp/povray_driver_test.cpp PROPERTIES COMPILE_DEFINITIONS
  "PLENILLUM_TEST_DATA=\"${CMAKE_CURRENT_SOURCE_DIR}/data\";PLENILLUM_BINARY_DIR=\"${CMAKE_BINARY_DIR}\";PLENILLUM_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\"")
include(GoogleTest)
gtest_discover_tests(plenillum_tests DISCOVERY_TIMEOUT 60)

if(PLENILLUM_FUZZ)
  add_subdirectory(fuzz)
endif()

# The LD_PRELOAD shim that lets valgrind run plenillum on hosts without RDTSCP
# (tests/valgrind/hwy_timer_shim.cpp; used by tests/python/test_valgrind.py).
add_library(plenillum_valgrind_shim SHARED valgrind/hwy_timer_shim.cpp)
set_target_properties(plenillum_valgrind_shim PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
