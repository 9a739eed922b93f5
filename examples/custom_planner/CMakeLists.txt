# A program of an lgl user: lgl's guidance layer in front of a planner of its own (main.cpp).
#   cmake -S examples/custom_planner -B build-example -DCMAKE_PREFIX_PATH=<where lgl is installed>
#   cmake --build build-example && build-example/custom_planner
cmake_minimum_required(VERSION 3.25)
project(lgl_custom_planner LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(lgl 0.1 REQUIRED)
add_executable(custom_planner main.cpp)
target_link_libraries(custom_planner PRIVATE lgl::lgl)
