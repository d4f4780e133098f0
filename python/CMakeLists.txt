# The Python module `hmps` (docs/python.md): the compiled part `hmps._hmps` (pybind11) over the
# same libraries as the command line, and the package around it (python/hmps/*.py). Built into
# <build>/python/hmps, importable with PYTHONPATH=<build>/python; `cmake --install` puts the
# package into HMPS_PYTHON_INSTALL_DIR.
find_package(Python COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 CONFIG REQUIRED)

pybind11_add_module(hmps_python MODULE module.cpp inputs.cpp runs.cpp)
set_target_properties(hmps_python PROPERTIES OUTPUT_NAME _hmps
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/hmps)
target_include_directories(hmps_python PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(hmps_python PRIVATE hmps::formfinding hmps::analysis hmps::geometry
                                          hmps::io hmps::solver)
target_compile_definitions(hmps_python PRIVATE HMPS_VERSION="${PROJECT_VERSION}")

# the pure-Python part beside the compiled one, so that the build tree is an importable package
set(HMPS_PY_SOURCES __init__.py results.py)
foreach(f ${HMPS_PY_SOURCES})
  configure_file(hmps/${f} ${CMAKE_CURRENT_BINARY_DIR}/hmps/${f} COPYONLY)
endforeach()

# Debian's python3 looks in <prefix>/lib/python3.X/dist-packages for /usr/local
set(HMPS_PYTHON_INSTALL_DIR
    lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages
    CACHE STRING "where cmake --install puts the package hmps, relative to the prefix")
install(TARGETS hmps_python LIBRARY DESTINATION ${HMPS_PYTHON_INSTALL_DIR}/hmps)
foreach(f ${HMPS_PY_SOURCES})
  install(FILES hmps/${f} DESTINATION ${HMPS_PYTHON_INSTALL_DIR}/hmps)
endforeach()
