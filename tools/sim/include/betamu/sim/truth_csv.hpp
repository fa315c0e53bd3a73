// The truth CSV of betamu-sim (docs/interfaces.md, docs/simulator.md):
// a header row, then one row per truth sample; t on the log's clock (s since the
// Unix epoch, 6 decimals), SI units, angles in rad.
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "betamu/sim/simulator.hpp"

namespace betamu::sim {

/// Column names in CSV order.
std::vector<std::string> truth_columns();

/// Value of column `index` (of truth_columns(), index >= 1: t is written separately).
double truth_value(const TruthRow& row, std::size_t index);

void write_truth_csv(std::ostream& os, const std::vector<TruthRow>& rows);
bool write_truth_csv(const std::string& path, const std::vector<TruthRow>& rows,
                     std::string& error);

/// "1700000000.123456": the log clock's time of simulation time t_us.
std::string log_time(std::uint64_t t_us);

}  // namespace betamu::sim
