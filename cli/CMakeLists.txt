# haze — the command-line program: one binary with subcommands. Every file in src/
# is linked into the executable; each subcommand registers itself (see command.hpp).
file(GLOB HAZE_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(NOT HAZE_FIT)  # without haze::fit there is no fit command (it registers itself)
  list(REMOVE_ITEM HAZE_CLI_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/fit_command.cpp)
endif()
add_executable(haze ${HAZE_CLI_SOURCES})
add_executable(haze::cli ALIAS haze)
target_include_directories(haze PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(haze PRIVATE haze::renderer haze::input haze::methods haze::airlight haze::images
  CLI11::CLI11 nlohmann_json::nlohmann_json)
if(HAZE_FIT)
  target_link_libraries(haze PRIVATE haze::fit)
endif()
set_target_properties(haze PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
haze_target_defaults(haze)
