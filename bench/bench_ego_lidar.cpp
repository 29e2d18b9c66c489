// Micro-benchmarks of the ego physics and the LiDAR: one env step (apply + 5 ODE substeps of
// 0.02 s) and one 240-beam scan against 20 nearby boxes.
//   build/bench/bench_ego_lidar --benchmark_min_time=1
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "cosim/ego_vehicle.h"
#include "cosim/lidar.h"

namespace {

using lidarad::Action;
using lidarad::cosim::EgoVehicle;
using lidarad::cosim::EgoVehicleParams;
using lidarad::cosim::Lidar;
using lidarad::cosim::LidarOptions;
using lidarad::cosim::OrientedBox;
using lidarad::cosim::Pose2;

// One env step with the action held for the 5 substeps; arg 0 selects the action:
// 0 = full throttle, 1 = coasting (brake 2.0), 2 = hard braking, 3 = random.
void BM_EgoEnvStep(benchmark::State& state) {
  EgoVehicle car(EgoVehicleParams{});
  car.reset(Pose2{}, 15.0);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int steps = 0;
  for (auto _ : state) {
    Action a{1.0, 0.05};
    switch (state.range(0)) {
      case 1: a = Action{0.0, 0.05}; break;
      case 2: a = Action{-1.0, 0.0}; break;
      case 3: a = Action{u(rng), u(rng)}; break;
      default: break;
    }
    car.apply(a);
    for (int k = 0; k < 5; ++k) car.substep();
    if (++steps % 100 == 0) car.reset(Pose2{}, 15.0);  // keep the speed regime comparable
    benchmark::DoNotOptimize(car.pose());
  }
}
BENCHMARK(BM_EgoEnvStep)->Arg(0)->Arg(1)->Arg(2)->Arg(3)->Unit(benchmark::kMicrosecond);

// 20 car-sized boxes at random poses within 45 m of the sensor; arg 0 = with noise + dropout.
void BM_LidarScan(benchmark::State& state) {
  LidarOptions options;
  if (state.range(0) != 0) {
    options.gaussian_noise = 0.05;
    options.dropout_prob = 0.05;
  }
  const Lidar lidar(options);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> r(6.0, 45.0);
  std::uniform_real_distribution<double> a(-3.14159, 3.14159);
  std::vector<OrientedBox> boxes;
  for (int i = 0; i < 20; ++i) {
    const double d = r(rng);
    const double t = a(rng);
    boxes.push_back(OrientedBox{Eigen::Vector2d(d * std::cos(t), d * std::sin(t)), a(rng), 4.5,
                                1.85});
  }
  std::vector<float> out(options.num_beams);
  for (auto _ : state) {
    lidar.scan(Pose2{0.0, 0.0, 0.3}, boxes, &rng, out.data());
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_LidarScan)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
