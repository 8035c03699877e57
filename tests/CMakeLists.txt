# C++ tests: GoogleTest binaries with a file per concern, run by CTest (a process per test).
# The few tests that check our image I/O against OpenImageIO, an independent implementation,
# are a binary of their own: linking OpenImageIO loads a few hundred shared libraries (~0.45 s,
# ~0.9 s under ASan) before main, which every other test process should not pay.
file(GLOB TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/*_test.cpp)
set(OIIO_TEST_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/cpp/capture_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/cpp/image_io_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/cpp/stream_encode_test.cpp)
list(REMOVE_ITEM TEST_SOURCES ${OIIO_TEST_SOURCES})
add_executable(plenillum_tests ${TEST_SOURCES})
target_link_libraries(plenillum_tests PRIVATE plenillum_bench plenillum_core GTest::gtest
                      GTest::gtest_main)
add_executable(plenillum_oiio_tests ${OIIO_TEST_SOURCES})
target_link_libraries(plenillum_oiio_tests PRIVATE plenillum_core GTest::gtest GTest::gtest_main
                      OpenImageIO::OpenImageIO)
# Paths of this checkout only where a test reads them (other objects stay ccache hits in a clone).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/cpp/camera_model_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/cpp/povray_driver_test.cpp PROPERTIES COMPILE_DEFINITIONS
  "PLENILLUM_TEST_DATA=\"${CMAKE_CURRENT_SOURCE_DIR}/data\";PLENILLUM_BINARY_DIR=\"${CMAKE_BINARY_DIR}\";PLENILLUM_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\"")
include(GoogleTest)
gtest_discover_tests(plenillum_tests DISCOVERY_TIMEOUT 60)
gtest_discover_tests(plenillum_oiio_tests DISCOVERY_TIMEOUT 60)

if(PLENILLUM_FUZZ)
  add_subdirectory(fuzz)
endif()

# The LD_PRELOAD shim that lets valgrind run plenillum on hosts without RDTSCP
# (tests/valgrind/hwy_timer_shim.cpp; used by tests/python/test_valgrind.py).
add_library(plenillum_valgrind_shim SHARED valgrind/hwy_timer_shim.cpp)
set_target_properties(plenillum_valgrind_shim PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
