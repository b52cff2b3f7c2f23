#include "agent/gate/cliques.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "agent/common/random.hpp"

namespace tacc::agent {
namespace {

std::set<std::vector<int>> cliques(const Graph& g) {
  std::set<std::vector<int>> out;
  for_each_maximal_clique(g, [&](const std::vector<int>& c) { out.insert(c); });
  return out;
}

TEST(Cliques, SmallGraphsByHand) {
  Graph g(6);  // triangle 0-1-2, edge 2-3, square 3-4-5 missing 3-5 ... plus isolated none
  g.add_edge(0, 1);
  g.add_edge(1, 2);
  g.add_edge(0, 2);
  g.add_edge(2, 3);
  g.add_edge(3, 4);
  g.add_edge(4, 5);
  EXPECT_EQ(cliques(g), (std::set<std::vector<int>>{{0, 1, 2}, {2, 3}, {3, 4}, {4, 5}}));
  Graph empty(3);
  EXPECT_EQ(cliques(empty), (std::set<std::vector<int>>{{0}, {1}, {2}}));
  Graph complete(70);  // crosses a 64-bit word
  for (int a = 0; a < 70; ++a)
    for (int b = a + 1; b < 70; ++b) complete.add_edge(a, b);
  auto all = cliques(complete);
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all.begin()->size(), 70u);
}

// Against brute force on random graphs of 10 vertices: every subset that is a clique and cannot
// be extended.
TEST(Cliques, MatchesBruteForceOnRandomGraphs) {
  for (uint64_t seed = 1; seed <= 100; ++seed) {
    Rng rng(seed);
    const int n = 10;
    Graph g(n);
    const double p = rng.uniform(0.2, 0.8);
    for (int a = 0; a < n; ++a)
      for (int b = a + 1; b < n; ++b)
        if (rng.bernoulli(p)) g.add_edge(a, b);
    std::set<std::vector<int>> brute;
    for (int mask = 1; mask < (1 << n); ++mask) {
      std::vector<int> vs;
      for (int v = 0; v < n; ++v)
        if (mask >> v & 1) vs.push_back(v);
      bool clique = true;
      for (size_t i = 0; i < vs.size() && clique; ++i)
        for (size_t j = i + 1; j < vs.size() && clique; ++j) clique = g.has_edge(vs[i], vs[j]);
      if (!clique) continue;
      bool maximal = true;
      for (int u = 0; u < n && maximal; ++u) {
        if (mask >> u & 1) continue;
        maximal = !std::all_of(vs.begin(), vs.end(), [&](int v) { return g.has_edge(u, v); });
      }
      if (maximal) brute.insert(vs);
    }
    EXPECT_EQ(cliques(g), brute) << "seed " << seed;
  }
}

// The pruned search finds the largest of the maximal cliques the full enumeration reports, on
// random graphs up to a full 64-bit word, restricted to a random vertex subset.
TEST(Cliques, MaxCliqueSizeMatchesTheLargestMaximalClique) {
  for (uint64_t seed = 1; seed <= 60; ++seed) {
    Rng rng(seed);
    const int n = seed % 3 == 0 ? 64 : 5 + static_cast<int>(rng.below(40));
    // Dense 64-vertex graphs have too many maximal cliques for the enumeration to be quick.
    const double p = rng.uniform(0.1, n == 64 ? 0.6 : 0.95);
    std::vector<uint64_t> adj(n, 0);
    uint64_t vertices = 0;
    for (int v = 0; v < n; ++v)
      if (rng.bernoulli(0.8)) vertices |= uint64_t{1} << v;
    for (int a = 0; a < n; ++a)
      for (int b = a + 1; b < n; ++b)
        if (rng.bernoulli(p)) {
          adj[a] |= uint64_t{1} << b;
          adj[b] |= uint64_t{1} << a;
        }
    std::vector<int> ids;
    for (int v = 0; v < n; ++v)
      if (vertices >> v & 1) ids.push_back(v);
    Graph g(static_cast<int>(ids.size()));
    for (size_t a = 0; a < ids.size(); ++a)
      for (size_t b = a + 1; b < ids.size(); ++b)
        if (adj[ids[a]] >> ids[b] & 1) g.add_edge(static_cast<int>(a), static_cast<int>(b));
    int largest = 0;
    for_each_maximal_clique(g, [&](const std::vector<int>& c) {
      largest = std::max(largest, static_cast<int>(c.size()));
    });
    EXPECT_EQ(max_clique_size(adj.data(), vertices), largest) << "seed " << seed << ", n " << n;
  }
  EXPECT_EQ(max_clique_size(nullptr, 0), 0);
}

}  // namespace
}  // namespace tacc::agent
