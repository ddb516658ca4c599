// The overload set of lambdas for std::visit: Overloaded{[](const A&) {...}, [](const B&) {...}}.
#pragma once

namespace dembeam {

template <class... Ts>
struct Overloaded : Ts... {
  using Ts::operator()...;
};
template <class... Ts>
Overloaded(Ts...) -> Overloaded<Ts...>;

}  // namespace dembeam
