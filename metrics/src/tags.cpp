// Frame tags: the tags files and their join to a dataset's frames (tags.hpp).
#include "dgkit/metrics/tags.hpp"

#include <algorithm>
#include <map>
#include <unordered_map>

#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/core/text.hpp"
#include "csv_header.hpp"

namespace dgkit::metrics {

namespace {

// Where the columns a tags file needs are (-1: absent), and how many fields a row has.
struct TagColumns {
  int sequence = -1, index = -1, t_ns = -1, tag = -1;
  std::size_t count = 0;
};

TagColumns parse_tag_header(std::string_view line, const std::string& f) {
  TagColumns c;
  c.count = detail::locate_columns(
      line, f, {{"sequence", &c.sequence}, {"index", &c.index}, {"t_ns", &c.t_ns}, {"tag", &c.tag}});
  const char* expected = " (expected a header with sequence, tag and index or t_ns; other columns are ignored)";
  if (c.sequence < 0) throw DataError(f, 1, std::string("missing column 'sequence'") + expected);
  if (c.tag < 0) throw DataError(f, 1, std::string("missing column 'tag'") + expected);
  if (c.index < 0 && c.t_ns < 0) throw DataError(f, 1, std::string("missing column 'index' or 't_ns'") + expected);
  return c;
}

TagRow parse_tag_row(std::string_view line, const TagColumns& c, const std::string& f, std::int64_t n) {
  const auto cols = text::split(line, ',');
  if (cols.size() != c.count)
    throw DataError(f, n, "expected " + std::to_string(c.count) + " fields, found " + std::to_string(cols.size()));
  const auto field = [&](int i) { return text::trim(cols[static_cast<std::size_t>(i)]); };
  const auto integer = [&](int i, const char* name) {
    std::int64_t v;
    if (!text::parse_int64(field(i), v))
      throw DataError(f, n,
                      std::string("column '") + name + "': expected an integer, got '" + std::string(field(i)) + "'");
    return v;
  };
  TagRow r;
  r.sequence = std::string(field(c.sequence));
  if (r.sequence.empty()) throw DataError(f, n, "column 'sequence': empty");
  r.tag = std::string(field(c.tag));
  if (!text::is_safe_name(r.tag))
    throw DataError(f, n, "column 'tag': '" + r.tag + "' is not a name ([A-Za-z0-9_.+-], 1 to 128 characters)");
  if (r.tag == kUntagged)
    throw DataError(f, n, std::string("column 'tag': '") + kUntagged + "' is the tag of the frames no row names");
  if (c.index >= 0) {
    r.index = integer(c.index, "index");
    if (r.index < 0)
      throw DataError(f, n, "column 'index': expected a frame number >= 0, got " + std::to_string(r.index));
  }
  if (c.t_ns >= 0) {
    r.t_ns = integer(c.t_ns, "t_ns");
    r.has_t_ns = true;
  }
  r.line = n;
  return r;
}

// The frame of seq that row r names, or -1.
std::int64_t frame_of(const TagRow& r, const Sequence& seq) {
  const auto& fr = seq.frames;
  if (r.index >= 0) {
    if (r.index >= static_cast<std::int64_t>(fr.size())) return -1;
    return !r.has_t_ns || fr[static_cast<std::size_t>(r.index)].t_ns == r.t_ns ? r.index : -1;
  }
  const auto it =
      std::lower_bound(fr.begin(), fr.end(), r.t_ns, [](const Frame& a, std::int64_t t) { return a.t_ns < t; });
  return it != fr.end() && it->t_ns == r.t_ns ? static_cast<std::int64_t>(it - fr.begin()) : -1;
}

// For every frame of ds, the row that tags it (-1: none); row_matched and matched filled in.
std::vector<std::vector<std::int64_t>> rows_of_frames(const TagTable& t, const Dataset& ds, FrameTags& out) {
  std::unordered_map<std::string, std::size_t> seq_of;
  for (std::size_t i = 0; i < ds.sequences.size(); ++i) seq_of.emplace(ds.sequences[i].info.name, i);
  std::vector<std::vector<std::int64_t>> row_of(ds.sequences.size());
  for (std::size_t s = 0; s < ds.sequences.size(); ++s) row_of[s].assign(ds.sequences[s].frames.size(), -1);
  out.row_matched.assign(t.rows.size(), 0);
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    const TagRow& r = t.rows[i];
    const auto s = seq_of.find(r.sequence);
    if (s == seq_of.end()) continue;
    const std::int64_t f = frame_of(r, ds.sequences[s->second]);
    if (f < 0) continue;
    out.row_matched[i] = 1;
    ++out.summary.matched;
    std::int64_t& slot = row_of[s->second][static_cast<std::size_t>(f)];
    if (slot >= 0 && t.rows[static_cast<std::size_t>(slot)].tag != r.tag) {
      const TagRow& first = t.rows[static_cast<std::size_t>(slot)];
      throw DataError(t.files.at(r.file), r.line,
                      "frame " + std::to_string(f) + " of sequence '" + r.sequence + "' is tagged '" + r.tag +
                          "' here and '" + first.tag + "' in file '" + t.files.at(first.file) + "' line " +
                          std::to_string(first.line) + " (a frame has one tag)");
    }
    if (slot < 0) slot = static_cast<std::int64_t>(i);
  }
  return row_of;
}

}  // namespace

void parse_tags(const std::string& body, const std::string& name, TagTable& t) {
  const std::size_t file = t.files.size();
  t.files.push_back(name);
  TagColumns cols;
  std::int64_t blank = 0;  // the first empty line, allowed only at the end
  std::int64_t lines = 0;
  text::for_each_line(body, [&](std::int64_t n, std::string_view line) {
    lines = n;
    if (n == 1) {
      cols = parse_tag_header(line, name);
      return;
    }
    if (text::trim(line).empty()) {
      if (blank == 0) blank = n;
      return;
    }
    if (blank > 0) throw DataError(name, blank, "empty line");
    TagRow r = parse_tag_row(line, cols, name, n);
    r.file = file;
    t.rows.push_back(std::move(r));
  });
  if (lines == 0) throw DataError(name, 0, "empty file (expected a header line)");
}

TagTable read_tags(const std::vector<std::string>& files) {
  TagTable t;
  for (const auto& f : files) parse_tags(read_file(f), f, t);
  return t;
}

FrameTags join_tags(const TagTable& t, const Dataset& ds, bool with_env) {
  FrameTags out;
  out.summary.files = t.files;
  out.summary.rows = static_cast<std::int64_t>(t.rows.size());
  const auto row_of = rows_of_frames(t, ds, out);
  const auto label = [&](std::size_t s, std::size_t f) {
    const std::string tag = row_of[s][f] >= 0 ? t.rows[static_cast<std::size_t>(row_of[s][f])].tag : kUntagged;
    return with_env ? ds.sequences[s].info.env + "/" + tag : tag;
  };
  std::map<std::string, std::uint32_t> ids;
  for (std::size_t s = 0; s < ds.sequences.size(); ++s)
    for (std::size_t f = 0; f < row_of[s].size(); ++f) ids.emplace(label(s, f), 0);
  for (auto& [name, id] : ids) {
    id = static_cast<std::uint32_t>(out.names.size());
    out.names.push_back(name);
  }
  out.of_frame.resize(ds.sequences.size());
  for (std::size_t s = 0; s < ds.sequences.size(); ++s) {
    out.of_frame[s].resize(row_of[s].size());
    for (std::size_t f = 0; f < row_of[s].size(); ++f) out.of_frame[s][f] = ids.at(label(s, f));
  }
  return out;
}

TagSummary summarize_tags(const TagTable& t, const std::vector<const Dataset*>& datasets) {
  TagSummary s;
  s.files = t.files;
  s.rows = static_cast<std::int64_t>(t.rows.size());
  std::vector<std::uint8_t> any(t.rows.size(), 0);
  for (const Dataset* ds : datasets) {
    const FrameTags ft = join_tags(t, *ds);
    for (std::size_t i = 0; i < any.size(); ++i) any[i] |= ft.row_matched[i];
  }
  s.matched = std::count(any.begin(), any.end(), std::uint8_t{1});
  return s;
}

std::string unmatched_tags_warning(const TagSummary& s, const std::string& what) {
  if (s.matched == s.rows) return {};
  return "tags: " + std::to_string(s.matched) + " of " + std::to_string(s.rows) + " tagged frames matched a frame of " +
         what + "; the other " + std::to_string(s.rows - s.matched) + (s.rows - s.matched == 1 ? " is" : " are") +
         " ignored (tags of another dataset, or of frames it does not have?)";
}

}  // namespace dgkit::metrics
