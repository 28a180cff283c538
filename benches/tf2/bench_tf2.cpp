// The tree benchmark's workload on ROS tf2's BufferCore (Debian's libtf2-dev, tf2 0.7.6),
// for a side-by-side comparison on the same machine:
//
//   g++ -O2 -o /tmp/bench_tf2 benches/tf2/bench_tf2.cpp -ltf2 -lrostime && /tmp/bench_tf2
//
// Chains of 2, 5, 10 and 20 edges, 1000 samples per edge at 100 Hz with a different time
// phase per edge and a rotation about each edge's own axis; lookups at random times inside
// the buffer and at the latest time; and inserting every sample into an empty buffer.
#include <tf2/buffer_core.h>
#include <geometry_msgs/TransformStamped.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

namespace {

constexpr int64_t kPeriodNs = 10'000'000;
constexpr int64_t kStartNs = 1'000'000'000;
constexpr int kSamples = 1000;
constexpr int kQueries = 4096;

ros::Time to_time(int64_t ns) { return ros::Time(ns / 1'000'000'000, ns % 1'000'000'000); }

struct Edge {
  std::string parent, child;
  std::vector<geometry_msgs::TransformStamped> samples;
  int64_t oldest_ns, newest_ns;
};

std::vector<Edge> chain(const std::string& prefix, int n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Edge> edges;
  for (int i = 0; i < n; ++i) {
    Edge e;
    e.parent = prefix + std::to_string(i);
    e.child = prefix + std::to_string(i + 1);
    double ax = u(rng), ay = u(rng), az = u(rng);
    double norm = std::sqrt(ax * ax + ay * ay + az * az);
    ax /= norm; ay /= norm; az /= norm;
    double angle0 = 3.0 * u(rng), rate = 1.25 + 0.75 * u(rng);
    double bx = u(rng), by = u(rng), bz = u(rng);
    int64_t phase = static_cast<int64_t>((u(rng) + 1.0) / 2.0 * (kPeriodNs - 1));
    for (int k = 0; k < kSamples; ++k) {
      int64_t t_ns = kStartNs + phase + k * kPeriodNs;
      double t = t_ns * 1e-9, half = (angle0 + rate * t) / 2.0;
      geometry_msgs::TransformStamped m;
      m.header.frame_id = e.parent;
      m.child_frame_id = e.child;
      m.header.stamp = to_time(t_ns);
      m.transform.rotation.x = ax * std::sin(half);
      m.transform.rotation.y = ay * std::sin(half);
      m.transform.rotation.z = az * std::sin(half);
      m.transform.rotation.w = std::cos(half);
      m.transform.translation.x = bx + 0.1 * std::sin(3.0 * t);
      m.transform.translation.y = by + 0.1 * std::cos(2.0 * t);
      m.transform.translation.z = bz;
      e.samples.push_back(m);
    }
    e.oldest_ns = kStartNs + phase;
    e.newest_ns = kStartNs + phase + (kSamples - 1) * kPeriodNs;
    edges.push_back(e);
  }
  return edges;
}

void fill(tf2::BufferCore& buffer, const std::vector<Edge>& edges) {
  for (int k = 0; k < kSamples; ++k)
    for (const Edge& e : edges) buffer.setTransform(e.samples[k], "bench");
}

template <typename F>
double ns_per_call(int64_t calls, F&& f) {
  auto start = std::chrono::steady_clock::now();
  for (int64_t i = 0; i < calls; ++i) f(i);
  auto elapsed = std::chrono::steady_clock::now() - start;
  return std::chrono::duration<double, std::nano>(elapsed).count() / calls;
}

}  // namespace

int main() {
  std::mt19937_64 rng(42);
  double sink = 0.0;
  for (int n : {2, 5, 10, 20}) {
    auto edges = chain("c" + std::to_string(n) + "_", n, rng);
    tf2::BufferCore buffer(ros::Duration(10.0));
    fill(buffer, edges);
    int64_t lo = 0, hi = INT64_MAX;
    for (const Edge& e : edges) { lo = std::max(lo, e.oldest_ns); hi = std::min(hi, e.newest_ns); }
    std::uniform_int_distribution<int64_t> pick(lo, hi);
    std::vector<ros::Time> times;
    for (int i = 0; i < kQueries; ++i) times.push_back(to_time(pick(rng)));
    const std::string root = edges.front().parent, leaf = edges.back().child;
    // Warm up, then measure.
    for (int i = 0; i < 20000; ++i) sink += buffer.lookupTransform(root, leaf, times[i % kQueries]).transform.translation.x;
    double random_ns = ns_per_call(400000, [&](int64_t i) {
      sink += buffer.lookupTransform(root, leaf, times[i % kQueries]).transform.translation.x;
    });
    double latest_ns = ns_per_call(400000, [&](int64_t) {
      sink += buffer.lookupTransform(root, leaf, ros::Time(0)).transform.translation.x;
    });
    double insert_ns = 0.0;
    const int rounds = 20;
    for (int r = 0; r < rounds; ++r) {
      tf2::BufferCore empty(ros::Duration(10.0));
      insert_ns += ns_per_call(1, [&](int64_t) { fill(empty, edges); }) / (n * kSamples);
    }
    std::printf("tf2 %2d edges: random-time lookup %7.1f ns, latest lookup %7.1f ns, insert %5.1f ns per sample\n",
                n, random_ns, latest_ns, insert_ns / rounds);
  }
  std::fprintf(stderr, "(checksum %g)\n", sink);
  return 0;
}
