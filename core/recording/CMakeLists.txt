drawerbench_module(recording
  SOURCES demonstration.cpp
  PUBLIC_DEPS DrawerBench::common Eigen3::Eigen
  PRIVATE_DEPS opencv_core opencv_imgcodecs opencv_imgproc)

# libFuzzer target for the demonstration loader (clang only): cmake -DDRAWERBENCH_FUZZ=ON
# -DCMAKE_CXX_COMPILER=clang++ ..., then bin/fuzz_demonstration_meta -max_total_time=300
# (seed corpus: any recording's meta.json).
if(DRAWERBENCH_FUZZ)
  add_executable(fuzz_demonstration_meta fuzz_demonstration_meta.cpp)
  target_link_libraries(fuzz_demonstration_meta PRIVATE drawerbench_recording)
  target_compile_options(fuzz_demonstration_meta PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_demonstration_meta PRIVATE -fsanitize=fuzzer,address,undefined)
endif()
