# avdet._avdet, the extension module of the Python package, built into
# <build>/python/avdet/ beside copies of the package's Python files, so that
# PYTHONPATH=<build>/python imports the package as pip installs it.
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)

set(AVDET_PYTHON_PACKAGE_DIR ${CMAKE_BINARY_DIR}/python/avdet)
# NO_EXTRAS: without pybind11's link-time optimization, whose GCC objects lld
# (the project's linker where installed) cannot read; the module's one file
# only binds the library, which is compiled without it.
pybind11_add_module(_avdet NO_EXTRAS src/avdet_module.cc)
target_link_libraries(_avdet PRIVATE avdet::avdet avdet::media)
set_target_properties(_avdet PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${AVDET_PYTHON_PACKAGE_DIR})

set(AVDET_PYTHON_FILES avdet/__init__.py avdet/__init__.pyi avdet/py.typed avdet/_evaluator.py avdet/_heatmap.py
                       avdet/_heuristic.py avdet/_inputs.py avdet/_results.py)
set(copied)
foreach(file ${AVDET_PYTHON_FILES})
  add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/python/${file}
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/${file}
                             ${CMAKE_BINARY_DIR}/python/${file}
                     DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${file})
  list(APPEND copied ${CMAKE_BINARY_DIR}/python/${file})
endforeach()
add_custom_target(avdet_python_files ALL DEPENDS ${copied})
add_dependencies(_avdet avdet_python_files)

if(AVDET_BUILD_TESTS)
  # pytest over python/tests: the package against the CLI and the files.
  add_test(NAME Python.Pytest
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider --basetemp=${CMAKE_BINARY_DIR}/python-test-tmp
                   ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(Python.Pytest PROPERTIES LABELS end-to-end
                       ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;AVDET_BINARY=$<TARGET_FILE:avdet_cli>;AVDET_TEST_DATA_DIR=${PROJECT_SOURCE_DIR}/tests/data")
  # pip wheel offline, installed into a fresh virtual environment.
  add_test(NAME Python.WheelInstallsOffline
           COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-python-wheel.sh ${CMAKE_BINARY_DIR} ${Python3_EXECUTABLE})
  set_tests_properties(Python.WheelInstallsOffline PROPERTIES LABELS end-to-end RUN_SERIAL ON)
endif()
