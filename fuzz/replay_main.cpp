// The fuzz targets without libFuzzer (the ordinary build, any compiler): runs every seed of the
// folders and files given, then mutations of them with a fixed random seed, so that CI runs
// the same inputs every time. Flags as libFuzzer's: -runs=N (mutated inputs, default 1000),
// -seed=S (default 1), -max_len=B (default 1 MiB). A finding aborts, as it does under libFuzzer.
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "fuzz_input.hpp"

namespace {

using Bytes = std::vector<std::uint8_t>;

// on a crash the input that caused it is left in ./crash-replay (as libFuzzer leaves crash-*)
const Bytes* g_current = nullptr;
extern "C" void on_crash(int sig) {
  if (g_current) {
    const int fd = ::open("crash-replay", O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      if (::write(fd, g_current->data(), g_current->size()) < 0) {
      }
      ::close(fd);
    }
    const char msg[] = "replay: crash; the input is in ./crash-replay\n";
    if (::write(2, msg, sizeof msg - 1) < 0) {
    }
  }
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

Bytes read_all(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return Bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// one mutation of `b` (another seed `other` for splices)
void mutate(Bytes& b, const Bytes& other, std::mt19937_64& rng, std::size_t max_len) {
  static const char* kNumbers[] = {"0",      "-1",         "1e308",        "-1e308",
                                   "1e-308", "4294967297", "2147483648",   "-0",
                                   "1e400",  "nan",        "999999999999", "0.5"};
  auto pick = [&](std::size_t n) { return n == 0 ? 0 : std::size_t(rng() % n); };
  switch (rng() % 8) {
    case 0:  // flip a bit
      if (!b.empty()) b[pick(b.size())] ^= std::uint8_t(1u << (rng() % 8));
      break;
    case 1:  // a random byte somewhere
      if (!b.empty()) b[pick(b.size())] = std::uint8_t(rng());
      break;
    case 2:  // insert bytes
      b.insert(b.begin() + pick(b.size() + 1), 1 + pick(8), std::uint8_t(rng()));
      break;
    case 3:  // delete a run
      if (!b.empty()) {
        const std::size_t at = pick(b.size()), n = std::min(b.size() - at, 1 + pick(16));
        b.erase(b.begin() + at, b.begin() + at + n);
      }
      break;
    case 4: {  // a number where a digit was
      std::vector<std::size_t> digits;
      for (std::size_t i = 0; i < b.size(); ++i)
        if (b[i] >= '0' && b[i] <= '9') digits.push_back(i);
      if (!digits.empty()) {
        const std::size_t at = digits[pick(digits.size())];
        const char* num = kNumbers[pick(std::size(kNumbers))];
        b.erase(b.begin() + at);
        b.insert(b.begin() + at, num, num + std::strlen(num));
      }
      break;
    }
    case 5:  // splice: a prefix of this one and a suffix of the other
      if (!other.empty()) {
        const std::size_t cut = pick(b.size() + 1), from = pick(other.size());
        b.resize(cut);
        b.insert(b.end(), other.begin() + from, other.end());
      }
      break;
    case 6:  // truncate
      b.resize(pick(b.size() + 1));
      break;
    case 7:  // duplicate a run
      if (!b.empty()) {
        const std::size_t at = pick(b.size()), n = std::min(b.size() - at, 1 + pick(64));
        const Bytes run(b.begin() + at, b.begin() + at + n);
        b.insert(b.begin() + pick(b.size() + 1), run.begin(), run.end());
      }
      break;
  }
  if (b.size() > max_len) b.resize(max_len);
}

}  // namespace

int main(int argc, char** argv) {
  long runs = 1000;
  unsigned long seed = 1;
  std::size_t max_len = 1 << 20;
  std::vector<Bytes> seeds;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    if (arg.rfind("-runs=", 0) == 0) {
      runs = std::atol(arg.c_str() + 6);
    } else if (arg.rfind("-seed=", 0) == 0) {
      seed = std::strtoul(arg.c_str() + 6, nullptr, 10);
    } else if (arg.rfind("-max_len=", 0) == 0) {
      max_len = std::strtoul(arg.c_str() + 9, nullptr, 10);
    } else if (arg.rfind("-", 0) == 0) {
      continue;  // other libFuzzer flags do not apply here
    } else if (std::filesystem::is_directory(arg)) {
      std::vector<std::filesystem::path> files;
      for (const auto& e : std::filesystem::directory_iterator(arg))
        if (e.is_regular_file()) files.push_back(e.path());
      std::sort(files.begin(), files.end());  // a fixed order: the same runs every time
      for (const auto& f : files) seeds.push_back(read_all(f));
    } else {
      seeds.push_back(read_all(arg));
    }
  }
  if (seeds.empty()) {
    std::fprintf(stderr, "usage: %s [-runs=N] [-seed=S] CORPUS_DIR_OR_FILES...\n", argv[0]);
    return 2;
  }
  for (int sig : {SIGSEGV, SIGABRT, SIGBUS, SIGFPE, SIGILL}) std::signal(sig, on_crash);
  const auto t0 = std::chrono::steady_clock::now();
  for (const Bytes& s : seeds) {
    g_current = &s;
    LLVMFuzzerTestOneInput(s.data(), s.size());
  }
  std::mt19937_64 rng(seed);
  for (long r = 0; r < runs; ++r) {
    Bytes b = seeds[rng() % seeds.size()];
    const Bytes& other = seeds[rng() % seeds.size()];
    const int depth = 1 + int(rng() % 4);
    for (int k = 0; k < depth; ++k) mutate(b, other, rng, max_len);
    g_current = &b;
    LLVMFuzzerTestOneInput(b.data(), b.size());
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%s: %zu seeds and %ld mutated inputs in %.1f s, no finding\n", argv[0], seeds.size(),
              runs, s);
  return 0;
}
