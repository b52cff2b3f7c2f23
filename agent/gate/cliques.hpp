// Maximal cliques of a small undirected graph: Bron-Kerbosch with pivoting (Tomita, Tanaka,
// Takahashi 2006: the pivot maximises |P cap N(u)| over u in P cup X), on bitsets.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

namespace tacc::agent {

// Adjacency as bitsets: adjacency[v] has bit u set iff u-v is an edge (no self loops).
class Graph {
 public:
  explicit Graph(int n);
  int size() const { return n_; }
  void add_edge(int a, int b);
  bool has_edge(int a, int b) const;
  const std::vector<uint64_t>& neighbours(int v) const { return adj_[v]; }
  int words() const { return words_; }

 private:
  int n_, words_;
  std::vector<std::vector<uint64_t>> adj_;
};

// Calls visit(clique) for every maximal clique (vertex ids ascending). Returns the number found.
int for_each_maximal_clique(const Graph& g,
                            const std::function<void(const std::vector<int>&)>& visit);

// The size of a maximum clique among the vertices of `vertices` (a bitset of ids 0-63) in the
// graph whose neighbours of v are the bits of adjacency[v] (symmetric, no self loops; only the
// entries of `vertices` are read). 0 when `vertices` is empty. Bron-Kerbosch with pivoting,
// pruned when the clique being grown cannot beat the best one found: exact, no allocation.
int max_clique_size(const uint64_t* adjacency, uint64_t vertices);

}  // namespace tacc::agent
