// Parser throughput (bytes/s) on a stream of gauge frames and on random bytes, through the
// concrete class and through the GaugeParser interface, against memcpy of the same bytes (the
// floor for touching every byte once), in the same run. The line itself brings 240 bytes/s at
// 2400 baud.
#include <benchmark/benchmark.h>

#include <cstring>
#include <random>
#include <vector>

#include "echometer/CygnusProtocol.hpp"
#include "ratio_reporter.hpp"

namespace {

using namespace omnindt::echometer;

constexpr size_t kBytes = 1 << 16;

std::vector<uint8_t> framesStream() {
  std::vector<uint8_t> s;
  std::mt19937_64 rng(1);
  while (s.size() < kBytes) {
    const cygnus::Frame f = (rng() % 4 == 0) ? cygnus::encodeNoReading(cygnus::Settings{})
                                             : cygnus::encodeReading(1.0 + static_cast<double>(rng() % 9000) * 0.01, 3,
                                                                      cygnus::Settings{})
                                                   .value();
    s.insert(s.end(), f.span().begin(), f.span().end());
  }
  s.resize(kBytes);
  return s;
}

std::vector<uint8_t> randomStream() {
  std::vector<uint8_t> s(kBytes);
  std::mt19937_64 rng(2);
  for (uint8_t &b : s) b = static_cast<uint8_t>(rng());
  return s;
}

void runParser(benchmark::State &state, GaugeParser &parser, const std::vector<uint8_t> &stream) {
  std::vector<GaugePacket> out;
  out.reserve(kBytes / 3 + 1);
  uint64_t t = 0;
  for (auto _ : state) {
    out.clear();
    parser.feed(stream, ++t, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(stream.size()));
}

void BM_Memcpy(benchmark::State &state) {
  const auto stream = framesStream();
  std::vector<uint8_t> dst(stream.size());
  for (auto _ : state) {
    std::memcpy(dst.data(), stream.data(), stream.size());
    benchmark::DoNotOptimize(dst.data());
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(stream.size()));
}
BENCHMARK(BM_Memcpy);

void BM_CygnusFrames(benchmark::State &state) {
  cygnus::Parser p;
  runParser(state, p, framesStream());
}
BENCHMARK(BM_CygnusFrames);

void BM_CygnusRandomBytes(benchmark::State &state) {
  cygnus::Parser p;
  runParser(state, p, randomStream());
}
BENCHMARK(BM_CygnusRandomBytes);

void BM_InterfaceFrames(benchmark::State &state) {
  auto p = makeParser("cygnus").value();
  runParser(state, *p, framesStream());
}
BENCHMARK(BM_InterfaceFrames);

}  // namespace

int main(int argc, char **argv) {
  return bench::run_with_ratios(argc, argv,
                                {{"BM_CygnusFrames", "BM_Memcpy", 0.0},
                                 {"BM_CygnusRandomBytes", "BM_Memcpy", 0.0},
                                 {"BM_InterfaceFrames", "BM_CygnusFrames", 1.25}});
}
