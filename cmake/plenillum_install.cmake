# `cmake --install build --prefix P`: the CLI in P/bin, the core library and a small public set
# of its headers (P/lib, P/include/plenillum) with a CMake package (find_package(plenillum)),
# the data folders in P/share/plenillum (found there by util/data_dir.h, relative to the
# installed code), the Python package in P/${PLENILLUM_PYTHON_INSTALL_DIR}, and the docs.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(PLENILLUM_PYTHON_INSTALL_DIR
    "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/site-packages"
    CACHE STRING "Where under the prefix the plenillum Python package goes")
# The data folders binaries look up by name (find_data_dir); a new one is one more entry.
set(PLENILLUM_DATA_DIRS povray_templates web)

install(TARGETS plenillum RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The OpenImageIO module every non-EXR image goes through, loaded on demand from beside the
# installed code (image/oiio_loader.h looks in <prefix>/lib/plenillum).
install(TARGETS plenillum_oiio LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/plenillum)

# The headers a program needs to load a capture, encode it, read a .pif and relight it (with
# everything they include); the rest of cpp/ is internal.
set(PLENILLUM_PUBLIC_HEADERS
  capture/capture_stack.h capture/load_capture.h capture/manifest.h
  codec/coefficient_maps.h codec/color_transform.h codec/dct_codec.h codec/tile_codec.h
  codec/vq_codebook.h container/pif.h encode/encoder.h image/image.h image/image_io.h
  camera/camera.h light/environment_image.h light/lights.h relight/positional.h
  relight/compressed_relightable.h relight/relight.h relight/relight_kernel.h
  relight/scene_relight.h container/constant_pixels.h
  sh/basis.h sh/projection.h sphere/direction.h sphere/grid.h sphere/mat3.h sphere/vec3.h
  sphere/world_frame.h util/error.h util/progress.h)
foreach(header ${PLENILLUM_PUBLIC_HEADERS})
  get_filename_component(sub ${header} DIRECTORY)
  install(FILES cpp/${header} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/plenillum/${sub})
endforeach()
install(TARGETS plenillum_core EXPORT plenillumTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/plenillum)
install(EXPORT plenillumTargets NAMESPACE plenillum::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/plenillum)
configure_package_config_file(cmake/plenillumConfig.cmake.in
  ${CMAKE_BINARY_DIR}/plenillumConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/plenillum)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/plenillumConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/plenillumConfig.cmake
              ${CMAKE_BINARY_DIR}/plenillumConfigVersion.cmake
              cmake/FilterOpenImageIOIncludes.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/plenillum)

foreach(data ${PLENILLUM_DATA_DIRS})
  install(DIRECTORY ${data}/ DESTINATION ${CMAKE_INSTALL_DATADIR}/plenillum/${data})
endforeach()

if(TARGET _core)
  install(TARGETS _core LIBRARY DESTINATION ${PLENILLUM_PYTHON_INSTALL_DIR}/plenillum)
  install(DIRECTORY python_bindings/plenillum/ DESTINATION ${PLENILLUM_PYTHON_INSTALL_DIR}/plenillum
          FILES_MATCHING PATTERN "*.py" PATTERN "__pycache__" EXCLUDE)
endif()

install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
