# Micro-benchmarks (Google Benchmark), built only when the library is found. The run-time-against-
# error study itself is `plenillum bench` (cpp/bench/, cpp/cli/bench_command.cpp).
if(benchmark_FOUND)
  file(GLOB MICRO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/micro/*.cpp)
  add_executable(plenillum_micro ${MICRO_SOURCES})
  target_link_libraries(plenillum_micro PRIVATE plenillum_core benchmark::benchmark)
endif()
