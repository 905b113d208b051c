#include "dgkit/metrics/predictions.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <tuple>

#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/core/text.hpp"
#include "csv_header.hpp"
#include "predictions_stages.hpp"

namespace fs = std::filesystem;

namespace dgkit::metrics {

namespace detail {

PredictionColumns parse_prediction_header(std::string_view line, const std::string& f) {
  PredictionColumns c;
  c.count = detail::locate_columns(line, f,
                                   {{"sequence", &c.sequence},
                                    {"index", &c.index},
                                    {"t", &c.t},
                                    {"x", &c.x},
                                    {"y", &c.y},
                                    {"mode", &c.mode},
                                    {"prob", &c.prob}});
  for (auto [slot, name] : {std::pair{c.sequence, "sequence"}, {c.index, "index"}, {c.t, "t"}, {c.x, "x"}, {c.y, "y"}})
    if (slot < 0)
      throw DataError(f, 1,
                      std::string("missing column '") + name + "' (expected header sequence,index,t,x,y[,mode,prob])");
  if ((c.mode < 0) != (c.prob < 0)) throw DataError(f, 1, "columns 'mode' and 'prob' go together");
  return c;
}

void parse_prediction_row(std::string_view line, const PredictionColumns& c, const std::string& f, std::int64_t n,
                          PredictionsBuilder& rows) {
  const auto cols = text::split(line, ',');
  if (cols.size() != c.count)
    throw DataError(f, n, "expected " + std::to_string(c.count) + " fields, found " + std::to_string(cols.size()));
  const auto field = [&](int i) { return text::trim(cols[static_cast<std::size_t>(i)]); };
  const auto num = [&](int i, const char* name) {
    double v;
    if (!text::parse_double(field(i), v) || !std::isfinite(v))
      throw DataError(
          f, n, std::string("column '") + name + "': expected a finite number, got '" + std::string(field(i)) + "'");
    return v;
  };
  const auto integer = [&](int i, const char* name) {
    std::int64_t v;
    if (!text::parse_int64(field(i), v))
      throw DataError(f, n,
                      std::string("column '") + name + "': expected an integer, got '" + std::string(field(i)) + "'");
    return v;
  };
  const std::string seq(field(c.sequence));
  if (seq.empty()) throw DataError(f, n, "column 'sequence': empty");
  const std::int64_t index = integer(c.index, "index");
  const std::int64_t mode = c.modes() ? integer(c.mode, "mode") : 0;
  const double prob = c.modes() ? num(c.prob, "prob") : 1.0;
  const double t = num(c.t, "t"), x = num(c.x, "x"), y = num(c.y, "y");
  rows.add(seq, index, mode, prob, t, x, y, n);
}

}  // namespace detail

Predictions read_predictions(const fs::path& file) {
  const std::string f = file.string();
  const std::string body = read_file(file);
  std::optional<PredictionsBuilder> rows;
  detail::PredictionColumns cols;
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
      cols = detail::parse_prediction_header(line, f);
      rows.emplace(f, cols.modes());
    } else if (text::trim(line).empty()) {
      if (pos >= body.size()) break;
      throw DataError(f, n, "empty line");
    } else {
      detail::parse_prediction_row(line, cols, f, n, *rows);
    }
  }
  if (n == 0) throw DataError(f, 0, "empty file (expected a header line)");
  return rows->finish();
}

bool more_probable(const PredictionSample& a, const PredictionSample& b) {
  return a.prob > b.prob || (a.prob == b.prob && a.mode < b.mode);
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
  if (t < 0.0) throw DataError(f, line, "column 't': expected seconds after the frame (>= 0; t = 0 on the paper grid)");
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
    std::stable_sort(s.points.begin(), s.points.end(), [](const auto& a, const auto& b) { return a.t < b.t; });
    for (std::size_t i = 1; i < s.points.size(); ++i)
      if (s.points[i].t == s.points[i - 1].t)
        throw DataError(f, s.points[i].line,
                        "duplicate point: t " + text::format_double(s.points[i].t) + " already given on line " +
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
      if (preds.has_modes) out += "," + std::to_string(s.mode) + "," + text::format_double(s.prob);
      out += "\n";
    }
  }
  write_file_atomic(file, out);
}

}  // namespace dgkit::metrics
