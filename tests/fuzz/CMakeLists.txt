# Fuzzing: the entry points (entry_points.hpp) as a library, their libFuzzer harnesses
# fuzz_<name> (HAZE_FUZZ=ON, clang; tools/fuzz builds and runs them) and the regression test
# that replays corpus/ and regressions/ through the same entry points (HAZE_TESTS, ctest).
set(HAZE_FUZZ_TARGETS scene ies ldt csv_profile distribution_file airlight_query)

add_library(haze_fuzz_entry_points STATIC entry_points.cpp)
target_include_directories(haze_fuzz_entry_points PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(haze_fuzz_entry_points PUBLIC haze::query haze::renderer haze::fit haze::input haze::airlight
                      nlohmann_json::nlohmann_json)
haze_target_defaults(haze_fuzz_entry_points)

if(HAZE_FUZZ)
  foreach(name IN LISTS HAZE_FUZZ_TARGETS)
    add_executable(fuzz_${name} harness.cpp)
    target_compile_definitions(fuzz_${name} PRIVATE HAZE_FUZZ_ENTRY=haze::fuzz::${name})
    target_link_libraries(fuzz_${name} PRIVATE haze_fuzz_entry_points)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    set_target_properties(fuzz_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
    haze_target_defaults(fuzz_${name})
  endforeach()
  add_custom_target(haze_fuzzers)
  foreach(name IN LISTS HAZE_FUZZ_TARGETS)
    add_dependencies(haze_fuzzers fuzz_${name})
  endforeach()
endif()

if(HAZE_TESTS)
  include(GoogleTest)
  add_executable(haze_tests_fuzz test_fuzz_regressions.cpp)
  target_link_libraries(haze_tests_fuzz PRIVATE haze_fuzz_entry_points GTest::gtest GTest::gtest_main)
  target_compile_definitions(haze_tests_fuzz PRIVATE HAZE_FUZZ_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  haze_target_defaults(haze_tests_fuzz)
  gtest_discover_tests(haze_tests_fuzz DISCOVERY_TIMEOUT 60 WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endif()
