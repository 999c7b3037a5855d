# One GoogleTest executable per module: tests/<module>/*.cpp -> haze_tests_<module>.
# Test data (reference tables) is read from the source tree via HAZE_TEST_DATA_DIR.
include(GoogleTest)

function(haze_module_tests module)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(haze_tests_${module} ${sources})
  target_link_libraries(haze_tests_${module} PRIVATE GTest::gtest GTest::gtest_main ${ARGN})
  target_compile_definitions(haze_tests_${module} PRIVATE
    HAZE_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
    HAZE_BINARY="$<TARGET_FILE:haze>")
  add_dependencies(haze_tests_${module} haze)
  haze_target_defaults(haze_tests_${module})
  gtest_discover_tests(haze_tests_${module} DISCOVERY_TIMEOUT 60
                       WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endfunction()

haze_module_tests(airlight haze::airlight haze::methods nlohmann_json::nlohmann_json)
haze_module_tests(methods haze::methods nlohmann_json::nlohmann_json)
haze_module_tests(shadows haze::shadows)
haze_module_tests(renderer haze::renderer)
if(HAZE_FIT)
  haze_module_tests(fit haze::fit nlohmann_json::nlohmann_json)
endif()
haze_module_tests(cli haze::airlight nlohmann_json::nlohmann_json)

# The Python module's pytest suite (tests/python), only when the module is built (never in the
# sanitizer build, see the top CMakeLists.txt). The .pyc files and pytest's cache stay out of
# the source tree.
if(HAZE_BUILD_PYTHON)
  add_test(NAME python.pytest
           COMMAND ${Python3_EXECUTABLE} -B -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python.pytest PROPERTIES
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;HAZE_BINARY=$<TARGET_FILE:haze>;HAZE_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
    TIMEOUT 600)
endif()
