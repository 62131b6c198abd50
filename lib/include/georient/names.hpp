// georient: one name table per enum, used both ways (value -> name, name -> value).
//
// Every enum whose values have names on the command line, in the batch manifest, in the
// transform file or in reports has exactly one table, a constexpr array of NameEntry next to the
// enum's `*_name` / `*_from_name` functions:
//
//     constexpr NameEntry<ScaleMode> kScaleModeNames[] = {
//         {ScaleMode::kFixed, "fixed"},
//         {ScaleMode::kUmeyama, "umeyama"},
//         {ScaleMode::kHornSymmetric, "horn_symmetric"},
//         {ScaleMode::kHornSymmetric, "horn"},  // alias, accepted on reading
//     };
//     const char* scale_mode_name(ScaleMode m) { return names(kScaleModeNames).name(m); }
//     std::optional<ScaleMode> scale_mode_from_name(std::string_view s) {
//       return names(kScaleModeNames).from_name(s);
//     }
//
// The first entry of a value is its canonical name (what is written: reports, files); later
// entries of the same value are aliases, accepted when reading and never written. Lookup by name
// is exact (case-sensitive); a caller that accepts other spellings (LengthUnit is
// case-insensitive) normalises before the lookup. Each `*_names()` accessor returns the table as
// an EnumNames view so that the command line can list the choices in its messages.
// Layer: core (target georient_core, header only; docs/ARCHITECTURE.md).
#pragma once

#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

namespace georient {

/// One row of a name table.
template <typename Enum>
struct NameEntry {
  Enum value;
  const char* name;
};

/// A read-only view of a name table (pointer and size; the table outlives it: tables are static).
template <typename Enum>
class EnumNames {
 public:
  constexpr EnumNames(const NameEntry<Enum>* entries, std::size_t size)
      : entries_(entries), size_(size) {}

  /// The canonical (first) name of `value`. A value missing from the table is a bug in the
  /// table, not in the input: std::logic_error (the name tests check every value has a name).
  const char* name(Enum value) const {
    for (std::size_t i = 0; i < size_; ++i) {
      if (entries_[i].value == value) return entries_[i].name;
    }
    throw std::logic_error("georient: enum value without a name in its name table");
  }

  /// The value with this name or alias; std::nullopt for any other string.
  std::optional<Enum> from_name(std::string_view name) const {
    for (std::size_t i = 0; i < size_; ++i) {
      if (name == entries_[i].name) return entries_[i].value;
    }
    return std::nullopt;
  }

  /// The canonical names in table order, joined by `separator` (aliases left out), for messages
  /// such as "unknown value 'x' (rigid, similarity, affine)".
  std::string list(std::string_view separator = ", ") const {
    std::string out;
    for (std::size_t i = 0; i < size_; ++i) {
      if (!is_canonical(i)) continue;
      if (!out.empty()) out += separator;
      out += entries_[i].name;
    }
    return out;
  }

  /// True when entry i is the first of its value (its canonical name), false for an alias.
  bool is_canonical(std::size_t i) const {
    for (std::size_t k = 0; k < i; ++k) {
      if (entries_[k].value == entries_[i].value) return false;
    }
    return true;
  }

  const NameEntry<Enum>* begin() const { return entries_; }
  const NameEntry<Enum>* end() const { return entries_ + size_; }
  std::size_t size() const { return size_; }

 private:
  const NameEntry<Enum>* entries_;
  std::size_t size_;
};

/// The view of a table array: names(kScaleModeNames).
template <typename Enum, std::size_t N>
constexpr EnumNames<Enum> names(const NameEntry<Enum> (&table)[N]) {
  return EnumNames<Enum>(table, N);
}

}  // namespace georient
