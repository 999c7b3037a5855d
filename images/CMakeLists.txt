# haze::images — image files: Image and read_image (image.hpp) and the loader of the
# OpenImageIO module (plugin.hpp). Standard library and libdl only; used by renderer
# (frames, compare) and fit (plots).
#
# OpenImageIO is called only from the module haze_oiio.so, which the loader opens on first
# use, so that commands touching no image do not pay for loading OpenImageIO's ~260 shared
# libraries (see include/haze/images/plugin.hpp).
add_library(haze_oiio MODULE ${CMAKE_CURRENT_SOURCE_DIR}/src/oiio_module.cpp)
target_include_directories(haze_oiio PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(haze_oiio PRIVATE PkgConfig::OIIO OpenEXR::OpenEXR)
set_target_properties(haze_oiio PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
haze_target_defaults(haze_oiio)

add_library(haze_images STATIC ${CMAKE_CURRENT_SOURCE_DIR}/src/loader.cpp
                               ${CMAKE_CURRENT_SOURCE_DIR}/src/image.cpp)
add_library(haze::images ALIAS haze_images)
target_include_directories(haze_images PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_definitions(haze_images PRIVATE HAZE_MODULE_DIR="${PROJECT_BINARY_DIR}")
target_link_libraries(haze_images PRIVATE ${CMAKE_DL_LIBS} Threads::Threads)
add_dependencies(haze_images haze_oiio)
haze_target_defaults(haze_images)
