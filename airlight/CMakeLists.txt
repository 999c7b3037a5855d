# haze::airlight — the closed-form air-light integral. Standard library only
# (plus Highway for runtime-dispatched SIMD kernels).
file(GLOB HAZE_AIRLIGHT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(haze_airlight STATIC ${HAZE_AIRLIGHT_SOURCES})
add_library(haze::airlight ALIAS haze_airlight)
target_include_directories(haze_airlight PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)  # src/ for Highway HWY_TARGET_INCLUDE re-inclusion
target_link_libraries(haze_airlight PUBLIC haze::base hwy::hwy)
haze_target_defaults(haze_airlight)
# No contraction of a·b + c into fused multiply-adds where the source does not ask for one:
# the scalar and batched closed forms must round alike (see expint_detail.hpp), and GCC
# contracts by default wherever the target has FMA (the batch kernels, the FMA clones).
target_compile_options(haze_airlight PRIVATE -ffp-contract=off)
