# The Python module `armplan` (target armplan_py): the package python/armplan/
# (pure Python) around the compiled armplan._core (module.cpp), assembled in
# build/python/armplan so that `PYTHONPATH=build/python python3` imports it,
# and installed by `cmake --install` into P/lib/python3/dist-packages.
# NO_EXTRAS: no link-time optimization (a minute of serial LTO for a thin wrapper)
pybind11_add_module(armplan_py NO_EXTRAS module.cpp problem_bindings.cpp solver_bindings.cpp)
set_target_properties(armplan_py PROPERTIES OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python/armplan)
target_include_directories(armplan_py PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(armplan_py PRIVATE armplan::armplan armplan::util)
# The reference LAPACK and BLAS the module should load
# (ARMPLAN_REFERENCE_BLAS_LAPACK): the package warns at import when another
# one is loaded (__init__.py).
if(ARMPLAN_WITH_IPOPT AND ARMPLAN_REFERENCE_BLAS_LAPACK)
  target_compile_definitions(armplan_py PRIVATE
    ARMPLAN_REFERENCE_LAPACK_DIR="${ARMPLAN_REFERENCE_LAPACK_DIR}"
    ARMPLAN_REFERENCE_BLAS_DIR="${ARMPLAN_REFERENCE_BLAS_DIR}")
endif()

set(ARMPLAN_PY_FILES __init__.py pagmo.py)
foreach(f IN LISTS ARMPLAN_PY_FILES)
  configure_file(armplan/${f} ${PROJECT_BINARY_DIR}/python/armplan/${f} COPYONLY)
endforeach()

set(ARMPLAN_PYTHON_DIR ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages CACHE STRING
  "Where cmake --install puts the Python package (relative to the prefix)")
install(TARGETS armplan_py LIBRARY DESTINATION ${ARMPLAN_PYTHON_DIR}/armplan)
foreach(f IN LISTS ARMPLAN_PY_FILES)
  install(FILES armplan/${f} DESTINATION ${ARMPLAN_PYTHON_DIR}/armplan)
endforeach()
