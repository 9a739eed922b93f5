# bench/<name>.cpp -> lgl_bench_<name>, Google Benchmark.
find_package(benchmark REQUIRED)
file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(lgl_bench_${name} ${src})
  target_link_libraries(lgl_bench_${name} PRIVATE lgl::lgl benchmark::benchmark clingo::clingo)
endforeach()
if(LGL_WITH_TORCH)
  add_subdirectory(dqn)  # lgl_bench_dqn links libtorch
endif()
