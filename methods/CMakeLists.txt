# haze::methods — every segment method by name: the closed form's competitors (the seed
# paper's own form, Sun et al. 2005, Pegoraro et al. 2009, fixed-count Gauss, ray marching,
# Monte Carlo, the graded and adaptive quadratures) and the registry that names them all.
# Used by haze study, haze bench, haze airlight's "method" and haze render --method; the
# closed form itself (haze::airlight) needs none of it.
file(GLOB HAZE_METHODS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(haze_methods STATIC ${HAZE_METHODS_SOURCES})
add_library(haze::methods ALIAS haze_methods)
target_include_directories(haze_methods PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)  # src/ for Highway HWY_TARGET_INCLUDE re-inclusion
target_link_libraries(haze_methods PUBLIC haze::airlight PRIVATE hwy::hwy)
haze_target_defaults(haze_methods)
