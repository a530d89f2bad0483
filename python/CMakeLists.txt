# The Python package `wetdem`: the pure-Python API (wetdem/__init__.py) over the module
# wetdem._core (pybind11). The build tree holds a usable package in <build>/python
# (PYTHONPATH=<build>/python); `cmake --install <build> --component python` installs it into
# WETDEM_PYTHON_DIR (default: the site-packages of Python_EXECUTABLE, a venv's if it is one).
pybind11_add_module(wetdem_python MODULE NO_EXTRAS wetdem_module.cpp)
target_link_libraries(wetdem_python PRIVATE wetdem_core_pic wetdem_warnings)
set(WETDEM_PYTHON_BUILD ${CMAKE_BINARY_DIR}/python/wetdem)
set_target_properties(wetdem_python PROPERTIES OUTPUT_NAME _core
                      LIBRARY_OUTPUT_DIRECTORY ${WETDEM_PYTHON_BUILD})
configure_file(wetdem/__init__.py ${WETDEM_PYTHON_BUILD}/__init__.py COPYONLY)
# wetdem.study runs its points with the command line, found beside the package
add_custom_command(TARGET wetdem_python POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E make_directory ${WETDEM_PYTHON_BUILD}/bin
  COMMAND ${CMAKE_COMMAND} -E create_symlink $<TARGET_FILE:wetdem> ${WETDEM_PYTHON_BUILD}/bin/wetdem)
add_dependencies(wetdem_python wetdem)

if(NOT WETDEM_PYTHON_DIR)
  execute_process(COMMAND ${Python_EXECUTABLE} -c
                          "import sysconfig; print(sysconfig.get_paths()['platlib'])"
                  OUTPUT_VARIABLE WETDEM_PYTHON_DIR OUTPUT_STRIP_TRAILING_WHITESPACE)
endif()
install(TARGETS wetdem_python LIBRARY DESTINATION ${WETDEM_PYTHON_DIR}/wetdem COMPONENT python)
install(FILES wetdem/__init__.py DESTINATION ${WETDEM_PYTHON_DIR}/wetdem COMPONENT python)
install(PROGRAMS $<TARGET_FILE:wetdem> DESTINATION ${WETDEM_PYTHON_DIR}/wetdem/bin
        COMPONENT python)

if(WETDEM_TESTS)
  add_test(NAME python_tests
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python_tests PROPERTIES TIMEOUT 900
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;WETDEM=$<TARGET_FILE:wetdem>;WETDEM_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endif()
