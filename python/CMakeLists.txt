# SPDX-License-Identifier: Apache-2.0
# The Python package: the pybind11 module epclutch._core and the pure-Python parts, assembled
# under <build dir>/python/epclutch so that PYTHONPATH=<build dir>/python imports it.
find_package(Python 3.11 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 CONFIG REQUIRED)

pybind11_add_module(epclutch_python MODULE NO_EXTRAS src/module.cpp src/tune.cpp)
set_target_properties(epclutch_python PROPERTIES OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python/epclutch)
target_link_libraries(epclutch_python PRIVATE epclutch::epclutch epclutch_warnings fmt::fmt)

file(GLOB EPCLUTCH_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/epclutch/*.py)
set(EPCLUTCH_PY_OUTPUTS)
foreach(src IN LISTS EPCLUTCH_PY_SOURCES)
  get_filename_component(name ${src} NAME)
  set(dst ${PROJECT_BINARY_DIR}/python/epclutch/${name})
  add_custom_command(OUTPUT ${dst} COMMAND ${CMAKE_COMMAND} -E copy_if_different ${src} ${dst} DEPENDS ${src}
    COMMENT "python/epclutch/${name}")
  list(APPEND EPCLUTCH_PY_OUTPUTS ${dst})
endforeach()
add_custom_target(epclutch_python_files ALL DEPENDS ${EPCLUTCH_PY_OUTPUTS})
add_dependencies(epclutch_python epclutch_python_files)

if(EPCLUTCH_BUILD_TESTS)
  # pytest (Debian's python3-pytest), one CTest test per file
  file(GLOB EPCLUTCH_PY_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  foreach(t IN LISTS EPCLUTCH_PY_TESTS)
    get_filename_component(name ${t} NAME_WE)
    add_test(NAME python.${name} COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${t})
    set_tests_properties(python.${name} PROPERTIES LABELS python ENVIRONMENT
      "PYTHONPATH=${PROJECT_BINARY_DIR}/python;EPCLUTCH_CLI=$<TARGET_FILE:epclutch_cli>;EPCLUTCH_SOURCE_DIR=${PROJECT_SOURCE_DIR};MPLBACKEND=Agg")
  endforeach()
endif()
