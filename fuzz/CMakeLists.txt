# fuzz/<name>.cpp -> lgl_fuzz_<name>, libFuzzer (configure with CXX=clang++ -DLGL_BUILD_FUZZ=ON).
file(GLOB FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${FUZZ_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(lgl_fuzz_${name} ${src})
  target_compile_options(lgl_fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(lgl_fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(lgl_fuzz_${name} PRIVATE lgl::lgl)
endforeach()
