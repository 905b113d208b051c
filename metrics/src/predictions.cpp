#include "dgkit/metrics/predictions.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <tuple>

#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/core/text.hpp"

namespace fs = std::filesystem;

namespace dgkit::metrics {

Predictions read_predictions(const fs::path& file) {
  const std::string f = file.string();
  const std::string body = read_file(file);
  std::optional<PredictionsBuilder> rows;
  int c_seq = -1, c_idx = -1, c_t = -1, c_x = -1, c_y = -1, c_mode = -1, c_prob = -1;
  std::size_t ncols = 0;
  std::size_t pos = 0;
  std::int64_t n = 0;
  while (pos < body.size()) {
    std::size_t end = body.find('\n', pos);
    if (end == std::string::npos) end = body.size();
    std::string_view line(body.data() + pos, end - pos);
    pos = end + 1;
    ++n;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (n == 1) {
      const auto cols = text::split(line, ',');
      ncols = cols.size();
      for (std::size_t i = 0; i < cols.size(); ++i) {
        const auto c = text::trim(cols[i]);
        int* slot = c == "sequence" ? &c_seq : c == "index" ? &c_idx : c == "t" ? &c_t
                  : c == "x" ? &c_x : c == "y" ? &c_y : c == "mode" ? &c_mode
                  : c == "prob" ? &c_prob : nullptr;
        if (slot) {
          if (*slot >= 0) throw DataError(f, 1, "column '" + std::string(c) + "' appears twice");
          *slot = static_cast<int>(i);
        }
      }
      for (auto [slot, name] : {std::pair{c_seq, "sequence"}, {c_idx, "index"}, {c_t, "t"},
                                {c_x, "x"}, {c_y, "y"}})
        if (slot < 0)
          throw DataError(f, 1, std::string("missing column '") + name +
                                    "' (expected header sequence,index,t,x,y[,mode,prob])");
      if ((c_mode < 0) != (c_prob < 0))
        throw DataError(f, 1, "columns 'mode' and 'prob' go together");
      rows.emplace(f, c_mode >= 0);
      continue;
    }
    if (text::trim(line).empty()) {
      if (pos >= body.size()) break;
      throw DataError(f, n, "empty line");
    }
    const auto cols = text::split(line, ',');
    if (cols.size() != ncols)
      throw DataError(f, n, "expected " + std::to_string(ncols) + " fields, found " +
                                std::to_string(cols.size()));
    const auto num = [&](int c, const char* name) {
      double v;
      const auto tok = text::trim(cols[static_cast<std::size_t>(c)]);
      if (!text::parse_double(tok, v) || !std::isfinite(v))
        throw DataError(f, n, std::string("column '") + name + "': expected a finite number, got '" +
                                  std::string(tok) + "'");
      return v;
    };
    const auto integer = [&](int c, const char* name) {
      std::int64_t v;
      const auto tok = text::trim(cols[static_cast<std::size_t>(c)]);
      if (!text::parse_int64(tok, v))
        throw DataError(f, n, std::string("column '") + name + "': expected an integer, got '" +
                                  std::string(tok) + "'");
      return v;
    };
    const std::string seq(text::trim(cols[static_cast<std::size_t>(c_seq)]));
    if (seq.empty()) throw DataError(f, n, "column 'sequence': empty");
    const std::int64_t index = integer(c_idx, "index");
    const bool modes = c_mode >= 0;
    const std::int64_t mode = modes ? integer(c_mode, "mode") : 0;
    const double prob = modes ? num(c_prob, "prob") : 1.0;
    const double t = num(c_t, "t"), x = num(c_x, "x"), y = num(c_y, "y");
    rows->add(seq, index, mode, prob, t, x, y, n);
  }
  if (n == 0) throw DataError(f, 0, "empty file (expected a header line)");
  return rows->finish();
}

PredictionsBuilder::PredictionsBuilder(std::string name, bool has_modes) {
  preds_.file = std::move(name);
  preds_.has_modes = has_modes;
}

void PredictionsBuilder::add(const std::string& sequence, std::int64_t index, std::int64_t mode, double prob, double t,
                             double x, double y, std::int64_t line) {
  const std::string& f = preds_.file;
  if (sequence.empty()) throw DataError(f, line, "column 'sequence': empty");
  for (auto [v, name] : {std::pair{prob, "prob"}, {t, "t"}, {x, "x"}, {y, "y"}})
    if (!std::isfinite(v)) throw DataError(f, line, std::string("column '") + name + "': expected a finite number");
  if (prob < 0.0 || prob > 1.0) throw DataError(f, line, "column 'prob': expected 0..1");
  if (t <= 0.0) throw DataError(f, line, "column 't': expected seconds after the frame (> 0)");
  const auto key = std::make_tuple(sequence, index, mode);
  auto [it, inserted] = where_of_.emplace(key, preds_.samples.size());
  if (inserted) preds_.samples.push_back({sequence, index, mode, prob, {}});
  PredictionSample& s = preds_.samples[it->second];
  if (s.prob != prob) throw DataError(f, line, "column 'prob': differs from an earlier row of the same mode");
  s.points.push_back({t, x, y, line});
}

Predictions PredictionsBuilder::finish() {
  Predictions preds = std::move(preds_);
  const std::string& f = preds.file;
  for (auto& s : preds.samples) {
    std::stable_sort(s.points.begin(), s.points.end(),
                     [](const auto& a, const auto& b) { return a.t < b.t; });
    for (std::size_t i = 1; i < s.points.size(); ++i)
      if (s.points[i].t == s.points[i - 1].t)
        throw DataError(f, s.points[i].line, "duplicate point: t " +
                                                 text::format_double(s.points[i].t) +
                                                 " already given on line " +
                                                 std::to_string(s.points[i - 1].line));
  }
  return preds;
}

void write_predictions(const fs::path& file, const Predictions& preds) {
  std::string out = preds.has_modes ? "sequence,index,t,x,y,mode,prob\n" : "sequence,index,t,x,y\n";
  for (const auto& s : preds.samples) {
    for (const auto& p : s.points) {
      out += s.sequence + "," + std::to_string(s.index) + "," + text::format_double(p.t) + "," +
             text::format_double(p.x) + "," + text::format_double(p.y);
      if (preds.has_modes)
        out += "," + std::to_string(s.mode) + "," + text::format_double(s.prob);
      out += "\n";
    }
  }
  write_file_atomic(file, out);
}

}  // namespace dgkit::metrics
