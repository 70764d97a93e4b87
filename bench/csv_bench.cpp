// Throughput of the CSV loader on a two-column file of about 21 bytes per row
// (2 million rows, 42 MB): read_csv from a file, parse_csv from memory, and the
// decimal-comma dialect. Run: build/bench/csv_bench (bytes_per_second is the figure).
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "sdofid/io/csv.hpp"

namespace {

constexpr int kRows = 2'000'000;

// "time_s,accel_g" then t = n / 10 kHz with 6 decimals and a decaying sine with 7.
std::string make_table(bool decimal_comma) {
  std::string text = decimal_comma ? "time_s;accel_g\n" : "time_s,accel_g\n";
  text.reserve(static_cast<std::size_t>(kRows) * 22);
  char line[64];
  for (int i = 0; i < kRows; ++i) {
    const int n = std::snprintf(line, sizeof line, "%.6f,%.7f\n", i / 10000.0,
                                std::sin(0.01 * i) * std::exp(-1e-6 * i));
    if (decimal_comma) {
      for (int k = 0; k < n; ++k) {
        if (line[k] == ',')
          line[k] = ';';
        else if (line[k] == '.')
          line[k] = ',';
      }
    }
    text.append(line, static_cast<std::size_t>(n));
  }
  return text;
}

const std::string& table(bool decimal_comma) {
  static const std::string point = make_table(false);
  static const std::string comma = make_table(true);
  return decimal_comma ? comma : point;
}

const std::filesystem::path& table_file(bool decimal_comma) {
  static const auto write = [](bool dc) {
    auto path = std::filesystem::temp_directory_path() /
                ("sdofid_csv_bench_" + std::to_string(::getpid()) + (dc ? "_dc.csv" : ".csv"));
    std::ofstream(path, std::ios::binary) << table(dc);
    return path;
  };
  static const std::filesystem::path point = write(false);
  static const std::filesystem::path comma = write(true);
  return decimal_comma ? comma : point;
}

void BM_ReadCsv(benchmark::State& state) {
  const bool dc = state.range(0) != 0;
  const auto& path = table_file(dc);
  for (auto _ : state) {
    auto t = sdofid::read_csv(path);
    if (!t || t->rows() != kRows) state.SkipWithError("read_csv failed");
    benchmark::DoNotOptimize(t);
  }
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(table(dc).size()));
}
BENCHMARK(BM_ReadCsv)->Arg(0)->Arg(1)->ArgName("decimal_comma")->Unit(benchmark::kMillisecond);

void BM_ParseCsv(benchmark::State& state) {
  const std::string& text = table(false);
  for (auto _ : state) {
    auto t = sdofid::parse_csv(text, "memory");
    if (!t || t->rows() != kRows) state.SkipWithError("parse_csv failed");
    benchmark::DoNotOptimize(t);
  }
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(text.size()));
}
BENCHMARK(BM_ParseCsv)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::error_code ec;
  std::filesystem::remove(table_file(false), ec);
  std::filesystem::remove(table_file(true), ec);
  return 0;
}
