# The lockworm Python module (python/README.md): the package lockworm/
# (__init__.py, the numpy side) around the compiled _lockworm, which binds
# the same scene reader, run and rig the lockworm program uses. Built into
# build/python/lockworm, so PYTHONPATH=build/python imports it from the
# build tree; make install puts it in PREFIX/LOCKWORM_PYTHON_INSTALL_DIR.
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module OPTIONAL_COMPONENTS NumPy)
find_package(pybind11 CONFIG REQUIRED)

set(package_dir ${CMAKE_BINARY_DIR}/python/lockworm)
pybind11_add_module(lockworm_python MODULE binding.cpp)
set_target_properties(lockworm_python PROPERTIES OUTPUT_NAME _lockworm LIBRARY_OUTPUT_DIRECTORY ${package_dir})
target_link_libraries(lockworm_python PRIVATE lockworm_run lockworm_report lockworm_engine lockworm_warnings)

# The pure-Python part, copied beside the compiled one (again whenever it changes).
set(python_sources lockworm/__init__.py)
foreach(f ${python_sources})
  configure_file(${f} ${CMAKE_BINARY_DIR}/python/${f} COPYONLY)
endforeach()

# Where Debian's interpreter looks for packages under a prefix
# (/usr/local/lib/python3.11/dist-packages is on its default path).
set(LOCKWORM_PYTHON_INSTALL_DIR
    "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages" CACHE STRING
    "Folder under the install prefix that receives the lockworm Python package")
install(TARGETS lockworm_python LIBRARY DESTINATION ${LOCKWORM_PYTHON_INSTALL_DIR}/lockworm)
install(FILES ${python_sources} DESTINATION ${LOCKWORM_PYTHON_INSTALL_DIR}/lockworm)
