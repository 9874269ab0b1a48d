#pragma once
// The enabled execution spaces as a GoogleTest type list.
#include <gtest/gtest.h>

#include <tuple>

#include "memtube/backends.hpp"

namespace memtube::testing_support {

template <class Tuple>
struct TupleToTypes;
template <class... Spaces>
struct TupleToTypes<std::tuple<Spaces...>> {
  using type = ::testing::Types<Spaces...>;
};

using ExecutionSpaces = TupleToTypes<EnabledExecutionSpaces>::type;

}  // namespace memtube::testing_support
