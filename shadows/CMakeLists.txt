# haze::shadows — visibility along view rays: lit intervals per light.
# Owns Embree (ray_scene.cpp, the only file that includes it).
file(GLOB HAZE_SHADOWS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(haze_shadows STATIC ${HAZE_SHADOWS_SOURCES})
add_library(haze::shadows ALIAS haze_shadows)
target_include_directories(haze_shadows PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(haze_shadows PUBLIC haze::base PRIVATE embree)
haze_target_defaults(haze_shadows)
