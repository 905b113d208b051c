#pragma once
// One table per enum: the names it is written with, serving parsing, printing, JSON and the
// tools' CLI11 checks alike (tools/common/cli.hpp add_enum), so the spellings a user may give
// are declared once. The first entry of a value is its canonical name; later ones are aliases.
#include <array>
#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace dgkit {

template <class E>
struct EnumName {
  E value;
  std::string_view name;
};

template <class E, std::size_t N>
class EnumTable {
 public:
  constexpr explicit EnumTable(std::array<EnumName<E>, N> entries) : entries_(entries) {}

  // True and out set when s is one of the names (case-sensitive).
  bool parse(std::string_view s, E& out) const {
    for (const auto& e : entries_)
      if (e.name == s) {
        out = e.value;
        return true;
      }
    return false;
  }

  // The canonical name of v ("" for a value the table does not hold).
  std::string_view name(E v) const {
    for (const auto& e : entries_)
      if (e.value == v) return e.name;
    return {};
  }

  // The canonical names, in table order.
  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (std::size_t i = 0; i < N; ++i)
      if (name(entries_[i].value) == entries_[i].name) out.emplace_back(entries_[i].name);
    return out;
  }

  // "a, b or c" (canonical names) for messages.
  std::string choices() const {
    const auto n = names();
    std::string s;
    for (std::size_t i = 0; i < n.size(); ++i) s += (i == 0 ? "" : i + 1 == n.size() ? " or " : ", ") + n[i];
    return s;
  }

  // Every accepted spelling with its value (for CLI11's CheckedTransformer).
  std::vector<std::pair<std::string, E>> spellings() const {
    std::vector<std::pair<std::string, E>> out;
    for (const auto& e : entries_) out.emplace_back(std::string(e.name), e.value);
    return out;
  }

 private:
  std::array<EnumName<E>, N> entries_;
};

// Deduces N: constexpr auto kDofs = make_enum_table<Dof>({{{Dof::kSe3, "se3"}, ...}});
template <class E, std::size_t N>
constexpr EnumTable<E, N> make_enum_table(const EnumName<E> (&entries)[N]) {
  std::array<EnumName<E>, N> a{};
  for (std::size_t i = 0; i < N; ++i) a[i] = entries[i];
  return EnumTable<E, N>(a);
}

}  // namespace dgkit
