// The last sweep's (x, y, heading) lattice: one solve over a 10 m × 10 m window of an office
// (desk blocks with chairs between them, a wall with a door) and the path back from the far
// corner, for a Husky's box, without and with the clearance cost (`planning.sweep.
// clearance_cost`, 1 in office.yaml): the second's time over the first's is what the cost adds.
//   build/bin/vantage_microbench --benchmark_filter=LatticeSolve
#include <benchmark/benchmark.h>

#include "core/planning/lattice.h"
#include "tests/unit/core/planning/cell_box.h"

namespace vantage::planning {
namespace {

constexpr double kRes = 0.1;

void setBox(PlanningGrid& g, const Vec3& lo, const Vec3& hi, Occupancy s) {
  test::setBox(g, lo, hi, s, kRes);
}

// A 12 m × 12 m office room: free air to 2 m over a floor, four blocks of desks 1.6 m apart
// with a chair beside each, and a wall across the north with a 1.2 m door.
PlanningGrid office() {
  GridConfig c;
  c.bounds = BoundsConfig{-1, -1, -0.5, 13, 13, 3.0};
  PlanningGrid g(c, GridFootprint{0.7, 0.4, 0.68, 0.1}, kRes);
  setBox(g, Vec3(0, 0, 0.1), Vec3(12, 12, 2.0), Occupancy::Free);
  setBox(g, Vec3(0, 0, 0.0), Vec3(12, 12, 0.1), Occupancy::Occupied);
  auto solid = [&](double x0, double y0, double x1, double y1) {
    setBox(g, Vec3(x0, y0, 0.1), Vec3(x1, y1, 1.0), Occupancy::Occupied);
  };
  for (int bx = 0; bx < 2; ++bx) {
    for (int by = 0; by < 2; ++by) {
      const double x = 1.5 + 4.5 * bx, y = 1.5 + 4.0 * by;
      solid(x, y, x + 3.0, y + 1.4);              // a desk block
      solid(x + 0.4, y + 1.7, x + 1.0, y + 2.3);  // a chair north of it
      solid(x + 2.0, y - 0.8, x + 2.6, y - 0.2);  // and one south
    }
  }
  solid(0, 10.0, 5.0, 10.2);  // the wall, a door from x 5.0 to 6.2
  solid(6.2, 10.0, 12, 10.2);
  return g;
}

void BM_LatticeSolve(benchmark::State& state) {
  const PlanningGrid g = office();
  LatticeBody body;
  body.half_length_m = 0.6;  // a Husky, 1.0 m × 0.6 m, and 0.1 m all round
  body.half_width_m = 0.4;
  body.speed_mps = 0.5;
  body.turn_rate_radps = 0.5;
  body.clearance_m = 0.1;
  body.clearance_cost = static_cast<double>(state.range(0));
  const Vec2 origin(11.0, 11.0);
  std::size_t steps = 0;
  for (auto _ : state) {
    Lattice lat(g, body, Vec2(1.0, 1.0), Vec2(11.0, 11.0), origin);
    // The goal: the aisle between the two west desk blocks, beside a chair.
    lat.solve(
        [](const Vec2& p) { return p.x() >= 4.4 && p.x() <= 5.0 && p.y() >= 3.8 && p.y() <= 4.4; });
    const auto path = lat.pathFrom(origin, 0.0, true);
    if (!path) {
      state.SkipWithError("no lattice path");
      break;
    }
    steps += path->steps.size();
    benchmark::DoNotOptimize(path);
  }
  state.counters["steps"] = static_cast<double>(steps) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_LatticeSolve)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace vantage::planning
