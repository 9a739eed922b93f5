# DQN benchmark (libtorch): built only with LGL_WITH_TORCH, included from bench/CMakeLists.txt.
add_executable(lgl_bench_dqn ${CMAKE_CURRENT_SOURCE_DIR}/dqn_bench.cpp)
target_link_libraries(lgl_bench_dqn PRIVATE lgl_dqn benchmark::benchmark_main)
