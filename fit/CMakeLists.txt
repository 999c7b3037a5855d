# haze::fit — Legendre fits of measured light profiles and tabulated phase
# functions, with Ceres. Never a dependency of airlight.
file(GLOB HAZE_FIT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(haze_fit STATIC ${HAZE_FIT_SOURCES})
add_library(haze::fit ALIAS haze_fit)
target_include_directories(haze_fit PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(haze_fit PUBLIC haze::airlight haze::input PRIVATE Ceres::ceres nlohmann_json::nlohmann_json haze::images)
haze_target_defaults(haze_fit)
