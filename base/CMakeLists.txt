# haze::base — header-only types shared by every part (Vec3), below airlight and shadows.
# Standard library only.
add_library(haze_base INTERFACE)
add_library(haze::base ALIAS haze_base)
target_include_directories(haze_base INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
