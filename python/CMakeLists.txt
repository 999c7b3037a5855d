# haze — the Python module (pybind11, Debian's pybind11-dev): build/python/haze.<abi>.so,
# imported from the build tree with PYTHONPATH=build/python (docs/python.md). It sits at the
# top of the import order beside cli/ and links cli's query library (haze::query), so that
# haze.segments answers exactly what haze airlight answers. Never built with HAZE_SANITIZE or
# HAZE_FUZZ (the top CMakeLists.txt): an ASan-instrumented extension cannot be loaded into the
# uninstrumented python3.
# Python3 (interpreter and headers) is found by the top CMakeLists.txt (tests/ runs pytest).
find_package(pybind11 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(FATAL_ERROR "haze: pybind11 not found. Install the Debian package 'pybind11-dev' "
                      "(or run tools/setup), or configure with -DHAZE_PYTHON=OFF.")
endif()
# NO_EXTRAS: without pybind11's link-time optimisation and stripping (a warning-free build, a
# shorter link).
pybind11_add_module(haze_python MODULE NO_EXTRAS ${CMAKE_CURRENT_SOURCE_DIR}/src/module.cpp)
target_link_libraries(haze_python PRIVATE haze::query haze::renderer haze::input haze::images
  nlohmann_json::nlohmann_json)
set_target_properties(haze_python PROPERTIES OUTPUT_NAME haze
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
haze_target_defaults(haze_python)
if(HAZE_FIT)  # haze.fit (haze fit's Legendre form)
  target_link_libraries(haze_python PRIVATE haze::fit)
  target_compile_definitions(haze_python PRIVATE HAZE_PYTHON_FIT)
endif()
