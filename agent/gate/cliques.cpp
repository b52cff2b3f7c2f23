#include "agent/gate/cliques.hpp"

#include <algorithm>
#include <bit>

namespace tacc::agent {

Graph::Graph(int n)
    : n_(n), words_((n + 63) / 64), adj_(n, std::vector<uint64_t>((n + 63) / 64, 0)) {}

void Graph::add_edge(int a, int b) {
  if (a == b) return;
  adj_[a][b / 64] |= uint64_t{1} << (b % 64);
  adj_[b][a / 64] |= uint64_t{1} << (a % 64);
}

bool Graph::has_edge(int a, int b) const { return (adj_[a][b / 64] >> (b % 64)) & 1; }

namespace {

using Bits = std::vector<uint64_t>;

bool empty(const Bits& s) {
  for (uint64_t w : s)
    if (w) return false;
  return true;
}

struct Search {
  const Graph& g;
  const std::function<void(const std::vector<int>&)>& visit;
  std::vector<int> r;
  int found = 0;

  void run(Bits p, Bits x) {
    if (empty(p) && empty(x)) {
      ++found;
      visit(r);
      return;
    }
    // Pivot u in P cup X with the most neighbours in P.
    int pivot = -1, best = -1;
    for (int w = 0; w < g.words(); ++w) {
      uint64_t cand = p[w] | x[w];
      while (cand) {
        const int u = w * 64 + std::countr_zero(cand);
        cand &= cand - 1;
        int c = 0;
        for (int k = 0; k < g.words(); ++k) c += std::popcount(p[k] & g.neighbours(u)[k]);
        if (c > best) {
          best = c;
          pivot = u;
        }
      }
    }
    for (int w = 0; w < g.words(); ++w) {
      uint64_t cand = p[w] & ~g.neighbours(pivot)[w];
      while (cand) {
        const int v = w * 64 + std::countr_zero(cand);
        cand &= cand - 1;
        Bits np(g.words()), nx(g.words());
        for (int k = 0; k < g.words(); ++k) {
          np[k] = p[k] & g.neighbours(v)[k];
          nx[k] = x[k] & g.neighbours(v)[k];
        }
        r.push_back(v);
        run(std::move(np), std::move(nx));
        r.pop_back();
        p[v / 64] &= ~(uint64_t{1} << (v % 64));
        x[v / 64] |= uint64_t{1} << (v % 64);
      }
    }
  }
};

// The vertex of `candidates` (not empty) with the most neighbours in p.
int word_pivot(const uint64_t* adj, uint64_t p, uint64_t candidates) {
  int pivot = -1, best = -1;
  for (; candidates; candidates &= candidates - 1) {
    const int u = std::countr_zero(candidates);
    const int c = std::popcount(p & adj[u]);
    if (c > best) {
      best = c;
      pivot = u;
    }
  }
  return pivot;
}

// Graphs of at most 64 vertices: the same search on single machine words, no allocation.
struct SmallSearch {
  const std::vector<uint64_t>& adj;
  const std::function<void(const std::vector<int>&)>& visit;
  std::vector<int> r;
  int found = 0;

  void run(uint64_t p, uint64_t x) {
    if (!p && !x) {
      ++found;
      std::vector<int> c = r;
      std::sort(c.begin(), c.end());
      visit(c);
      return;
    }
    const int pivot = word_pivot(adj.data(), p, p | x);
    for (uint64_t cand = p & ~adj[pivot]; cand; cand &= cand - 1) {
      const int v = std::countr_zero(cand);
      r.push_back(v);
      run(p & adj[v], x & adj[v]);
      r.pop_back();
      p &= ~(uint64_t{1} << v);
      x |= uint64_t{1} << v;
    }
  }
};

// Every maximal clique contains the pivot or one of its non-neighbours, so branching on those
// alone still reaches a maximum clique; X is not needed since no clique is reported.
void grow_max_clique(const uint64_t* adj, int size, uint64_t p, int& best) {
  if (!p) {
    best = std::max(best, size);
    return;
  }
  if (size + std::popcount(p) <= best) return;
  const int pivot = word_pivot(adj, p, p);
  for (uint64_t cand = p & ~adj[pivot]; cand; cand &= cand - 1) {
    const int v = std::countr_zero(cand);
    grow_max_clique(adj, size + 1, p & adj[v], best);
    p &= ~(uint64_t{1} << v);
    if (size + std::popcount(p) <= best) return;
  }
}

}  // namespace

int max_clique_size(const uint64_t* adjacency, uint64_t vertices) {
  int best = 0;
  grow_max_clique(adjacency, 0, vertices, best);
  return best;
}

int for_each_maximal_clique(const Graph& g,
                            const std::function<void(const std::vector<int>&)>& visit) {
  if (g.size() == 0) return 0;
  if (g.size() <= 64) {
    std::vector<uint64_t> adj(g.size());
    for (int v = 0; v < g.size(); ++v) adj[v] = g.neighbours(v)[0];
    SmallSearch small{adj, visit, {}, 0};
    small.run(g.size() == 64 ? ~uint64_t{0} : (uint64_t{1} << g.size()) - 1, 0);
    return small.found;
  }
  Bits p(g.words(), 0), x(g.words(), 0);
  for (int v = 0; v < g.size(); ++v) p[v / 64] |= uint64_t{1} << (v % 64);
  // Report cliques sorted: r is built in search order.
  auto sorted_visit = [&](const std::vector<int>& c) {
    std::vector<int> copy = c;
    std::sort(copy.begin(), copy.end());
    visit(copy);
  };
  Search sorted{g, sorted_visit, {}, 0};
  sorted.run(std::move(p), std::move(x));
  return sorted.found;
}

}  // namespace tacc::agent
