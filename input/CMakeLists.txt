# haze::input — what every reader of haze's input files shares: source positions and
# diagnostics (file:line:col: error: with the line and a caret), bounded file reads and the
# limits of what an input may ask for. Needs neither Ceres nor Embree.
file(GLOB HAZE_INPUT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(haze_input STATIC ${HAZE_INPUT_SOURCES})
add_library(haze::input ALIAS haze_input)
target_include_directories(haze_input PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(haze_input PUBLIC haze::airlight nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus)
haze_target_defaults(haze_input)
