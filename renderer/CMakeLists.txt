# haze::renderer — scenes, the integrator, frames written as images (through haze::images).
file(GLOB HAZE_RENDERER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(haze_renderer STATIC ${HAZE_RENDERER_SOURCES})
add_library(haze::renderer ALIAS haze_renderer)
target_include_directories(haze_renderer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(haze_renderer
  PUBLIC haze::airlight haze::input haze::methods haze::shadows haze::images
  PRIVATE TBB::tbb CGAL::CGAL tomlplusplus::tomlplusplus TinyGLTF::TinyGLTF)
haze_target_defaults(haze_renderer)
