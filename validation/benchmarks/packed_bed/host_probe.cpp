// host_probe: two figures of the machine under a thread-scaling benchmark, printed as one JSON line, so that a
// 1 -> 2 thread speed-up can be read against the state of the host it was measured in (a virtual machine's two
// processors may share a physical core with other work, or sit on different last-level caches, and this changes
// from one half hour to the next; the tenth benchmark round's commit bodies).
//   core_to_core_round_trip_ns: one cache line passed back and forth between the first two processors of the
//     affinity mask (two atomics, median of 5 runs of 100,000 round trips): the price of the data that the
//     threads of a force pass hand to each other every step;
//   two_core_slowdown: the time of a fixed floating-point kernel run on both processors at once over its time on
//     one alone (1.00: the second processor is a whole core of its own; 2.00: the two share one).
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <thread>
#include <vector>

namespace {

// Pins the calling thread to processor `cpu`; false when the system refuses.
bool pin_to(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  return sched_setaffinity(0, sizeof set, &set) == 0;
}

// The first two processors this process may run on (-1 where there are fewer).
std::vector<int> first_two_processors() {
  cpu_set_t set;
  CPU_ZERO(&set);
  std::vector<int> cpus;
  if (sched_getaffinity(0, sizeof set, &set) != 0) return cpus;
  for (int c = 0; c < CPU_SETSIZE && cpus.size() < 2; ++c) {
    if (CPU_ISSET(c, &set)) cpus.push_back(c);
  }
  return cpus;
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// One round-trip measurement: `trips` exchanges of a counter between two pinned threads [ns per round trip].
double round_trip_ns(int cpu_a, int cpu_b, long trips) {
  struct alignas(64) Line {
    std::atomic<long> value{0};
  };
  Line ping, pong;
  std::thread partner([&] {
    pin_to(cpu_b);
    for (long i = 1; i <= trips; ++i) {
      while (ping.value.load(std::memory_order_acquire) != i) {
      }
      pong.value.store(i, std::memory_order_release);
    }
  });
  pin_to(cpu_a);
  const auto start = std::chrono::steady_clock::now();
  for (long i = 1; i <= trips; ++i) {
    ping.value.store(i, std::memory_order_release);
    while (pong.value.load(std::memory_order_acquire) != i) {
    }
  }
  const double s = seconds_since(start);
  partner.join();
  return s * 1e9 / static_cast<double>(trips);
}

// A compute-bound kernel: eight independent multiply-add chains (no memory traffic) [s].
double kernel_seconds(long iterations, double& checksum) {
  double a[8];
  for (int k = 0; k < 8; ++k) a[k] = 1.0 + 1e-9 * k;
  const auto start = std::chrono::steady_clock::now();
  volatile double factor = 0.999999999;  // read every iteration: the compiler cannot fold the loop
  for (long i = 0; i < iterations; ++i) {
    const double f = factor;
    for (double& x : a) x = x * f + 1e-9;
  }
  const double s = seconds_since(start);
  for (const double x : a) checksum += x;
  return s;
}

}  // namespace

int main() {
  const std::vector<int> cpus = first_two_processors();
  if (cpus.size() < 2) {
    std::printf("{\"processors\": %zu}\n", cpus.size());
    return 0;
  }
  std::vector<double> trips;
  for (int run = 0; run < 5; ++run) trips.push_back(round_trip_ns(cpus[0], cpus[1], 100000));
  std::sort(trips.begin(), trips.end());

  const long iterations = 50000000;
  double checksum = 0.0;
  pin_to(cpus[0]);
  const double alone_s = kernel_seconds(iterations, checksum);
  double other_s = 0.0, other_checksum = 0.0;
  std::thread other([&] {
    pin_to(cpus[1]);
    other_s = kernel_seconds(iterations, other_checksum);
  });
  const double both_s = kernel_seconds(iterations, checksum);
  other.join();
  const double slowdown = std::max(both_s, other_s) / alone_s;
  std::printf("{\"processors\": [%d, %d], \"core_to_core_round_trip_ns\": %.0f, \"two_core_slowdown\": %.3f, "
              "\"checksum\": %.6g}\n",
              cpus[0], cpus[1], trips[2], slowdown, checksum + other_checksum);
  return 0;
}
