// SPDX-License-Identifier: Apache-2.0
#pragma once
//! Kinds as types: a scenario's controller and estimator are std::variants of parameter structs,
//! each naming its kind (`kName`, as in scenario files) and the type that runs it (`Kind<T>`,
//! T the scalar). These helpers map names to alternatives and back; an unknown name has no
//! alternative (never a default).

#include <array>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <variant>

namespace epclutch {

//! The type that runs the parameters P in the scalar T.
template <class P, class T = double>
using KindOf = typename P::template Kind<T>;

//! The variant of the types that run the kinds of a variant of parameter structs, in the scalar T
//! (one estimator or controller of any kind chosen at run time).
template <class Variant, class T = double>
struct KindsVariantOf;
template <class... P, class T>
struct KindsVariantOf<std::variant<P...>, T> {
  using type = std::variant<KindOf<P, T>...>;
};
template <class Variant, class T = double>
using KindsVariant = typename KindsVariantOf<Variant, T>::type;

//! Every kind name of a variant of parameter structs, in the order of its alternatives.
template <class Variant>
constexpr auto kind_names() noexcept {
  return []<std::size_t... I>(std::index_sequence<I...>) {
    return std::array<std::string_view, sizeof...(I)>{std::variant_alternative_t<I, Variant>::kName...};
  }(std::make_index_sequence<std::variant_size_v<Variant>>{});
}

//! The kind name of the alternative held.
template <class Variant>
constexpr std::string_view kind_name(const Variant& v) noexcept {
  return std::visit([](const auto& p) { return std::decay_t<decltype(p)>::kName; }, v);
}

//! The default parameters of the kind called `name`, or nothing for an unknown name.
template <class Variant>
std::optional<Variant> kind_by_name(std::string_view name) {
  std::optional<Variant> out;
  [&]<std::size_t... I>(std::index_sequence<I...>) {
    ((std::variant_alternative_t<I, Variant>::kName == name ? (void)out.emplace(std::in_place_index<I>) : (void)0), ...);
  }(std::make_index_sequence<std::variant_size_v<Variant>>{});
  return out;
}

//! Whether the mode codes the kinds of a variant declare (`P::kModes`, {code, name}) are one
//! vocabulary: a code has one name and a name one code over all the kinds (a kind that reuses
//! another's code for another law fails to compile where this is asserted).
template <class Variant>
consteval bool modes_consistent() {
  return []<std::size_t... I>(std::index_sequence<I...>) {
    using M = std::decay_t<decltype(std::variant_alternative_t<0, Variant>::kModes[0])>;
    constexpr std::size_t n = (std::variant_alternative_t<I, Variant>::kModes.size() + ... + 0);
    std::array<M, n> all{};
    std::size_t k = 0;
    ((
         [&] {
           for (const auto& m : std::variant_alternative_t<I, Variant>::kModes) all[k++] = m;
         }()),
     ...);
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = i + 1; j < n; ++j) {
        if ((all[i].code == all[j].code) != (all[i].name == all[j].name)) return false;
      }
    }
    return true;
  }(std::make_index_sequence<std::variant_size_v<Variant>>{});
}

//! The modes the kind held declares.
template <class Variant>
constexpr auto modes_of(const Variant& v) noexcept {
  using M = std::decay_t<decltype(std::variant_alternative_t<0, Variant>::kModes[0])>;
  return std::visit([](const auto& p) { return std::span<const M>(std::decay_t<decltype(p)>::kModes); }, v);
}

//! "a", "b", "c": the names for a message.
template <class Variant>
std::string kind_list() {
  std::string s;
  for (auto n : kind_names<Variant>()) s += (s.empty() ? "\"" : ", \"") + std::string(n) + "\"";
  return s;
}

}  // namespace epclutch
