# The Python module `vo`: the extension vo/_vo (src/*.cpp, pybind11) plus the
# pure-Python files of vo/, assembled in ${VO_PYTHON_DIR}/vo so that
# PYTHONPATH=${VO_PYTHON_DIR} (or a .pth file naming it, scripts/setup.sh)
# makes `import vo` work. Installed to ${VO_PYTHON_INSTALL_DIR}/vo.
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(FATAL_ERROR "VO_BUILD_PYTHON needs Python 3 with its development files (Debian: "
                      "python3-dev) and pybind11 (pybind11-dev); or set -DVO_BUILD_PYTHON=OFF")
endif()
set(VO_PYTHON_DIR ${PROJECT_BINARY_DIR}/python CACHE INTERNAL "build folder holding the vo package")
set(VO_PYTHON_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages CACHE STRING
    "where `cmake --install` puts the vo package (relative to the prefix)")

file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# NO_EXTRAS: no link-time optimisation (slow to build, nothing to gain: the
# work happens in libvo).
pybind11_add_module(vo_python MODULE NO_EXTRAS ${_srcs})
file(RELATIVE_PATH _pkg_to_lib ${CMAKE_INSTALL_PREFIX}/${VO_PYTHON_INSTALL_DIR}/vo
     ${CMAKE_INSTALL_FULL_LIBDIR})
set_target_properties(vo_python PROPERTIES OUTPUT_NAME _vo
                                           LIBRARY_OUTPUT_DIRECTORY ${VO_PYTHON_DIR}/vo
                                           INSTALL_RPATH "$ORIGIN/${_pkg_to_lib}")
target_link_libraries(vo_python PRIVATE vo::vo)
vo_target_flags(vo_python)

# The pure-Python files, copied next to the extension on every build.
file(GLOB _py CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/vo/*.py)
set(_copied "")
foreach(f ${_py})
  get_filename_component(name ${f} NAME)
  add_custom_command(OUTPUT ${VO_PYTHON_DIR}/vo/${name}
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${f} ${VO_PYTHON_DIR}/vo/${name}
                     DEPENDS ${f})
  list(APPEND _copied ${VO_PYTHON_DIR}/vo/${name})
endforeach()
add_custom_target(vo_python_files ALL DEPENDS ${_copied})
add_dependencies(vo_python vo_python_files)

install(TARGETS vo_python LIBRARY DESTINATION ${VO_PYTHON_INSTALL_DIR}/vo)
install(FILES ${_py} DESTINATION ${VO_PYTHON_INSTALL_DIR}/vo)
