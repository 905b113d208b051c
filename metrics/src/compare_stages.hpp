#pragma once
// The formats of render_table() (compare_render.cpp), one function each, exposed to the unit tests.
#include <map>
#include <string>
#include <vector>

#include "dgkit/metrics/compare.hpp"

namespace dgkit::metrics::detail {

// A table's cell lookup and its best method per domain, computed once for a rendering.
class TableView {
 public:
  explicit TableView(const CompareTable& t);
  const CompareTable& table() const { return t_; }
  // The cell of (method, domain), or nullptr.
  const CompareCell* cell(const std::string& method, const std::string& domain) const;
  bool is_best(const std::string& method, const std::string& domain) const;
  bool is_train(const std::string& domain) const { return t_.train_domains.contains(domain); }

 private:
  const CompareTable& t_;
  std::map<std::string, std::string> best_;
};

// "1.234" (3 decimals), "-" when not finite.
std::string table_number(double v, int digits = 3);
// The value and, when it has one, its interval: "1.200 [1.000, 1.400]".
std::string cell_text(const CompareCell& c);
// Backslash before _ & % # $.
std::string latex_escape(const std::string& s);

std::string table_json(const TableView& v);
std::string table_csv(const TableView& v);
std::string table_md(const TableView& v);
std::string table_latex(const TableView& v);
std::string table_html(const TableView& v);
std::string table_text(const TableView& v);

// The text table's column widths: the method column, then one per domain (the longest of its
// header with the training mark and of its cells with the best mark).
std::vector<std::size_t> text_widths(const TableView& v);

}  // namespace dgkit::metrics::detail
