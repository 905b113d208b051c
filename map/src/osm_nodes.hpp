#pragma once
// The location of every node of an OSM file by id (internal to src/osm.cpp): 16 bytes a node in
// one vector, put in order before the first way that needs it. Files list their nodes in id
// order (as osmium, Osmosis and JOSM write them; a file of concatenated extracts in runs), so
// ordering is a check of the run added since the last call and, only where that run starts
// below the last id, a sort and a merge: linear in the nodes, where libosmium's sparse array
// sorts the whole array again after every run of nodes.
#include <osmium/osm/location.hpp>

#include <algorithm>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "dgkit/core/runtime.hpp"

namespace dgkit::map::detail {

class NodeLocations {
 public:
  void add(std::span<const std::pair<std::int64_t, osmium::Location>> run) {
    grow_large(v_, run.size());
    v_.insert(v_.end(), run.begin(), run.end());
  }
  // Room for n nodes, advised for huge pages (a page fault per 2 MiB, not per 4 KiB).
  void reserve(std::size_t n) { reserve_large(v_, n); }

  // Orders what was added since the last call into the rest.
  void prepare() {
    const auto mid = v_.begin() + static_cast<std::ptrdiff_t>(sorted_);
    if (!std::is_sorted(mid, v_.end(), by_id)) std::sort(mid, v_.end(), by_id);
    if (mid != v_.begin() && mid != v_.end() && by_id(*mid, *(mid - 1)))
      std::inplace_merge(v_.begin(), mid, v_.end(), by_id);
    sorted_ = v_.size();
  }
  bool prepared() const { return sorted_ == v_.size(); }

  // Every node by id (after prepare()).
  const auto& entries() const { return v_; }

  // The location of node id, invalid when the file has no such node (after prepare()).
  osmium::Location find(std::int64_t id) const {
    const auto it =
        std::lower_bound(v_.begin(), v_.end(), id, [](const Entry& e, std::int64_t key) { return e.first < key; });
    return it != v_.end() && it->first == id ? it->second : osmium::Location{};
  }

 private:
  using Entry = std::pair<std::int64_t, osmium::Location>;
  static bool by_id(const Entry& a, const Entry& b) { return a.first < b.first; }

  std::vector<Entry> v_;
  std::size_t sorted_ = 0;
};

}  // namespace dgkit::map::detail
