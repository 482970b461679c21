#pragma once
// Prints the oracle's tally at the end of a test binary ("oracle: N solved plans checked, M
// failed ..."), so that every run's output says how many plans the oracle saw. Include it in one
// file of each test binary that uses the oracle.
#include <gtest/gtest.h>

#include <iostream>

#include "oracle.h"

namespace drcmpc::oracle {

class OracleReport : public ::testing::Environment {
 public:
  void TearDown() override { std::cout << oracleSummary() << std::endl; }
};

inline ::testing::Environment* const kOracleReport =
    ::testing::AddGlobalTestEnvironment(new OracleReport);

}  // namespace drcmpc::oracle
