# haze — the command-line program: one binary with subcommands. Every file in src/
# is linked into the executable; each subcommand registers itself (see command.hpp).
file(GLOB HAZE_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_executable(haze ${HAZE_CLI_SOURCES})
add_executable(haze::cli ALIAS haze)
target_include_directories(haze PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(haze PRIVATE haze::renderer haze::fit haze::input haze::methods haze::airlight
  CLI11::CLI11 nlohmann_json::nlohmann_json TBB::tbb)
set_target_properties(haze PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
haze_target_defaults(haze)
