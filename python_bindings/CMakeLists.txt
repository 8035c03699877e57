# The pybind11 module plenillum._core and the pure-Python package around it, laid out in
# build/python/plenillum/ so that PYTHONPATH=build/python finds it.
file(GLOB BINDING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(NOT BINDING_SOURCES)
  return()
endif()
# No link-time optimisation (pybind11's default in Release): the kernels live in the core
# library, compiled without LTO, so it buys nothing here and its serial LTRANS link costs a
# minute of every build.
set(CMAKE_INTERPROCEDURAL_OPTIMIZATION OFF)
pybind11_add_module(_core ${BINDING_SOURCES})
target_link_libraries(_core PRIVATE plenillum_core)
set(PY_PACKAGE_DIR ${CMAKE_BINARY_DIR}/python/plenillum)
set_target_properties(_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PY_PACKAGE_DIR})

file(GLOB PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/plenillum/*.py)
foreach(src ${PY_SOURCES})
  get_filename_component(name ${src} NAME)
  configure_file(${src} ${PY_PACKAGE_DIR}/${name} COPYONLY)
endforeach()
