// The stages of evaluate() around the scoring (ade_stages.hpp): placing the modes, the groups,
// the paper grid, the frame rates, the chunks and the message of a point off the grid.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <unordered_map>

#include <tbb/parallel_for.h>

#include "ade_stages.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/text.hpp"

namespace dgkit::metrics::detail {

namespace {

// The dataset index of every sequence name.
std::unordered_map<std::string, std::uint32_t> sequence_index(const Dataset& ds) {
  std::unordered_map<std::string, std::uint32_t> seq_of;
  for (std::size_t i = 0; i < ds.sequences.size(); ++i)
    seq_of.emplace(ds.sequences[i].info.name, static_cast<std::uint32_t>(i));
  return seq_of;
}

bool before(const Entry& a, const Entry& b) { return a.seq != b.seq ? a.seq < b.seq : a.frame < b.frame; }

// The sequence of the sample before, whose name a grouped file repeats.
struct SequenceCache {
  const std::string* name = nullptr;
  std::uint32_t seq = 0;
};

// Sample s placed in the dataset; DataError(preds.file, line) for a sequence not in the dataset,
// a frame out of range or no points.
Entry place_sample(const Dataset& ds, const std::unordered_map<std::string, std::uint32_t>& seq_of,
                   const Predictions& preds, const PredictionSample& s, SequenceCache& cache) {
  const auto line = [&] { return s.points.empty() ? std::int64_t{0} : s.points.front().line; };  // for errors only
  if (!cache.name || *cache.name != s.sequence) {
    const auto it = seq_of.find(s.sequence);
    if (it == seq_of.end()) throw DataError(preds.file, line(), "sequence '" + s.sequence + "' is not in the dataset");
    cache = {&s.sequence, it->second};
  }
  const Sequence& seq = ds.sequences[cache.seq];
  if (s.index < 0 || s.index >= static_cast<std::int64_t>(seq.frames.size()))
    throw DataError(preds.file, line(),
                    "frame " + std::to_string(s.index) + " is not in sequence '" + s.sequence + "' (" +
                        std::to_string(seq.frames.size()) + " frames)");
  if (s.points.empty()) throw DataError(preds.file, line(), "a prediction without points");
  return {cache.seq, s.index, &s};
}

}  // namespace

Placed place_predictions(const Dataset& ds, const Predictions& preds) {
  const auto seq_of = sequence_index(ds);
  const std::size_t n = preds.samples.size();
  Placed out;
  reserve_large(out.entries, n);
  out.entries.resize(n);
  // Blocks of samples in parallel, each with its own cache of the last sequence (files are
  // grouped); the first bad sample in file order is then thrown.
  constexpr std::size_t kBlock = 16384;
  std::vector<std::size_t> first_bad((n + kBlock - 1) / kBlock, n);
  tbb::parallel_for(std::size_t{0}, first_bad.size(), [&](std::size_t b) {
    SequenceCache cache;
    for (std::size_t i = b * kBlock; i < std::min(n, (b + 1) * kBlock); ++i) {
      try {
        out.entries[i] = place_sample(ds, seq_of, preds, preds.samples[i], cache);
      } catch (const DataError&) {
        first_bad[b] = i;
        return;
      }
    }
  });
  if (const std::size_t bad = *std::min_element(first_bad.begin(), first_bad.end()); bad < n) {
    SequenceCache cache;
    place_sample(ds, seq_of, preds, preds.samples[bad], cache);  // throws its DataError
  }
  if (!std::is_sorted(out.entries.begin(), out.entries.end(), before))
    std::stable_sort(out.entries.begin(), out.entries.end(), before);
  reserve_large(out.starts, out.entries.size() + 1);
  for (std::size_t i = 0; i < out.entries.size(); ++i)
    if (i == 0 || before(out.entries[i - 1], out.entries[i])) out.starts.push_back(i);
  out.starts.push_back(out.entries.size());
  return out;
}

Groups make_groups(const Dataset& ds, GroupBy by, FrameTags* tags) {
  Groups g;
  g.of_sequence.assign(ds.sequences.size(), 0);
  if (by == GroupBy::kTag) {
    if (!tags) throw std::logic_error("make_groups: by tag without tags");
    g.keys = std::move(tags->names);
    g.of_frame = std::move(tags->of_frame);
    return g;
  }
  if (by == GroupBy::kEnv || by == GroupBy::kSequence) {
    const auto key = [&](const Sequence& s) { return by == GroupBy::kEnv ? s.info.env : s.info.name; };
    std::map<std::string, std::uint32_t> ids;
    for (const auto& seq : ds.sequences) ids.emplace(key(seq), 0);
    for (auto& [k, id] : ids) {
      id = static_cast<std::uint32_t>(g.keys.size());
      g.keys.push_back(k);
    }
    for (std::size_t i = 0; i < ds.sequences.size(); ++i) g.of_sequence[i] = ids.at(key(ds.sequences[i]));
  } else if (by == GroupBy::kTurn) {
    g.keys = kTurnClasses.names();
  } else {
    g.keys = {""};
  }
  return g;
}

int match_query_time(double t, const std::vector<double>& qt, double horizon_s, double tolerance_s, int first_k) {
  const auto nq = static_cast<double>(qt.size());
  const double kf = std::nearbyint(t * nq / horizon_s) - first_k;  // index into qt
  if (kf < 0 || kf >= nq) return -1;
  const auto q = static_cast<std::size_t>(kf);
  return std::abs(qt[q] - t) <= tolerance_s ? static_cast<int>(q) : -1;
}

Predictions on_paper_grid(const Predictions& preds, const EvalOptions& o, std::int64_t& off_grid) {
  Predictions out;
  out.file = preds.file;
  out.has_modes = preds.has_modes;
  out.samples.reserve(preds.samples.size());
  off_grid = 0;
  for (const PredictionSample& s : preds.samples) {
    PredictionSample g{s.sequence, s.index, s.mode, s.prob, {}};
    g.points.reserve(s.points.size() + 1);
    bool has_start = false;
    for (const PredictionPoint& p : s.points) {
      if (std::abs(p.t - o.future.horizon_s) <= o.t_tolerance_s) {
        ++off_grid;
        continue;
      }
      has_start = has_start || std::abs(p.t) <= o.t_tolerance_s;
      g.points.push_back(p);
    }
    if (!has_start)
      g.points.insert(g.points.begin(), PredictionPoint{0.0, 0.0, 0.0, s.points.empty() ? 0 : s.points.front().line});
    std::stable_sort(g.points.begin(), g.points.end(), [](const auto& a, const auto& b) { return a.t < b.t; });
    out.samples.push_back(std::move(g));
  }
  return out;
}

std::vector<double> sequence_rates(const Dataset& ds) {
  std::vector<double> rates;
  rates.reserve(ds.sequences.size());
  for (const Sequence& seq : ds.sequences) {
    const auto& f = seq.frames;
    const double span_s = f.size() < 2 ? 0.0 : static_cast<double>(f.back().t_ns - f.front().t_ns) * 1e-9;
    rates.push_back(span_s > 0 ? static_cast<double>(f.size() - 1) / span_s : 1.0);
  }
  return rates;
}

std::vector<Chunk> make_chunks(std::size_t frames, std::size_t size) {
  std::vector<Chunk> chunks;
  for (std::size_t b = 0; b < frames;) {
    const std::size_t e = std::min(frames, b + size);
    chunks.push_back({b, e, {}, {}, -1, {}});
    b = e;
  }
  return chunks;
}

std::string no_query_time_message(double t, const EvalOptions& o) {
  const std::string grid =
      o.grid == Grid::kPaper
          ? " points from 0 to " + text::format_double(grid_times(o.future, o.grid).back()) + " s (paper grid)"
          : " points over " + text::format_double(o.future.horizon_s) + " s";
  return "t " + text::format_double(t) + " s matches no ground-truth query time (" + std::to_string(o.future.points) +
         grid + ", tolerance " + text::format_double(o.t_tolerance_s) + " s)";
}

}  // namespace dgkit::metrics::detail
