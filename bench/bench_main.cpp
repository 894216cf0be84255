// main of rclrc_bench (all bench_*.cpp files register into it).
#include <benchmark/benchmark.h>

#include <string>

#include "../src/learning/kernels.hpp"
#include "bench_common.hpp"

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::AddCustomContext("states_cycled", std::to_string(rclrc::bench::kNumStates));
  benchmark::AddCustomContext("rclrc_simd", rclrc::kernels::variant());  // the kernels chosen at load
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
