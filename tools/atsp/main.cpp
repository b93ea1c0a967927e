// vantage-atsp FILE.atsp [--time-ms N]: solves a TSPLIB ATSP (FULL_MATRIX) with the planner's
// solver and prints {"n", "cost", "tour", "ms"} as JSON; cost is the closed tour's (TSPLIB's
// convention), tour lists 0-based node indices starting at node 0.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "core/planning/atsp.h"
#include "core/planning/tsplib.h"

int main(int argc, char** argv) {
  using namespace vantage::planning;
  CLI::App app{"Solve a TSPLIB ATSP file (EDGE_WEIGHT_FORMAT: FULL_MATRIX); prints JSON."};
  std::string file;
  double time_ms = 1000.0;
  AtspConfig config;
  config.max_kicks = 100'000'000;
  app.add_option("file", file, "TSPLIB .atsp file")->required();
  app.add_option("--time-ms", time_ms, "search time budget (ms) above the exact size")
      ->check(CLI::Range(0.0, 1e8));
  app.add_option("--kicks", config.max_kicks, "largest number of local-search perturbations")
      ->check(CLI::Range(0, 1'000'000'000));
  app.add_option("--seed", config.seed, "seed of the perturbations");
  app.add_option("--exact-max-nodes", config.exact_max_nodes, "Held-Karp up to this size")
      ->check(CLI::Range(2, 20));
  CLI11_PARSE(app, argc, argv);

  std::ifstream in(file);
  if (!in) {
    std::cerr << "vantage-atsp: cannot open '" << file << "'\n";
    return 2;
  }
  const TsplibParse parsed = parseTsplibAtsp(in);
  if (!parsed.problem) {
    std::cerr << "vantage-atsp: " << file << ": " << parsed.error << "\n";
    return 2;
  }
  const CostMatrix& costs = parsed.problem->costs;

  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const auto deadline = t0 + std::chrono::duration_cast<Clock::duration>(
                                 std::chrono::duration<double, std::milli>(time_ms));
  const AtspResult r = solveClosedTour(costs, config, 0, [&] { return Clock::now() >= deadline; });
  const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();

  nlohmann::ordered_json out;
  out["n"] = costs.size();
  if (std::abs(r.cost - std::round(r.cost)) < 1e-9 && std::abs(r.cost) < 9e15) {
    out["cost"] = static_cast<long long>(std::llround(r.cost));
  } else {
    out["cost"] = r.cost;
  }
  out["tour"] = r.tour;
  out["ms"] = std::round(ms * 1000.0) / 1000.0;
  out["exact"] = r.exact;
  out["kicks"] = r.kicks;
  std::cout << out.dump() << "\n";
  return 0;
}
