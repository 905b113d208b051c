#pragma once
// Frame tags (docs/dgeval.md, "Tags"): scenario labels of frames ("light", "lead", "free"), read
// from CSV files and joined to a dataset's frames, so that the metrics can be split by scenario
// (--by tag). A file has a header with the columns `sequence`, `tag` and `index` or `t_ns` (the
// frame's time in frames.csv, matched exactly) in any order; other columns are ignored.
#include <cstdint>
#include <string>
#include <vector>

#include "dgkit/core/dataset.hpp"

namespace dgkit::metrics {

// The tag of every frame no row names.
inline constexpr const char* kUntagged = "untagged";

// One row of a tags file.
struct TagRow {
  std::string sequence;
  std::int64_t index = -1;  // -1 when the file has no index column
  std::int64_t t_ns = 0;
  bool has_t_ns = false;  // the file has a t_ns column
  std::string tag;
  std::size_t file = 0;   // index into TagTable::files
  std::int64_t line = 0;  // 1-based line in that file
};

// The rows of every tags file, files in the order given, rows in file order.
struct TagTable {
  std::vector<std::string> files;
  std::vector<TagRow> rows;
};

// Appends the rows of one file's text (name: the file, for messages) to t. DataError(name, line)
// for a missing or repeated column, a wrong field count, an index or t_ns that is not an integer,
// a negative index, an empty sequence, or a tag that is not a name ([A-Za-z0-9_.+-]{1,128}) or is
// "untagged".
void parse_tags(const std::string& body, const std::string& name, TagTable& t);
// Reads and parses every file (DataError for an unreadable one).
TagTable read_tags(const std::vector<std::string>& files);

// How many rows named a frame.
struct TagSummary {
  std::vector<std::string> files;
  std::int64_t rows = 0;     // rows of every file
  std::int64_t matched = 0;  // rows that named a frame (of the dataset, or of any of the datasets)
};

// The tags of a dataset's frames.
struct FrameTags {
  std::vector<std::string> names;                    // every label a frame has, sorted
  std::vector<std::vector<std::uint32_t>> of_frame;  // [sequence][frame]: index into names
  std::vector<std::uint8_t> row_matched;             // per TagTable row: 1 when it named a frame
  TagSummary summary;
};

// Joins the rows to the frames of ds: a row names frame `index` of its sequence, or the frame
// whose t_ns equals the row's (with both columns, the frame must match both). A row naming no
// frame (another sequence, an index past the end, a time no frame has) is ignored and counted;
// a frame named twice with different tags is a DataError naming the later row's file and line.
// Frames no row names get kUntagged. with_env: labels "ENV/TAG" (the frame's environment), as
// compare's columns; else "TAG".
FrameTags join_tags(const TagTable& t, const Dataset& ds, bool with_env = false);

// The rows of t that named a frame of at least one of the datasets.
TagSummary summarize_tags(const TagTable& t, const std::vector<const Dataset*>& datasets);

// "" when every row matched; else "tags: M of N tagged frames matched a frame of WHAT; the other K
// are ignored (...)".
std::string unmatched_tags_warning(const TagSummary& s, const std::string& what = "the dataset");

}  // namespace dgkit::metrics
