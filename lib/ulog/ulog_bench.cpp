// ULog writer benchmarks, each next to a baseline from the same run:
//  - the data path (one write_data into the ring, drained by the writer thread to a null sink)
//    against a plain memcpy of the same payload;
//  - sustained file throughput (LogWriter + FileSink into a temp file) against raw write(2).

#include <fcntl.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <vector>

#include "ratio_reporter.hpp"
#include "ulog/ulog_writer.hpp"

namespace {

class NullSink final : public ulog::Sink {
 public:
  bool write(const uint8_t *, size_t) override { return true; }
  bool sync() override { return true; }
  void close() override {}
};

void BM_Memcpy(benchmark::State &state) {
  std::vector<uint8_t> src(static_cast<size_t>(state.range(0)), 1), dst(src.size());
  for (auto _ : state) {
    std::memcpy(dst.data(), src.data(), src.size());
    benchmark::DoNotOptimize(dst.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_Memcpy)->Arg(64)->Arg(1024);

void BM_WriteData(benchmark::State &state) {
  ulog::LogWriter::Options opt;
  opt.buffer_bytes = 4 << 20;
  ulog::LogWriter w(opt);
  w.start(std::make_unique<NullSink>(), 0);
  std::vector<uint8_t> payload(static_cast<size_t>(state.range(0)), 1);
  for (auto _ : state) {
    benchmark::DoNotOptimize(w.write_data(1, payload.data(), payload.size()));
  }
  const ulog::WriterStats s = w.stats();
  state.counters["dropped"] = static_cast<double>(s.messages_dropped);
  w.stop();
}
BENCHMARK(BM_WriteData)->Arg(64)->Arg(1024);

constexpr size_t kFileBytes = 64u << 20;

void BM_RawFileWrite(benchmark::State &state) {
  const std::string path = (std::filesystem::temp_directory_path() / "ulog_bench_raw.bin").string();
  std::vector<uint8_t> chunk(64 * 1024, 1);
  for (auto _ : state) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    for (size_t n = 0; n < kFileBytes; n += chunk.size()) {
      if (::write(fd, chunk.data(), chunk.size()) < 0) state.SkipWithError("write failed");
    }
    ::fsync(fd);
    ::close(fd);
  }
  std::filesystem::remove(path);
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * kFileBytes));
}
BENCHMARK(BM_RawFileWrite)->Iterations(3)->Unit(benchmark::kMillisecond);

void BM_LogWriterFile(benchmark::State &state) {
  const std::string path = (std::filesystem::temp_directory_path() / "ulog_bench_log.ulg").string();
  std::vector<uint8_t> payload(1024, 1);
  uint64_t dropped = 0;
  for (auto _ : state) {
    ulog::LogWriter::Options opt;
    opt.wait_for_space_us = 1000000;  // lockstep behaviour: measure throughput, not drops
    ulog::LogWriter w(opt);
    if (!w.start_file(path, 0)) state.SkipWithError("cannot create the file");
    for (size_t n = 0; n < kFileBytes; n += payload.size() + 5) w.write_data(1, payload.data(), payload.size());
    w.stop();
    dropped += w.stats().messages_dropped;
  }
  std::filesystem::remove(path);
  state.counters["dropped"] = static_cast<double>(dropped);
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * kFileBytes));
}
BENCHMARK(BM_LogWriterFile)->Iterations(3)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char **argv) {
  return bench::run_with_ratios(argc, argv,
                                {{"BM_WriteData/64", "BM_Memcpy/64", 0},
                                 {"BM_WriteData/1024", "BM_Memcpy/1024", 0},
                                 {"BM_LogWriterFile/iterations:3", "BM_RawFileWrite/iterations:3", 0}});
}
