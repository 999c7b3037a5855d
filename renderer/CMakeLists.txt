# haze::renderer — scenes, the integrator, images.
file(GLOB HAZE_RENDERER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(haze_renderer STATIC ${HAZE_RENDERER_SOURCES})
add_library(haze::renderer ALIAS haze_renderer)
target_include_directories(haze_renderer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(haze_renderer
  PUBLIC haze::airlight haze::input haze::methods haze::shadows haze::images
  PRIVATE embree TBB::tbb CGAL::CGAL tomlplusplus::tomlplusplus)
haze_target_defaults(haze_renderer)

# Image files: OpenImageIO is called only from the module haze_oiio.so, which the loader
# (haze::images) opens on first use, so that commands touching no image do not pay for
# loading OpenImageIO's ~260 shared libraries (see include/haze/renderer/image_plugin.hpp).
add_library(haze_oiio MODULE ${CMAKE_CURRENT_SOURCE_DIR}/plugin/oiio_module.cpp)
target_include_directories(haze_oiio PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(haze_oiio PRIVATE PkgConfig::OIIO OpenEXR::OpenEXR)
set_target_properties(haze_oiio PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
haze_target_defaults(haze_oiio)

add_library(haze_images STATIC ${CMAKE_CURRENT_SOURCE_DIR}/plugin/loader.cpp)
add_library(haze::images ALIAS haze_images)
target_include_directories(haze_images PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_definitions(haze_images PRIVATE HAZE_MODULE_DIR="${PROJECT_BINARY_DIR}")
target_link_libraries(haze_images PRIVATE ${CMAKE_DL_LIBS} Threads::Threads)
add_dependencies(haze_images haze_oiio)
haze_target_defaults(haze_images)
