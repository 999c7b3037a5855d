# haze — the command-line program: one binary with subcommands. Every file in src/
# is linked into the executable; each subcommand registers itself (see command.hpp).
file(GLOB HAZE_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(NOT HAZE_FIT)  # without haze::fit there is no fit command (it registers itself)
  list(REMOVE_ITEM HAZE_CLI_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/fit_command.cpp)
endif()
# haze airlight's query parsing and evaluation, a library of its own so that the Python module
# (python/) answers exactly what the command answers.
list(REMOVE_ITEM HAZE_CLI_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/airlight_query.cpp)
add_library(haze_query STATIC ${CMAKE_CURRENT_SOURCE_DIR}/src/airlight_query.cpp)
add_library(haze::query ALIAS haze_query)
target_include_directories(haze_query PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(haze_query PUBLIC haze::airlight haze::base nlohmann_json::nlohmann_json
  PRIVATE haze::input haze::methods)
haze_target_defaults(haze_query)

add_executable(haze ${HAZE_CLI_SOURCES})
add_executable(haze::cli ALIAS haze)
target_include_directories(haze PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(haze PRIVATE haze::query haze::renderer haze::input haze::methods haze::airlight haze::images
  CLI11::CLI11 nlohmann_json::nlohmann_json)
if(HAZE_FIT)
  target_link_libraries(haze PRIVATE haze::fit)
endif()
set_target_properties(haze PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
haze_target_defaults(haze)
